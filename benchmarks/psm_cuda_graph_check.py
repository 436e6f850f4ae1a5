"""`StyleStateCfg.cuda_graph` on the device: graphed outputs equal eager ones.

A G1-Velocity-PSM env with CUDA graphs takes random actions in 0.7 s
episodes (time-outs reset envs after paid style rewards); every replay of
the per-step update, the gait match and the upper-body reward is repeated
by the eager code from the same state (the tensors they write are saved and
restored around the replay). Prints the largest difference per written
tensor and exits 1 if a float differs by more than --atol or any flag or
count differs. The tests cannot do this: they never see a GPU. `--device
cpu` is a dry run of the plumbing with the graphs off (the "graphed" side is
then the eager code itself), which the tests run so that a broken script
costs no device time. `--compile`: the graphs record torch.compile's
kernels, and the reference stays the eager code (on the CPU: compiled vs
eager, graphs off). Time it with `psm_overhead.py --cuda-graph [--compile]`.

    python benchmarks/psm_cuda_graph_check.py --num-envs 4096 [--compile]
    python benchmarks/psm_cuda_graph_check.py --device cpu --num-envs 4 --steps 40
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Sequence
from functools import partial

UPPER = ("upper-body reward", "NaN count (r_up)")
"""What `style_upper_body._write_reward` writes (`_writes()`)."""


def checked(
  graphed: Callable[[], None],
  eager: Callable[[], None],
  state: Sequence,
  names: Sequence[str],
  worst: dict,
) -> Callable[[], None]:
  """`graphed`, each replay repeated by `eager` from the same state and the
  tensors they wrote compared (the eager results are kept)."""

  def run() -> None:
    before = [x.clone() for x in state]
    graphed()
    replayed = [x.clone() for x in state]
    for x, saved in zip(state, before, strict=True):
      x.copy_(saved)
    eager()
    for name, a, b in zip(names, replayed, state, strict=True):
      diff = (
        (a - b).abs().max().item()
        if a.is_floating_point()
        else float((a != b).sum().item())
      )
      key = (name, a.is_floating_point())
      worst[key] = max(worst.get(key, 0.0), diff)

  return run


def eager(owner, write: Callable[[], None], **eager_fns) -> Callable[[], None]:
  """`write` with `owner`'s compiled functions (`--compile`), named by
  `eager_fns`, swapped for those eager versions: the reference is the eager
  code, whatever the graphs recorded."""

  def run() -> None:
    compiled = {name: getattr(owner, name) for name in eager_fns}
    for name, fn in eager_fns.items():
      setattr(owner, name, fn)
    try:
      write()
    finally:
      for name, fn in compiled.items():
        setattr(owner, name, fn)

  return run


def main() -> None:
  ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  ap.add_argument("--num-envs", type=int, default=4096)
  ap.add_argument("--steps", type=int, default=60)
  ap.add_argument("--atol", type=float, default=1e-4)
  ap.add_argument("--device", choices=("cuda", "cpu"), default="cuda")
  ap.add_argument(
    "--compile",
    action="store_true",
    help="the graphs record torch.compile's kernels (StyleStateCfg.compile); "
    "on the CPU: compiled == eager",
  )
  args = ap.parse_args()
  device, dry_run = args.device, args.device == "cpu"
  if dry_run:
    os.environ["CUDA_VISIBLE_DEVICES"] = ""  # before torch or Warp start

  import torch
  from mjlab.envs import ManagerBasedRlEnv
  from psm_step_ops import benchmark_env_cfg

  from mjlab_psm.style.rewards import masked_pose_reward

  cfg = benchmark_env_cfg(
    "G1-Velocity-PSM",
    args.num_envs,
    compile_features=args.compile,
    cuda_graph=not dry_run,
  )
  cfg.episode_length_s = 0.7  # 35 steps: 25 of history, then paid rewards
  env = ManagerBasedRlEnv(cfg, device=device)
  state = env.command_manager.get_term("psm")
  worst: dict = {}
  # The reference: the unwrapped writers (what the graphs recorded) with the
  # eager functions in them.
  update, gait = state.buffers.named_tensors(), state.match.named_tensors()
  state._write_all = checked(
    state._write_all,
    eager(state, partial(state._write_update, None), all_envs=state.some_envs),
    tuple(update.values()),
    tuple(update),
    worst,
  )
  state._write_gait = checked(
    state._write_gait,
    eager(state, state._write_gait_rewards, all_envs=state.some_envs),
    tuple(gait.values()),
    tuple(gait),
    worst,
  )
  r_up = env.reward_manager.get_term_cfg("style_upper_body").func
  r_up._write = checked(
    r_up._write,
    eager(r_up, r_up._write_reward, _reward=masked_pose_reward),
    r_up._writes(),
    UPPER,
    worst,
  )
  gen = torch.Generator(device=device).manual_seed(0)
  dim = env.action_manager.total_action_dim
  resets = paid = 0
  env.reset()
  with torch.inference_mode():  # as in rsl-rl's rollouts
    for _ in range(args.steps):
      action = torch.rand(args.num_envs, dim, generator=gen, device=device)
      _, _, terminated, truncated, _ = env.step(2.0 * action - 1.0)
      resets += int(terminated.sum() + truncated.sum())
      paid += int(state.buffers.forecast_valid.sum())
  env.close()
  print(
    f"{args.steps} steps, {args.num_envs} envs, {resets} resets, {paid} paid forecasts"
  )
  failed = resets == 0 or paid == 0
  failed |= len(worst) != len(update) + len(gait) + len(UPPER)  # one not replayed
  for (name, is_float), diff in worst.items():
    bad = diff > args.atol if is_float else diff > 0
    failed |= bad
    kind = "max |diff|" if is_float else "mismatches"
    print(f"  {name:<20} {kind} {diff:.3g}{'  FAIL' if bad else ''}")
  checked_side = {
    (False, False): "graphed",
    (False, True): "graphed compiled",
    (True, False): "eager (CPU dry run, graphs off)",
    (True, True): "compiled (CPU, graphs off)",
  }[(dry_run, args.compile)]
  verdict = f"ok: {checked_side} == eager"
  print("FAIL" if failed else verdict)
  sys.exit(1 if failed else 0)


if __name__ == "__main__":
  main()
