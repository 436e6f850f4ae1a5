"""The style state's episode metrics, logged by mjlab at each reset."""

from __future__ import annotations

import torch

from mjlab_psm.constants import GAIT_NAMES
from mjlab_psm.style.buffers import MatchBuffers, StyleBuffers


def episode_metrics(
  buffers: StyleBuffers, match: MatchBuffers, env_ids: torch.Tensor
) -> dict[str, float]:
  """Mean online errors of the episodes of `env_ids` that scored any, and the
  non-finite counts; clears those episodes' sums.

  Resets come nearly every step with thousands of envs: one device-to-host
  transfer for all of them, no boolean indexing.
  """
  steps = buffers.err_steps[env_ids]
  seen = steps > 0
  per_env = buffers.err_sum[env_ids] / steps.clamp_min(1.0)[:, None]
  packed = torch.cat(
    [
      torch.where(seen[:, None], per_env, 0.0).sum(0).double(),
      seen.sum().double()[None],
      buffers.nonfinite_count.double()[None],
      match.nonfinite_rewards.double()[None],
    ]
  ).tolist()
  *err_sums, n_seen, nonfinite_forecasts, nonfinite_rewards = packed
  out: dict[str, float] = {}
  if n_seen > 0:
    out["upper_body_rmse"] = err_sums[0] / n_seen
    for i, name in enumerate(GAIT_NAMES):
      out[f"{name}_abs_error"] = err_sums[1 + i] / n_seen
  out["nonfinite_forecasts"] = nonfinite_forecasts
  out["nonfinite_rewards"] = nonfinite_rewards
  buffers.err_sum[env_ids] = 0.0
  buffers.err_steps[env_ids] = 0.0
  return out
