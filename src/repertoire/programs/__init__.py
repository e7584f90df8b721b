"""Programs of behaviors: composing primitives and behaviors into tasks, and running them."""
