"""MuJoCo reads MUJOCO_GL when it is first imported: pick the headless back-end before any test does."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
