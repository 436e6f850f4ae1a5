"""mjlab's tracking motion file (what mjlab's `tasks/tracking/mdp/commands.py` loads).

Same keys, shapes and dtypes as `mjlab/scripts/csv_to_npz.py` writes: `fps` as a
one-element array, then float32 `joint_pos`, `joint_vel` (T, J) in the entity's
joint order and `body_pos_w`, `body_quat_w` (wxyz), `body_lin_vel_w`,
`body_ang_vel_w` (T, B, .) world frame, in the entity's body order. The G1
entity's joint order is the spec's and its body order is the compiled model's
minus the world (`RobotKinematics.body_names`); tests check both against a real
mjlab `Entity`.

Unlike csv_to_npz, poses come from mujoco forward kinematics rather than a
simulator step and velocities from finite differences, so no GPU or W&B is
needed and the output goes where the caller says.
"""

from __future__ import annotations

import os
import zipfile
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.motion.atomic import atomic_open
from mjlab_psm.motion.clip import Clip, ClipError, require_all_joints
from mjlab_psm.motion.ingest import check, finish, kinematics_for, require_keys
from mjlab_psm.motion.resample import resample
from mjlab_psm.robots import G1, RobotSpec

KEYS = (
  "fps",
  "joint_pos",
  "joint_vel",
  "body_pos_w",
  "body_quat_w",
  "body_lin_vel_w",
  "body_ang_vel_w",
)


def angular_velocity(quat: np.ndarray, dt: float) -> np.ndarray:
  """World-frame angular velocity (T, ..., 3) of wxyz orientations (T, ..., 4).

  Central differences inside, one-sided at the ends, as `np.gradient` does for
  positions: w_i = log(q_next * q_prev^-1) / ((next - prev) dt).
  """
  t = quat.shape[0]
  nxt = np.minimum(np.arange(t) + 1, t - 1)
  prv = np.maximum(np.arange(t) - 1, 0)
  lead = quat.shape[1:-1]
  flat = quat.reshape(t, -1, 4)
  rot_next = Rotation.from_quat(flat[nxt].reshape(-1, 4), scalar_first=True)
  rot_prev = Rotation.from_quat(flat[prv].reshape(-1, 4), scalar_first=True)
  rotvec = (rot_next * rot_prev.inv()).as_rotvec().reshape(t, *lead, 3)
  span = ((nxt - prv) * dt).reshape(t, *([1] * (len(lead) + 1)))
  return rotvec / span


def write_tracking_npz(
  clip: Clip, path: str | os.PathLike, robot: RobotSpec = G1
) -> None:
  """The clip at 50 Hz as an mjlab tracking npz; no file if it is invalid."""
  check(clip, robot)
  require_all_joints(clip, robot)
  clip = resample(clip, CONTROL_FPS)
  if clip.num_frames < 2:
    raise ClipError(f"{clip.source or clip.name}: need 2+ frames for velocities")
  kin = kinematics_for(robot).forward(clip)
  dt = 1.0 / clip.fps
  arrays = {
    "joint_pos": clip.joint_pos,
    "joint_vel": np.gradient(clip.joint_pos, dt, axis=0),
    "body_pos_w": kin.body_pos_w,
    "body_quat_w": kin.body_quat_w,
    "body_lin_vel_w": np.gradient(kin.body_pos_w, dt, axis=0),
    "body_ang_vel_w": angular_velocity(kin.body_quat_w, dt),
  }
  arrays = {k: v.astype(np.float32) for k, v in arrays.items()}
  with atomic_open(path, "wb") as f:
    np.savez(f, fps=np.array([clip.fps]), **arrays)


def load_tracking_npz(
  path: str | os.PathLike, robot: RobotSpec = G1, fps: float | None = None
) -> Clip:
  """Root (the spec's root body) pose and joints of a tracking npz, at 50 Hz
  (`fps` overrides the file's rate)."""
  path = Path(path)
  body_names = kinematics_for(robot).body_names
  try:
    data = np.load(path)
  except (OSError, ValueError, zipfile.BadZipFile) as e:
    raise ClipError(f"{path}: not a readable npz file ({e})") from None
  with data:
    require_keys(path, data.files, KEYS, "a tracking motion file")
    rate = np.asarray(data["fps"], dtype=np.float64).reshape(-1)
    body_pos, body_quat = data["body_pos_w"], data["body_quat_w"]
    joint_pos = data["joint_pos"]
  if rate.size != 1:
    raise ClipError(f"{path}: 'fps' must hold one number, got {rate.size}")
  t, nb = (body_pos.shape[0] if body_pos.ndim else 0), len(body_names)
  if body_pos.shape != (t, nb, 3) or body_quat.shape != (t, nb, 4):
    raise ClipError(
      f"{path}: body arrays {body_pos.shape}, {body_quat.shape} do not match the "
      f"{nb} bodies of {robot.name}"
    )
  root = body_names.index(robot.root_body)
  clip = Clip(
    name=path.stem,
    fps=float(fps if fps is not None else rate[0]),
    root_pos=body_pos[:, root].astype(np.float64),
    root_quat=body_quat[:, root].astype(np.float64),
    joint_pos=joint_pos.astype(np.float64),
    source=str(path),
  )
  return finish(clip, robot)
