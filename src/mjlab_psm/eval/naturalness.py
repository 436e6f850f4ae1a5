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
- shoulder_swing_left/right (rad): 95th minus 5th percentile over the window
  of the shoulder pitch less its slow trend (a Gaussian moving average of
  sigma `TREND_S`): a peak to peak that ignores spikes and slow posture
  changes and needs no contacts. For A sin(2 pi f t) it is 2 A sin(0.45 pi)
  = 1.975 A (the trend takes under 0.5 % of a swing of f >= 0.7 Hz).
- arm_leg_phase_left/right (deg, 0 to 180): phase between the detrended
  shoulder pitch and the opposite leg's hip pitch (left shoulder with right
  hip, and right with left): |arg sum_t a(t) conj(l(t))| over their analytic
  (Hilbert) signals, the amplitude-weighted circular mean of the phase
  difference. On the G1 both pitch axes point left (positive pitch swings
  the limb backwards), so 0 is in phase, as a human arm swings with the
  opposite leg, and 180 anti-phase. The sign (which one leads) is dropped so
  that a mean over trajectories cannot straddle +-180. NaN where either
  swing is below `MIN_SWING_RAD`.
"""

from __future__ import annotations

import numpy as np
import torch
from scipy.ndimage import gaussian_filter1d
from scipy.signal import hilbert

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.features.layout import FeatureLayout
from mjlab_psm.features.touchdowns import touchdown_flags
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
TREND_S = 0.8
"""Sigma (s) of the Gaussian trend removed from the joint angles."""
MIN_SWING_RAD = 0.01
"""Swing (rad, peak to peak) below which a limb has no phase."""
ARM_LEG = (
  ("left", "left_shoulder_pitch_joint", "right_hip_pitch_joint"),
  ("right", "right_shoulder_pitch_joint", "left_hip_pitch_joint"),
)
"""(side, shoulder pitch, opposite hip pitch)."""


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


def detrend(angle: np.ndarray, fps: float = CONTROL_FPS) -> np.ndarray:
  """(T,) angle less its Gaussian moving average (sigma `TREND_S`)."""
  x = np.asarray(angle, dtype=np.float64)
  return x - gaussian_filter1d(x, TREND_S * fps, mode="reflect")


def swing_amplitude(angle: np.ndarray, fps: float = CONTROL_FPS) -> float:
  """Peak-to-peak swing (rad) of a (T,) angle: 95th - 5th percentile, detrended."""
  return _spread(detrend(angle, fps))


def _spread(x: np.ndarray) -> float:
  p5, p95 = np.percentile(x, [5.0, 95.0])
  return float(p95 - p5)


def swing_phase(arm: np.ndarray, leg: np.ndarray, fps: float = CONTROL_FPS) -> float:
  """|Phase| (deg, 0 to 180) between two (T,) swinging angles (module doc)."""
  a, b = detrend(arm, fps), detrend(leg, fps)
  if min(_spread(a), _spread(b)) < MIN_SWING_RAD:
    return float("nan")
  cross = np.sum(hilbert(a) * np.conj(hilbert(b)))
  return float(abs(np.degrees(np.angle(cross))))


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
