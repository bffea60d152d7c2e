"""QuadrupedGPT: a quadruped agent with LMM reasoning, terrain-adaptive locomotion and cost-map planning."""

import os as _os

# MuJoCo picks its OpenGL backend when `mujoco` is first imported: default to headless EGL before any
# module of this package imports it (quadrupedgpt.render explains the choices).
_os.environ.setdefault("MUJOCO_GL", "egl")

__version__ = "0.1.0"
