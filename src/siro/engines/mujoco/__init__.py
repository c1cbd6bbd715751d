"""The 3-D MuJoCo model of SIRO (the paper's ADAMS analogue), built from the same description.

The only package of siro that imports mujoco. :func:`simulate_mujoco` runs the
planar-equivalent model (``body = None``) or the full robot and maps the state back to
the planar angles; :mod:`~siro.engines.mujoco.wall` finds its contacts with the silo wall
(:func:`first_wall_contact`, :func:`wall_metrics`); :func:`write_run` writes the planar table and ``FILE.3d.nc``;
:mod:`siro.engines.mujoco.render` draws ``FILE.3d.nc`` offscreen. See ``docs/3d.md``.
"""

import os

# MuJoCo picks its OpenGL back-end when first imported; siro renders offscreen, and EGL
# works on machines without a display or a GPU (a user's own MUJOCO_GL is kept).
os.environ.setdefault("MUJOCO_GL", "egl")

from siro.engines.mujoco.files import read_state3d, state3d_path, write_run
from siro.engines.mujoco.model import MujocoSettings, build_spec
from siro.engines.mujoco.run import (
           ModelReader,
           MujocoRun,
           Result3D,
           pose,
           simulate_mujoco,
)
from siro.engines.mujoco.wall import (
           WALL_METRICS,
           WallContact,
           WallContacts,
           first_wall_contact,
           wall_metrics,
)

__all__ = ["WALL_METRICS", "ModelReader", "MujocoRun", "MujocoSettings", "Result3D", "WallContact", "WallContacts",
           "build_spec", "first_wall_contact", "pose", "read_state3d", "simulate_mujoco", "state3d_path",
           "wall_metrics", "write_run"]
