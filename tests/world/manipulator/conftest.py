"""Manipulator tests: pick the headless OpenGL backend before anything imports MuJoCo."""

import repertoire.world.manipulator  # noqa: F401  (sets MUJOCO_GL=egl/osmesa when available)
