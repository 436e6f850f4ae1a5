"""Reward weights by term name: what `train` and `reward-balance` set from `--reward-weight`."""

from __future__ import annotations

from collections.abc import Mapping

from mjlab.envs import ManagerBasedRlEnvCfg


def set_reward_weights(
  env_cfg: ManagerBasedRlEnvCfg, task: str, weights: Mapping[str, float]
) -> None:
  """Set the full-strength weight of each named reward term of `env_cfg` (a
  style curriculum ramps to these), refusing a name the task has not."""
  unknown = sorted(set(weights) - set(env_cfg.rewards))
  if unknown:
    raise ValueError(
      f"--reward-weight: task {task!r} has no reward term {unknown}; "
      f"known: {', '.join(env_cfg.rewards)}"
    )
  for name, weight in weights.items():
    env_cfg.rewards[name].weight = weight
