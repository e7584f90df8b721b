"""The robot's repertoire: potential-field primitives and their learned linear fusion."""
