"""Imported before any test module: the package picks MuJoCo's offscreen renderer (MUJOCO_GL) on
import, and that must happen before a test module imports mujoco itself, or a later test that renders
aborts when the tests are run one file at a time."""

import quadrupedgpt  # noqa: F401
