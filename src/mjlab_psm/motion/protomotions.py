"""ProtoMotions (PoseLib) motion files, as `g1_walk.npy` of ProtoMotions v2.

Despite the suffix, a `torch.save` archive of a `SkeletonMotion`'s dict of
tensors, read with `torch.load(weights_only=True)` (no code runs):

| key                  | Clip field                                           |
| -------------------- | ---------------------------------------------------- |
| `fps`                | `fps`                                                |
| `global_translation` | `root_pos`: body 0 (the pelvis) of (T, B, 3), m, z up |
| `global_rotation`    | `root_quat`: body 0 of (T, B, 4), xyzw (PoseLib's)    |
| `dof_pos`            | `joint_pos` (T, J), rad                              |

The other keys (velocities, local rotations) are unused. `dof_pos` follows
the `dof_names` of ProtoMotions' robot config, which for the G1
(`config/robot/g1.yaml`) is mjlab's joint order.
"""

from __future__ import annotations

import os
import pickle
import zipfile
from pathlib import Path

import numpy as np
import torch

from mjlab_psm.motion.clip import Clip, ClipError
from mjlab_psm.motion.ingest import file_rate, finish_xyzw, require_keys
from mjlab_psm.robots import G1, RobotSpec

KEYS = ("fps", "global_translation", "global_rotation", "dof_pos")


def load_protomotions(
  path: str | os.PathLike, robot: RobotSpec = G1, fps: float | None = None
) -> Clip:
  """The clip at 50 Hz (`fps` overrides the file's rate); `ClipError` naming
  the file on any malformed input."""
  path = Path(path)
  try:
    data = torch.load(path, map_location="cpu", weights_only=True)
  except (pickle.UnpicklingError, RuntimeError, EOFError, OSError) as e:
    reason = str(e).splitlines()[0]
    raise ClipError(f"{path}: not a ProtoMotions motion file ({reason})") from None
  except zipfile.BadZipFile as e:
    raise ClipError(f"{path}: not a ProtoMotions motion file ({e})") from None
  if not isinstance(data, dict):
    raise ClipError(f"{path}: not a ProtoMotions motion file")
  require_keys(path, data, KEYS, "a ProtoMotions motion file")
  pos = np.asarray(data["global_translation"], dtype=np.float64)
  rot = np.asarray(data["global_rotation"], dtype=np.float64)
  if pos.ndim != 3 or pos.shape[2] != 3 or rot.shape != (*pos.shape[:2], 4):
    raise ClipError(
      f"{path}: global_translation {pos.shape} and global_rotation {rot.shape} "
      "must be (T, B, 3) and (T, B, 4)"
    )
  return finish_xyzw(
    path,
    file_rate(data, fps),
    pos[:, 0],
    rot[:, 0],
    np.asarray(data["dof_pos"], dtype=np.float64),
    robot,
  )
