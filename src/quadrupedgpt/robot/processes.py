"""Process pools for simulations that render.

A simulated Go2 renders depth (its head camera) through EGL/OSMesa. A process forked from one that has
already made an OpenGL context inherits that library's state and hangs on its first context of its
own, so pools of simulations start their workers fresh (``spawn``): the workers import the package
again (a second or two each) and make their own context.
"""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor


def simulation_pool(max_workers: int) -> ProcessPoolExecutor:
    """A :class:`ProcessPoolExecutor` of ``max_workers`` freshly started (spawned) processes."""
    return ProcessPoolExecutor(max_workers=max(1, int(max_workers)), mp_context=multiprocessing.get_context("spawn"))
