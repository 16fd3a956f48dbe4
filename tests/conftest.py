"""Test session set-up: headless MuJoCo rendering (before MuJoCo is imported anywhere)."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
