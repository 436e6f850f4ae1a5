"""Arm swing of one trajectory: amplitude and arm-leg phase, one definition for
the predictor's evaluation (forecast against clip) and for eval's gait
naturalness (rollout against clip).

Pure numpy and scipy, below every layer (as `constants` is): the predictor's
evaluation runs without mjlab. Angles are (T,) arrays at `CONTROL_FPS`.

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
from scipy.ndimage import gaussian_filter1d
from scipy.signal import hilbert

from mjlab_psm.constants import CONTROL_FPS

TREND_S = 0.8
"""Sigma (s) of the Gaussian trend removed from the joint angles."""
MIN_SWING_RAD = 0.01
"""Swing (rad, peak to peak) below which a limb has no phase."""
ARM_LEG = (
  ("left", "left_shoulder_pitch_joint", "right_hip_pitch_joint"),
  ("right", "right_shoulder_pitch_joint", "left_hip_pitch_joint"),
)
"""(side, shoulder pitch, opposite hip pitch)."""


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
