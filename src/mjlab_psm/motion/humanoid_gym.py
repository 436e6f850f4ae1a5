"""humanoid-gym-g1's motion npz (`data/motion_visualization/`: ACCAD walks on a
20-DoF G1, legs and arms without wrists or waist).

| key           | Clip field                                                 |
| ------------- | ---------------------------------------------------------- |
| `fps`, `dt`   | `fps` (the files state 100 Hz; their gait says about 30)   |
| `root_pos`    | `root_pos` (T, 3): the pelvis, m, z up                     |
| `root_quat`   | `root_quat` (T, 4): xyzw (the repository's identity is w last) |
| `dof_pos`     | `joint_pos` (T, K), rad, columns named by `joint_names`    |
| `joint_names` | (K,) MJCF joint names, matched to the robot's by name     |

The robot's joints that `joint_names` lacks are left out of the clip's
`joint_mask` (their angle is a placeholder 0), never taken as measured.
The other keys (`dof_vel`, `hand_pos_world`, `feet_pos_world`) are unused.
"""

from __future__ import annotations

import os
import zipfile
from pathlib import Path

import numpy as np

from mjlab_psm.motion.clip import Clip, ClipError
from mjlab_psm.motion.ingest import file_rate, finish_xyzw, require_keys
from mjlab_psm.robots import G1, RobotSpec

KEYS = ("fps", "root_pos", "root_quat", "dof_pos", "joint_names")


def is_humanoid_gym_npz(files: list[str]) -> bool:
  """Whether an npz's keys are this format's (rather than a tracking npz's)."""
  return "joint_names" in files and "dof_pos" in files


def load_humanoid_gym_npz(
  path: str | os.PathLike, robot: RobotSpec = G1, fps: float | None = None
) -> Clip:
  """The clip at 50 Hz (`fps` overrides the file's rate), unmeasured joints
  masked; `ClipError` naming the file on any malformed input."""
  path = Path(path)
  try:
    data = np.load(path, allow_pickle=False)
  except (OSError, ValueError, zipfile.BadZipFile) as e:
    raise ClipError(f"{path}: not a readable npz file ({e})") from None
  with data:
    require_keys(path, data.files, KEYS, "a humanoid-gym motion file")
    names = [str(n) for n in data["joint_names"]]
    dof = np.asarray(data["dof_pos"], dtype=np.float64)
    root_pos = np.asarray(data["root_pos"], dtype=np.float64)
    root_quat = np.asarray(data["root_quat"], dtype=np.float64)
    rate = file_rate(data, fps)
  unknown = sorted(set(names) - set(robot.joint_names))
  if unknown or len(set(names)) != len(names):
    raise ClipError(
      f"{path}: joint_names must be distinct joints of {robot.name}; unknown: {unknown}"
    )
  if dof.ndim != 2 or dof.shape[1] != len(names):
    raise ClipError(f"{path}: dof_pos {dof.shape} does not match {len(names)} joints")
  if root_quat.ndim != 2 or root_quat.shape[1] != 4:
    raise ClipError(f"{path}: root_quat must be (T, 4), got {root_quat.shape}")
  joint_pos = np.zeros((dof.shape[0], len(robot.joint_names)))
  joint_pos[:, robot.index(tuple(names))] = dof
  return finish_xyzw(
    path, rate, root_pos, root_quat, joint_pos, robot, np.isin(robot.joint_names, names)
  )
