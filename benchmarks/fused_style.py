"""PSM's nine style rewards as one reward term, to time the fusion first.

mjlab's reward manager wraps every term in ~7 launches of its own (weight,
dt, nan_to_num, the two sums, the logged value), so the nine style terms
(`style_upper_body` and eight `style_gait`) cost ~80 launches per env step
outside the CUDA graphs (`psm_step_ops.py`). `fuse_style_terms(cfg)` swaps
them, in a benchmark's config only, for one term that returns their weighted
sum from the same term objects (the eight gait rewards as one product with
their weights): the same reward, one term's launches, no per-term log.
`psm_overhead.py --fused-style` then times what the fusion would buy before
the package's API (one weight per term, per-term logs, the curriculum's term
list) changes for it. Run alone, it checks on the CPU that the fused term
equals the weighted sum of the nine:

    CUDA_VISIBLE_DEVICES= python benchmarks/fused_style.py
"""

from __future__ import annotations

import inspect
import os
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # torch and mjlab load after a CPU run has hidden CUDA
  import torch
  from mjlab.managers.reward_manager import RewardTermCfg

STYLE_PREFIX = "style_"


class style_fused:
  """sum_k w_k r_k over the style terms given as `terms` (name -> cfg): the
  gait terms as one product of `StyleState.gait_rewards()` with their weights
  by column, the others (r_up) called as they are."""

  def __init__(self, cfg: RewardTermCfg, env):
    import torch

    from mjlab_psm.style.config import STATE
    from mjlab_psm.style.rewards import style_gait

    self.state = env.command_manager.get_term(STATE)
    self.gait_weights = torch.zeros(
      len(self.state.layout.target_names), device=env.device
    )
    self.others = []
    for t in cfg.params["terms"].values():
      func = t.func(cfg=t, env=env) if inspect.isclass(t.func) else t.func
      if isinstance(func, style_gait):
        self.gait_weights[func.column] += t.weight
      else:
        self.others.append((t.weight, func, t.params))

  def __call__(self, env, terms: dict[str, RewardTermCfg]) -> torch.Tensor:
    del terms
    total = self.state.gait_rewards() @ self.gait_weights
    for weight, func, params in self.others:
      total = total + func(env, **params) * weight
    return total


def fuse_style_terms(cfg) -> None:
  """Replace the style rewards of an env config by one `style_fused` term."""
  from mjlab.managers.reward_manager import RewardTermCfg

  style = {k: v for k, v in cfg.rewards.items() if k.startswith(STYLE_PREFIX)}
  if not style:
    raise ValueError("no style_* reward terms to fuse")
  for name in style:
    del cfg.rewards[name]
  cfg.rewards["style"] = RewardTermCfg(
    func=style_fused, weight=1.0, params={"terms": style}
  )


def check(num_envs: int = 4, steps: int = 40) -> float:
  """Largest |fused - sum of the nine terms' weighted values| over `steps`
  env steps of G1-Velocity-PSM (curriculum dropped: full weights)."""
  import torch
  from mjlab.envs import ManagerBasedRlEnv
  from mjlab.managers.reward_manager import RewardTermCfg
  from psm_step_ops import benchmark_env_cfg

  env = ManagerBasedRlEnv(benchmark_env_cfg("G1-Velocity-PSM", num_envs), "cpu")
  manager = env.reward_manager
  style = {
    n: manager.get_term_cfg(n)
    for n in manager.active_terms
    if n.startswith(STYLE_PREFIX)
  }
  fused_cfg = RewardTermCfg(func=style_fused, weight=1.0, params={"terms": style})
  fused = style_fused(fused_cfg, env)
  action = torch.zeros(num_envs, env.action_manager.total_action_dim)
  env.reset()
  worst, nonzero = 0.0, False
  for _ in range(steps):
    env.step(action)
    separate = sum(t.func(env, **t.params) * t.weight for t in style.values())
    value = fused(env, **fused_cfg.params)
    worst = max(worst, float((value - separate).abs().max()))
    nonzero |= bool(value.abs().max() > 0)
  env.close()
  if not nonzero:
    raise SystemExit("the style reward stayed 0: nothing was compared")
  return worst


if __name__ == "__main__":
  os.environ["CUDA_VISIBLE_DEVICES"] = ""
  print(f"max |fused - separate| over 40 steps, 4 envs: {check():.3g}")
