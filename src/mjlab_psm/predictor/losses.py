"""Training objective of the predictor, in normalised coordinates."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import torch
from torch import Tensor

from mjlab_psm.predictor.dataset import MirrorTable, PredictorDataset, Stats
from mjlab_psm.predictor.model import MotionPredictor


class NormalizedMirror:
  """The raw-space mirror expressed on normalised vectors.

  With z = (x - m) / s and mirror(x)_i = sign_i x_{p_i}, the mirrored
  normalised vector is z'_i = (sign_i s_{p_i} / s_i) z_{p_i}
  + (sign_i m_{p_i} - m_i) / s_i. The shift is non-zero because dataset means
  are not mirror-symmetric in general, so permuting z alone would be wrong.
  """

  def __init__(self, table: MirrorTable, stats: Stats, device: torch.device | str):
    perm, sign, m, s = table.perm, table.sign, stats.mean, stats.std
    self.perm = torch.as_tensor(perm, device=device)
    self.scale = torch.as_tensor(sign * s[perm] / s, device=device)
    self.shift = torch.as_tensor((sign * m[perm] - m) / s, device=device)

  def __call__(self, z: Tensor) -> Tensor:
    return z[..., self.perm] * self.scale + self.shift


@dataclass(frozen=True)
class LossWeights:
  lambda_body: float
  smooth_waist: float
  smooth_foot: float
  smooth_duty: float
  joint_weights: Mapping[str, float] = field(default_factory=dict)
  """Weight of the upper-body joints whose name contains a key; others 1."""


class PredictorLoss:
  """Total loss and its terms for one batch (all in normalised target units).

  With prediction p and target y of shape (B, K, D), K the horizon:

  - upper = mean over b, k, upper-body joints j of (p - y)^2, weighted by
    w_j m_bj: w the `joint_weights`, m whether window b's source measured
    joint j (unmeasured joints count nothing)
  - gait = mean over b, k, gait descriptors d of (p - y)^2
  - sym = mean over b, k, channels of (f(M_in z) - M_out f(z))^2, M the
    normalised-space mirrors (`NormalizedMirror`), z the noisy input
  - reg = smooth_waist * mean (second difference over k of waist joints)^2
    + smooth_foot * mean (second difference over k of foot pitch / yaw)^2
    + smooth_duty * mean (first difference over k of duty cycle)^2;
    these discourage waist jitter, foot-angle jitter and a cadence that
    changes within one 0.2 s horizon, none of which the data supports.
  - total = upper + lambda_body * gait + lambda_sym * sym + reg
  """

  def __init__(self, ds: PredictorDataset, weights: LossWeights, device: torch.device):
    self.weights = weights
    self.num_upper = ds.num_upper
    self.mirror_history = NormalizedMirror(
      ds.mirrors["history"], ds.stats["history"], device
    )
    self.mirror_command = NormalizedMirror(
      ds.mirrors["command"], ds.stats["command"], device
    )
    self.mirror_target = NormalizedMirror(
      ds.mirrors["target"], ds.stats["target"], device
    )
    names = ds.target_names
    waist = [i for i, n in enumerate(names[: self.num_upper]) if "waist" in n]
    foot = ("left_foot_pitch", "right_foot_pitch", "left_foot_yaw", "right_foot_yaw")
    weight = [
      float(np.prod([w for key, w in weights.joint_weights.items() if key in n]))
      for n in names[: self.num_upper]
    ]
    self.joint_weight = (
      torch.tensor(weight, device=device) if any(w != 1.0 for w in weight) else None
    )
    self.waist = torch.tensor(waist, dtype=torch.long, device=device)
    self.foot = torch.tensor([names.index(n) for n in foot], device=device)
    self.duty = torch.tensor([names.index("duty_cycle")], device=device)

  def __call__(
    self,
    model: MotionPredictor,
    history: Tensor,
    command: Tensor,
    target: Tensor,
    lambda_sym: float,
    mask: Tensor | None = None,
  ) -> dict[str, Tensor]:
    """`mask` (B, target channels): the measured channels of each window."""
    w = self.weights
    batch = history.shape[0]
    if lambda_sym > 0.0:
      both = model.forward_normalized(
        torch.cat([history, self.mirror_history(history)]),
        torch.cat([command, self.mirror_command(command)]),
      )
      pred, pred_of_mirror = both[:batch], both[batch:]
      sym = (pred_of_mirror - self.mirror_target(pred)).square().mean()
    else:
      pred = model.forward_normalized(history, command)
      sym = pred.new_zeros(())
    sq = (pred - target).square()
    nu = self.num_upper
    if mask is None and self.joint_weight is None:
      upper = sq[..., :nu].mean()
    else:
      weight = sq.new_ones(sq.shape[0], 1, nu)
      if mask is not None:
        weight = weight * mask[:, None, :nu]
      if self.joint_weight is not None:
        weight = weight * self.joint_weight
      weight = weight.expand_as(sq[..., :nu])
      upper = (sq[..., :nu] * weight).sum() / weight.sum().clamp_min(1e-12)
    gait = sq[..., self.num_upper :].mean()
    duty = pred[..., self.duty]
    reg = (
      w.smooth_waist * _mean_square(_second_diff(pred[..., self.waist]))
      + w.smooth_foot * _mean_square(_second_diff(pred[..., self.foot]))
      + w.smooth_duty * _mean_square(duty[:, 1:] - duty[:, :-1])
    )
    total = upper + w.lambda_body * gait + lambda_sym * sym + reg
    return {"total": total, "upper": upper, "gait": gait, "sym": sym, "reg": reg}


def _second_diff(x: Tensor) -> Tensor:
  return x[:, 2:] - 2.0 * x[:, 1:-1] + x[:, :-2]


def _mean_square(x: Tensor) -> Tensor:
  """Mean of x^2, zero for an empty selection (e.g. a robot without waist joints)."""
  return x.square().mean() if x.numel() else x.new_zeros(())
