"""`StyleStateCfg.cuda_graph` on the device: graphed outputs equal eager ones.

A G1-Velocity-PSM env with CUDA graphs takes random actions in 0.7 s
episodes (time-outs reset envs after paid style rewards); every replay of
the per-step update and of the gait match is repeated by the eager function
on the same inputs. Prints the largest difference per output and exits 1 if
a float differs by more than --atol or any flag or count differs. The tests
cannot do this: they never see a GPU. Time it with `psm_overhead.py
--cuda-graph`.

    python benchmarks/psm_cuda_graph_check.py --num-envs 4096
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from functools import partial

OUTPUTS = {
  "update": (
    "history", "measured", "contacts", "cues", "steps", "forecast",
    "forecast_valid", "error row", "error counted", "non-finite count",
  ),
  "gait match": ("gait rewards", "NaN count"),
}  # fmt: skip


def checked(graphed: Callable, eager: Callable, name: str, worst: dict) -> Callable:
  """`graphed`, each call's outputs compared with `eager`'s on the same inputs."""

  def run(*args):
    out = graphed(*args)
    for i, (a, b) in enumerate(zip(out, eager(*args), strict=True)):
      diff = (
        (a - b).abs().max().item()
        if a.is_floating_point()
        else float((a != b).sum().item())
      )
      key = (name, i, a.is_floating_point())
      worst[key] = max(worst.get(key, 0.0), diff)
    return out

  return run


def main() -> None:
  ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  ap.add_argument("--num-envs", type=int, default=4096)
  ap.add_argument("--steps", type=int, default=60)
  ap.add_argument("--atol", type=float, default=1e-4)
  args = ap.parse_args()

  import torch
  from mjlab.envs import ManagerBasedRlEnv
  from psm_step_ops import benchmark_env_cfg

  from mjlab_psm.mdp.style_state import match_now

  cfg = benchmark_env_cfg("G1-Velocity-PSM", args.num_envs, cuda_graph=True)
  cfg.episode_length_s = 0.7  # 35 steps: 25 of history, then paid rewards
  env = ManagerBasedRlEnv(cfg, device="cuda")
  state = env.command_manager.get_term("psm")
  worst: dict = {}
  eager_match = partial(match_now, state.layout, state.cfg.contact)
  state._update_all = checked(state._update_all, state._update_eager, "update", worst)
  state._match = checked(state._match, eager_match, "gait match", worst)
  gen = torch.Generator(device="cuda").manual_seed(0)
  dim = env.action_manager.total_action_dim
  resets = paid = 0
  env.reset()
  with torch.inference_mode():  # as in rsl-rl's rollouts
    for _ in range(args.steps):
      action = torch.rand(args.num_envs, dim, generator=gen, device="cuda")
      _, _, terminated, truncated, _ = env.step(2.0 * action - 1.0)
      resets += int(terminated.sum() + truncated.sum())
      paid += int(state.forecast_valid.sum())
  env.close()
  print(
    f"{args.steps} steps, {args.num_envs} envs, {resets} resets, {paid} paid forecasts"
  )
  failed = resets == 0 or paid == 0
  for (name, i, is_float), diff in sorted(worst.items()):
    bad = diff > args.atol if is_float else diff > 0
    failed |= bad
    kind = "max |diff|" if is_float else "mismatches"
    label = f"{name}: {OUTPUTS[name][i]}"
    print(f"  {label:<28} {kind} {diff:.3g}{'  FAIL' if bad else ''}")
  print("FAIL" if failed else "ok: graphed == eager")
  sys.exit(1 if failed else 0)


if __name__ == "__main__":
  main()
