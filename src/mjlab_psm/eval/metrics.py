"""Per-trajectory metrics and their mean +- std.

- Style: the rollout's target features (17 upper-body joints, 8 gait
  descriptors) come from the same `target_step` / contact-rule code as the
  clip's, and each block is compared with the source clip slice by DTW
  (`mjlab_psm.eval.dtw`) with the style rewards' kernel widths
  (`PsmStyleCfg().upper_sigma` per joint, `.gait_sigma` per descriptor).
- Velocity: the planar error ||u_xy - v_xy|| (m/s) of the measured yaw-frame
  root twist against the command; RMSE over a trajectory, and the yaw-rate
  RMSE (rad/s) beside it, with its steering part: the yaw rate smoothed over
  a gait cycle as the clips' commands are, against the command (a human-like
  pelvis turns back and forth with every step, which the yaw-rate RMSE counts
  as error too).
- Recovery: after a disturbance at step k_e, T_vel is the time until the
  planar error first drops below `eps` and stays below it for `hold` steps.
  The search ends at the next disturbance (or the trajectory's end); an event
  whose window ends first is censored, one during which the robot falls is a
  fall (with neither T_vel nor post-disturbance error). The post-disturbance
  error is the mean planar error over `post` steps from the disturbance.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import torch
from scipy.stats import binomtest

from mjlab_psm.constants import CONTROL_FPS, GAIT_NAMES
from mjlab_psm.eval.dtw import dtw
from mjlab_psm.eval.results import RateStat, Stat
from mjlab_psm.eval.rollout import Rollouts
from mjlab_psm.features.command import smooth_twist
from mjlab_psm.features.gait import ContactRule, duty_cycle
from mjlab_psm.features.layout import FeatureLayout
from mjlab_psm.features.offline import SMOOTH_WINDOW
from mjlab_psm.features.pose import BodyPose
from mjlab_psm.features.vectors import target_step
from mjlab_psm.robots import G1, RobotSpec
from mjlab_psm.style.config import PsmStyleCfg
from mjlab_psm.style.kernels import joint_sigmas


@dataclass(frozen=True)
class StyleSigmas:
  upper: np.ndarray
  """(17,) rad, upper-body joint order."""
  gait: np.ndarray
  """(8,) `GAIT_NAMES` order."""

  @staticmethod
  def from_style(
    style: PsmStyleCfg | None = None, robot: RobotSpec = G1
  ) -> StyleSigmas:
    style = style or PsmStyleCfg()
    upper = joint_sigmas(style.upper_sigma, robot.upper_body_joints)
    return StyleSigmas(
      np.asarray(upper, dtype=np.float64),
      np.asarray([style.gait_sigma[n] for n in GAIT_NAMES], dtype=np.float64),
    )


def target_features(
  r: Rollouts, robot: RobotSpec = G1, rule: ContactRule | None = None
) -> np.ndarray:
  """(N, T, 25) target features of every frame, as the clips' are computed."""
  rule = rule or ContactRule()
  names = ("joint_pos", "root_pos", "root_quat", "foot_pos", "foot_quat")
  pose = BodyPose(*(torch.from_numpy(getattr(r, k)) for k in names))
  duty = duty_cycle(torch.from_numpy(r.contact(rule)), rule.duty_window)
  out = target_step(FeatureLayout.from_robot(robot), pose, duty)
  return out.numpy().astype(np.float64)


def style_dtw(
  target: np.ndarray, reference: np.ndarray, sigmas: StyleSigmas
) -> tuple[float, float]:
  """(upper-body DTW, gait DTW) of (T, 25) features against a (T', 25) reference."""
  n = sigmas.upper.shape[0]
  return (
    dtw(target[:, :n], reference[:, :n], sigmas.upper),
    dtw(target[:, n:], reference[:, n:], sigmas.gait),
  )


def planar_error(r: Rollouts) -> np.ndarray:
  """(N, T) ||u_xy - v_xy|| (m/s)."""
  return np.linalg.norm(r.command[..., :2] - r.twist[..., :2], axis=-1)


def rmse(x: np.ndarray) -> float:
  return float(np.sqrt(np.mean(np.square(x)))) if x.size else float("nan")


def steering_rate(rate: np.ndarray) -> np.ndarray:
  """A yaw-rate series (T,) over a gait cycle, smoothed as the clips' commands
  are (`SMOOTH_WINDOW`, edge-padded): the steering without the sway."""
  series = torch.from_numpy(np.asarray(rate, dtype=np.float64))[:, None]
  return smooth_twist(series, SMOOTH_WINDOW)[:, 0].numpy()


def steering_rmse(rate: np.ndarray, command: np.ndarray) -> float:
  """RMSE (rad/s) of the smoothed yaw rate against the commanded one."""
  return rmse(steering_rate(rate) - command) if len(rate) else float("nan")


@dataclass(frozen=True)
class Recovery:
  outcome: str
  """'recovered', 'censored' (window ended first) or 'fell'."""
  t_vel: float
  """Seconds to recover; NaN unless recovered."""
  post_error: float
  """Mean planar error (m/s) over the `post` steps after the event; NaN if it fell."""


def recovery(
  err: np.ndarray,
  start: int,
  stop: int,
  fall_step: int,
  eps: float,
  hold: int,
  post: int,
  dt: float = 1.0 / CONTROL_FPS,
) -> Recovery:
  """Recovery after a disturbance at `start` within [start, stop) (module doc)."""
  if 0 <= fall_step < stop:
    return Recovery("fell", float("nan"), float("nan"))
  window = err[start:stop]
  if len(window) < hold:
    return Recovery("censored", float("nan"), float("nan"))
  post_error = float(window[:post].mean())
  below = window < eps
  runs = np.convolve(below.astype(np.int64), np.ones(hold, dtype=np.int64), "valid")
  hits = np.flatnonzero(runs == hold)
  if len(hits) == 0:
    return Recovery("censored", float("nan"), post_error)
  return Recovery("recovered", float(hits[0] * dt), post_error)


def stat(values: Iterable[float]) -> Stat:
  """Mean, std and count of the finite values (mean and std None when there are
  none).

  The std is the sample std (n - 1): over two replicas the population std
  would understate the spread by sqrt(2). With one value it is None, not 0.
  """
  x = np.asarray([v for v in values if np.isfinite(v)], dtype=np.float64)
  if x.size == 0:
    return Stat(None, None, 0)
  std = float(x.std(ddof=1)) if x.size > 1 else None
  return Stat(float(x.mean()), std, int(x.size))


def rate_stat(flags: np.ndarray, replica: np.ndarray) -> RateStat:
  """Percentage of True flags: mean +- std over replicas (seeds) of each one's
  rate, the pooled count of True flags, and its Wilson 95 % interval (%).

  With a few dozen rollouts the std over two replicas says little; the pooled
  interval says how far apart two rates must be to differ.
  """
  flags = np.asarray(flags, dtype=bool)
  if flags.size == 0:
    return RateStat(None, None, 0, 0, None)
  rates = [100.0 * flags[replica == s].mean() for s in np.unique(replica)]
  by_replica = stat(rates)
  count = int(flags.sum())
  ci = binomtest(count, int(flags.size)).proportion_ci(0.95, method="wilson")
  return RateStat(
    by_replica.mean,
    by_replica.std,
    int(flags.size),
    count,
    (100.0 * ci.low, 100.0 * ci.high),
  )
