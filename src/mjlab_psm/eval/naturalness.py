"""Gait naturalness of one trajectory: cadence, step length, double support, arm swing.

Computed alike on a rollout and on the clip window it follows, from numpy
arrays of one trajectory at `CONTROL_FPS`: joint angles (T, J) in robot-spec order,
the features' kinematic contact flags (T, 2) (left, right; `foot_contact`
with `ContactRule`, on sole-site positions) and the (T, 25) target features.

- touchdown: the step rewards' rule (`features.touchdowns.touchdown`): a rising
  contact flag after at least `MIN_SWING` frames out of contact; the
  window's first frame is never one.
- step_frequency (Hz): touchdowns per second of one foot, as the inverse of
  the mean interval between its consecutive touchdowns, (n - 1) / (t_n - t_1),
  which the window's edges do not quantise; with fewer than two touchdowns,
  n over the window's length (0 for a robot that does not step). Mean of the
  two feet.
- step_length (m): the `step_length` descriptor |(p_L - p_R) . h| (h: root
  heading) at the touchdowns of both feet, averaged; NaN without one.
- double_support (fraction): share of the window's frames with both feet in
  contact; the whole window, not the trailing one-second `duty_cycle`
  descriptor, which also starts short at a clip's first frames.
- shoulder_swing_left/right (rad), arm_leg_phase_left/right (deg): the
  arm swing's amplitude and its phase to the opposite leg (`mjlab_psm.predictor.arm_swing`).
"""

from __future__ import annotations

import numpy as np
import torch

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.features.layout import FeatureLayout
from mjlab_psm.features.touchdowns import touchdown_flags
from mjlab_psm.predictor.arm_swing import ARM_LEG, swing_amplitude, swing_phase
from mjlab_psm.robots import G1, RobotSpec

NATURALNESS = (
  "step_frequency",
  "step_length",
  "double_support",
  "shoulder_swing_left",
  "shoulder_swing_right",
  "arm_leg_phase_left",
  "arm_leg_phase_right",
)
"""Keys of `naturalness`, in report order."""


def touchdowns(flags: np.ndarray) -> np.ndarray:
  """Frames at which one foot's (T,) contact flags touch down (module doc)."""
  return feet_touchdowns(np.asarray(flags)[:, None])[0]


def feet_touchdowns(contact: np.ndarray) -> list[np.ndarray]:
  """Each foot's touchdown frames, from (T, F) contact flags."""
  flags = touchdown_flags(torch.from_numpy(np.asarray(contact, dtype=bool)))
  return [np.flatnonzero(column) for column in flags.numpy().T]


def step_frequency(
  feet: list[np.ndarray], num_frames: int, fps: float = CONTROL_FPS
) -> float:
  """Touchdowns per second per foot (Hz), mean of the feet, from each foot's
  touchdown frames (`feet_touchdowns`) in a window of `num_frames`."""
  rates = []
  for td in feet:
    if len(td) >= 2:
      rates.append((len(td) - 1) * fps / (td[-1] - td[0]))
    else:
      rates.append(len(td) * fps / num_frames)
  return float(np.mean(rates))


def step_length(
  target: np.ndarray, feet: list[np.ndarray], robot: RobotSpec = G1
) -> float:
  """Mean `step_length` descriptor (m) of (T, 25) features at the touchdowns
  of every foot (`feet_touchdowns`)."""
  column = FeatureLayout.from_robot(robot).target_names.index("step_length")
  frames = np.concatenate(feet)
  return float(target[frames, column].mean()) if frames.size else float("nan")


def double_support(contact: np.ndarray) -> float:
  """Share of the (T, 2) flags' frames with both feet in contact."""
  return float(np.mean(contact[:, 0] & contact[:, 1]))


def naturalness(
  joint_pos: np.ndarray,
  contact: np.ndarray,
  target: np.ndarray,
  fps: float = CONTROL_FPS,
  robot: RobotSpec = G1,
) -> dict[str, float]:
  """`NATURALNESS` of one trajectory: (T, J) joints, (T, 2) contacts, (T, 25)
  target features (module doc)."""
  contact = np.asarray(contact, dtype=bool)
  feet = feet_touchdowns(contact)
  out = {
    "step_frequency": step_frequency(feet, len(contact), fps),
    "step_length": step_length(target, feet, robot),
    "double_support": double_support(contact),
  }
  for side, shoulder, hip in ARM_LEG:
    arm, leg = (joint_pos[:, i] for i in robot.index((shoulder, hip)))
    out[f"shoulder_swing_{side}"] = swing_amplitude(arm, fps)
    out[f"arm_leg_phase_{side}"] = swing_phase(arm, leg, fps)
  return {key: out[key] for key in NATURALNESS}
