"""Offscreen rendering: backend selection (``backend``) and frame rendering (``renderer``).

Nothing here imports mujoco at package import time, so ``simgen.render.backend.configure_backend`` can
set MUJOCO_GL before mujoco is loaded.
"""
