"""QuadrupedGPT: a quadruped agent with LMM reasoning, terrain-adaptive locomotion and cost-map planning."""

import os as _os
import sys as _sys


def _headless_linux() -> bool:
    return _sys.platform.startswith("linux") and not (_os.environ.get("DISPLAY") or _os.environ.get("WAYLAND_DISPLAY"))


# MuJoCo picks its OpenGL backend when `mujoco` is first imported. Only where no display exists (a
# headless Linux machine) default to EGL, which renders offscreen even without a GPU; elsewhere (macOS,
# a Linux desktop) MuJoCo's own default applies. An explicit MUJOCO_GL always wins.
if _headless_linux():
    _os.environ.setdefault("MUJOCO_GL", "egl")

__version__ = "0.1.0"
