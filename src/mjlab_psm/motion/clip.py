"""One clip type for every motion source: root pose and joint angles at a fixed rate."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from mjlab_psm.inputs import ClipError
from mjlab_psm.robots import RobotSpec

__all__ = ["Clip", "ClipError", "require_length", "validate_clip"]


@dataclass(frozen=True)
class Clip:
  """A motion clip of one robot.

  Quaternions are wxyz (mjlab's convention); positions are metres in a z-up
  world; joint angles are radians in the robot spec's joint order.
  """

  name: str
  fps: float
  root_pos: np.ndarray
  """(T, 3) root position in the world frame."""
  root_quat: np.ndarray
  """(T, 4) root orientation, wxyz, unit norm."""
  joint_pos: np.ndarray
  """(T, J) joint angles, robot spec order."""
  source: str = ""
  """Where the clip came from (file path), for error messages."""
  joint_mask: np.ndarray | None = None
  """(J,) bool, True where the source measured the joint; None: all joints.
  An unmeasured joint holds a placeholder angle (0) for the kinematics only:
  the predictor's losses and metrics leave it out."""
  source_name: str = ""
  """The data source it belongs to (a dataset folder, `motion.sources`): the
  unit of per-source figures and of leaving one source out."""

  @property
  def num_frames(self) -> int:
    return self.root_pos.shape[0]

  @property
  def duration(self) -> float:
    return (self.num_frames - 1) / self.fps

  @property
  def missing_joints(self) -> tuple[int, ...]:
    """Indices of the joints the source did not measure."""
    if self.joint_mask is None:
      return ()
    return tuple(int(i) for i in np.flatnonzero(~self.joint_mask))

  def segment(self, start: int, stop: int, suffix: str = "") -> Clip:
    """Frames [start, stop) as a new clip."""
    return replace(
      self,
      name=self.name + suffix,
      root_pos=self.root_pos[start:stop],
      root_quat=self.root_quat[start:stop],
      joint_pos=self.joint_pos[start:stop],
    )


def validate_clip(clip: Clip, robot: RobotSpec, joint_limits: np.ndarray) -> None:
  """Refuse clips that would silently train on garbage.

  `joint_limits` is (J, 2) in radians. Angles more than 0.5 rad beyond a limit
  are far outside what retargeting produces but typical of degrees read as
  radians, so they are rejected with a hint.
  """
  where = clip.source or clip.name
  t = clip.num_frames
  if clip.root_pos.shape != (t, 3) or clip.root_quat.shape != (t, 4):
    raise ClipError(f"{where}: root arrays must be (T,3) and (T,4)")
  if clip.joint_pos.shape != (t, len(robot.joint_names)):
    raise ClipError(
      f"{where}: expected {len(robot.joint_names)} joints, got {clip.joint_pos.shape}"
    )
  if clip.joint_mask is not None and clip.joint_mask.shape != (len(robot.joint_names),):
    raise ClipError(
      f"{where}: joint mask must have {len(robot.joint_names)} entries, got "
      f"{clip.joint_mask.shape}"
    )
  for label, arr in (
    ("root position", clip.root_pos),
    ("root quaternion", clip.root_quat),
    ("joint angles", clip.joint_pos),
  ):
    bad = ~np.isfinite(arr)
    if bad.any():
      row, col = np.argwhere(bad)[0]
      raise ClipError(f"{where}: NaN or inf in {label} at frame {row}, column {col}")
  norm = np.linalg.norm(clip.root_quat, axis=-1)
  off = np.abs(norm - 1.0) > 1e-3
  if off.any():
    row = int(np.argmax(off))
    raise ClipError(
      f"{where}: root quaternion at frame {row} has norm {norm[row]:.4f}, not 1"
    )
  lo, hi = joint_limits[:, 0], joint_limits[:, 1]
  excess = np.maximum(clip.joint_pos - hi, lo - clip.joint_pos)
  if (excess > 0.5).any():
    row, col = np.unravel_index(np.argmax(excess), excess.shape)
    raise ClipError(
      f"{where}: joint {robot.joint_names[col]!r} = {clip.joint_pos[row, col]:.2f} "
      f"at frame {row} is far outside its limits [{lo[col]:.2f}, {hi[col]:.2f}] rad "
      "(degrees read as radians?)"
    )


def require_all_joints(clip: Clip, robot: RobotSpec) -> None:
  """Formats without a joint mask would store placeholders as measured angles."""
  if clip.missing_joints:
    names = [robot.joint_names[i] for i in clip.missing_joints]
    raise ClipError(
      f"{clip.source or clip.name}: its source lacks joints {names}; this format "
      "cannot mark them unmeasured"
    )


def require_length(clip: Clip, frames: int) -> None:
  """Clips shorter than history + horizon yield no training window."""
  if clip.num_frames < frames:
    raise ClipError(
      f"{clip.source or clip.name}: {clip.num_frames} frames at {clip.fps:g} Hz, "
      f"shorter than the {frames} frames (history + horizon) a window needs"
    )
