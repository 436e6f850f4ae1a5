"""GMR (General Motion Retargeting) pickles, the format TWIST2 ships its G1 walks in.

A pickled dict per clip:

| key              | Clip field                                          |
| ---------------- | --------------------------------------------------- |
| `fps`            | `fps` (TWIST2's are about 29.9 Hz)                  |
| `root_pos`       | `root_pos` (T, 3): the pelvis, m, z up             |
| `root_rot`       | `root_quat` (T, 4): xyzw, as GMR writes it         |
| `dof_pos`        | `joint_pos` (T, J), rad, in the robot's joint order |
| `local_body_pos`, `link_body_list` | unused                            |

GMR's G1 joint order is mjlab's (the MJCF's), so columns map one to one.
A pickle can run code as it loads; this reader builds numpy arrays and
scalars only and refuses any other object the file asks for.
"""

from __future__ import annotations

import os
import pickle
from pathlib import Path

import numpy as np

from mjlab_psm.motion.clip import Clip, ClipError
from mjlab_psm.motion.ingest import file_rate, finish_xyzw, require_keys
from mjlab_psm.robots import G1, RobotSpec

KEYS = ("fps", "root_pos", "root_rot", "dof_pos")
_NUMPY = {
  (module, name)
  for module in ("numpy.core.multiarray", "numpy._core.multiarray")
  for name in ("_reconstruct", "scalar")
} | {("numpy", "ndarray"), ("numpy", "dtype")}
"""The globals a pickle of numpy arrays and scalars refers to."""


class _ArraysOnly(pickle.Unpickler):
  def find_class(self, module: str, name: str):
    if (module, name) not in _NUMPY:
      raise pickle.UnpicklingError(f"refused to load {module}.{name}")
    return super().find_class(module, name)


def load_gmr_pickle(
  path: str | os.PathLike, robot: RobotSpec = G1, fps: float | None = None
) -> Clip:
  """The clip at 50 Hz (`fps` overrides the file's rate); `ClipError` naming
  the file on any malformed input."""
  path = Path(path)
  try:
    with open(path, "rb") as f:
      data = _ArraysOnly(f).load()
  except (pickle.UnpicklingError, EOFError, ValueError, OSError) as e:
    raise ClipError(f"{path}: not a GMR motion pickle ({e})") from None
  if not isinstance(data, dict):
    raise ClipError(f"{path}: not a GMR motion pickle (a {type(data).__name__})")
  require_keys(path, data, KEYS, "a GMR motion pickle")
  root_rot = np.asarray(data["root_rot"], dtype=np.float64)
  if root_rot.ndim != 2 or root_rot.shape[1] != 4:
    raise ClipError(f"{path}: root_rot must be (T, 4), got {root_rot.shape}")
  return finish_xyzw(
    path,
    file_rate(data, fps),
    np.asarray(data["root_pos"], dtype=np.float64),
    root_rot,
    np.asarray(data["dof_pos"], dtype=np.float64),
    robot,
  )
