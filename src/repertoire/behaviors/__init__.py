"""The robot's repertoire: potential-field primitives and their learned linear fusion.

``primitive`` is the contract and the registry of primitives by name, ``navigation`` the
built-in primitives, ``policy`` the fusion policy (with its ``controller`` and its file,
``policy_file``), ``constraints`` the manipulator's constraint-based behaviors.
"""

# The built-in primitives register themselves by name when their module runs; importing them
# here, where every import of a behaviors module begins, makes ``primitive.make("avoid")`` work
# without the registry importing the modules that register into it.
from repertoire.behaviors import navigation as _navigation  # noqa: F401
