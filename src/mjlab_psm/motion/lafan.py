"""LAFAN1 clips retargeted to the G1 by Unitree (the `lafan1_g1_walk` data).

Headerless CSV, one row per frame: root x y z (m, z up), root quaternion
x y z w, then the joint angles (rad) in the robot spec's order.
"""

from __future__ import annotations

import os
from pathlib import Path

from mjlab_psm.motion.clip import Clip
from mjlab_psm.motion.ingest import finish
from mjlab_psm.motion.table import read_numeric_csv
from mjlab_psm.robots import G1, RobotSpec


def load_lafan1_csv(
  path: str | os.PathLike, robot: RobotSpec = G1, fps: float = 30.0
) -> Clip:
  """The clip at 50 Hz; `ClipError` naming the file on any malformed input."""
  path = Path(path)
  _, table = read_numeric_csv(path, header=False, columns=7 + len(robot.joint_names))
  clip = Clip(
    name=path.stem,
    fps=float(fps),
    root_pos=table[:, 0:3],
    root_quat=table[:, [6, 3, 4, 5]],  # xyzw -> wxyz
    joint_pos=table[:, 7:],
    source=str(path),
  )
  return finish(clip, robot)
