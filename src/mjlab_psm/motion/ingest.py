"""The last steps every loader shares: check at the source rate, then resample.

Checks run before resampling because slerp renormalises quaternions and
interpolation blurs frame indices; at the source rate a bad quaternion is still
visible and its frame number is the file's.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import replace
from functools import lru_cache
from pathlib import Path

import numpy as np

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.motion.clip import Clip, ClipError, validate_clip
from mjlab_psm.motion.kinematics import RobotKinematics
from mjlab_psm.motion.resample import resample
from mjlab_psm.robots import RobotSpec


@lru_cache(maxsize=None)
def kinematics_for(robot: RobotSpec) -> RobotKinematics:
  """One compiled model per robot, rather than one built per call."""
  return RobotKinematics(robot)


def require_keys(
  path: Path, present: Iterable[str], keys: Sequence[str], what: str
) -> None:
  """Refuse a motion file that lacks any of `keys`: "PATH: not WHAT, missing keys [...]"."""
  present = set(present)
  missing = [k for k in keys if k not in present]
  if missing:
    raise ClipError(f"{path}: not {what}, missing keys {missing}")


def file_rate(data: Mapping, fps: float | None) -> float:
  """`fps` where given, else the file's own scalar `fps` entry."""
  return float(fps if fps is not None else np.asarray(data["fps"]).reshape(()))


def finish_xyzw(
  path: Path,
  fps: float,
  root_pos: np.ndarray,
  root_quat_xyzw: np.ndarray,
  joint_pos: np.ndarray,
  robot: RobotSpec,
  joint_mask: np.ndarray | None = None,
) -> Clip:
  """`finish` of the clip a file at `path` holds (named by its stem) whose
  root quaternions are xyzw, as GMR, PoseLib and humanoid-gym write them."""
  clip = Clip(
    name=path.stem,
    fps=fps,
    root_pos=root_pos,
    root_quat=root_quat_xyzw[:, [3, 0, 1, 2]],
    joint_pos=joint_pos,
    source=str(path),
    joint_mask=joint_mask,
  )
  return finish(clip, robot)


def check(clip: Clip, robot: RobotSpec) -> None:
  """`validate_clip` with the robot's own joint limits."""
  validate_clip(clip, robot, kinematics_for(robot).joint_limits)


def finish(clip: Clip, robot: RobotSpec) -> Clip:
  """Validated, unit-quaternion clip at `CONTROL_FPS`."""
  if clip.num_frames < 2:
    raise ClipError(f"{clip.source or clip.name}: {clip.num_frames} frame(s), need 2+")
  check(clip, robot)
  quat = clip.root_quat / np.linalg.norm(clip.root_quat, axis=-1, keepdims=True)
  return resample(replace(clip, root_quat=quat), CONTROL_FPS)
