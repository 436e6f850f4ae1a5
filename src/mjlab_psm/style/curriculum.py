"""Locomotion first, style later: ramps of the style weights in PPO iterations.

mjlab runs curricula only at resets and counts env steps
(`env.common_step_counter`), so thresholds given in PPO iterations are
converted with `steps_per_iteration` (rsl-rl's `num_steps_per_env`, 24 by
default: change both together).

- lambda_upper ramps 0 -> 1 over `upper_iters` (start, end): scales the
  upper-body style term(s), and fades the upper-body posture shaping that would
  pull the arms back to the default pose.
- lambda_gait ramps over `gait_iters`, starting later: scales the gait terms,
  and fades the generic gait-phase shaping (swing-height and clearance terms)
  down to `shaping_floor` of its weight.
- steering terms switch on at `upper_iters[0]`, at full weight: the style's
  sway starts there, and with it the need to pay steering over a gait cycle.
The weights in the config are the full-strength ones; this term multiplies
them, so CLI overrides of a weight keep working.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch
from mjlab.managers.curriculum_manager import CurriculumTermCfg

if TYPE_CHECKING:
  from mjlab.envs import ManagerBasedRlEnv


def ramp(x: float, start: float, end: float) -> float:
  if end <= start:
    return float(x >= start)
  return min(max((x - start) / (end - start), 0.0), 1.0)


class style_curriculum:
  def __init__(self, cfg: CurriculumTermCfg, env: ManagerBasedRlEnv):
    p = cfg.params
    groups = (
      "upper_terms",
      "gait_terms",
      "steering_terms",
      "upper_shaping_terms",
      "gait_shaping_terms",
    )
    self.base = {
      name: env.reward_manager.get_term_cfg(name).weight
      for group in groups
      for name in p.get(group, ())
    }

  def __call__(
    self,
    env: ManagerBasedRlEnv,
    env_ids: torch.Tensor,
    upper_terms: tuple[str, ...],
    gait_terms: tuple[str, ...],
    upper_shaping_terms: tuple[str, ...],
    gait_shaping_terms: tuple[str, ...],
    upper_iters: tuple[float, float],
    gait_iters: tuple[float, float],
    shaping_floor: float,
    steps_per_iteration: int,
    steering_terms: tuple[str, ...] = (),
  ) -> dict[str, torch.Tensor]:
    del env_ids
    it = env.common_step_counter / steps_per_iteration
    lam_up, lam_gait = ramp(it, *upper_iters), ramp(it, *gait_iters)
    steer = ramp(it, upper_iters[0], upper_iters[0])
    fade_up = 1.0 - (1.0 - shaping_floor) * lam_up
    fade_gait = 1.0 - (1.0 - shaping_floor) * lam_gait
    for names, scale in (
      (upper_terms, lam_up),
      (gait_terms, lam_gait),
      (steering_terms, steer),
      (upper_shaping_terms, fade_up),
      (gait_shaping_terms, fade_gait),
    ):
      for name in names:
        env.reward_manager.get_term_cfg(name).weight = self.base[name] * scale
    return {"lambda_upper": torch.tensor(lam_up), "lambda_gait": torch.tensor(lam_gait)}
