"""BONES-SEED clips in their Unitree G1 CSV export (120 fps, with a header).

Column mapping, as NVIDIA's ProtoMotions `convert_g1_csv_to_proto.py` and its
SEED G1 guide read the export:

| BONES-SEED column          | Clip field                                      |
| -------------------------- | ----------------------------------------------- |
| `Frame`                    | ignored: rows are frames in file order at `fps` |
| `root_translateX/Y/Z` (cm) | `root_pos` (m) of the pelvis, z up              |
| `root_rotateX/Y/Z` (deg)   | `root_quat`: extrinsic XYZ Euler, R = Rz Ry Rx  |
| `<joint>_dof` (deg)        | `joint_pos` (rad) of MJCF joint `<joint>`       |

The G1 export is MuJoCo-ready: ProtoMotions puts these values straight into the
MJCF's free joint, without the y-up to z-up turn its SOMA BVH reader needs.

`<joint>` is the full MJCF joint name, so a column reads
`left_hip_pitch_joint_dof`. Joint columns are matched by name, not position.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from mjlab_psm.motion.atomic import atomic_open
from mjlab_psm.motion.clip import Clip, ClipError, require_all_joints
from mjlab_psm.motion.ingest import check, finish
from mjlab_psm.motion.resample import resample
from mjlab_psm.motion.table import read_numeric_csv
from mjlab_psm.robots import G1, RobotSpec

FRAME = "Frame"
ROOT_POS = ("root_translateX", "root_translateY", "root_translateZ")
ROOT_ROT = ("root_rotateX", "root_rotateY", "root_rotateZ")
EULER = "xyz"
"""scipy's name for extrinsic X, then Y, then Z (lowercase = extrinsic)."""


def joint_columns(robot: RobotSpec) -> tuple[str, ...]:
  return tuple(f"{j}_dof" for j in robot.joint_names)


def load_bones_seed_csv(
  path: str | os.PathLike, robot: RobotSpec = G1, fps: float = 120.0
) -> Clip:
  """The clip at 50 Hz; `ClipError` naming the file on any malformed input."""
  path = Path(path)
  names, table = read_numeric_csv(path, header=True)
  col = _column_index(path, names, robot)
  euler = table[:, [col[c] for c in ROOT_ROT]]
  clip = Clip(
    name=path.stem,
    fps=float(fps),
    root_pos=table[:, [col[c] for c in ROOT_POS]] / 100.0,
    root_quat=Rotation.from_euler(EULER, euler, degrees=True).as_quat(
      scalar_first=True
    ),
    joint_pos=np.deg2rad(table[:, [col[c] for c in joint_columns(robot)]]),
    source=str(path),
  )
  return finish(clip, robot)


def write_bones_seed_csv(
  clip: Clip, path: str | os.PathLike, fps: float = 120.0, robot: RobotSpec = G1
) -> None:
  """The clip resampled to `fps` in BONES-SEED's units; no file if it is invalid."""
  check(clip, robot)
  require_all_joints(clip, robot)
  clip = resample(clip, fps)
  euler = Rotation.from_quat(clip.root_quat, scalar_first=True).as_euler(
    EULER, degrees=True
  )
  table = np.column_stack(
    [
      np.arange(clip.num_frames),
      clip.root_pos * 100.0,
      euler,
      np.rad2deg(clip.joint_pos),
    ]
  )
  header = ",".join((FRAME, *ROOT_POS, *ROOT_ROT, *joint_columns(robot)))
  fmt = ["%d"] + ["%.6f"] * (table.shape[1] - 1)
  with atomic_open(path, "w") as f:
    np.savetxt(f, table, fmt=fmt, delimiter=",", header=header, comments="")


def _column_index(path: Path, names: list[str], robot: RobotSpec) -> dict[str, int]:
  expected = (FRAME, *ROOT_POS, *ROOT_ROT, *joint_columns(robot))
  duplicated = sorted({n for n in names if names.count(n) > 1})
  unknown = [n for n in names if n not in expected]
  missing = [n for n in expected if n not in names]
  problems = []
  if duplicated:
    problems.append(f"duplicated columns {duplicated}")
  if unknown:
    problems.append(f"unknown columns {unknown}")
  if missing:
    problems.append(f"missing columns {missing}")
  if problems:
    raise ClipError(
      f"{path}: not a BONES-SEED {robot.name} header: " + "; ".join(problems)
    )
  return {n: i for i, n in enumerate(names)}
