"""PSM vs Vanilla: milliseconds per env step, by part, on the device.

`psm_overhead.py` gives the PSM/Vanilla iteration-time ratio; this says where
PSM's extra time goes, with the parts of `psm_step_ops.py` (StyleState
update, its predictor call, the gait match, the reward terms).
Each part is timed between two device synchronisations, which removes the
overlap of the GPU's queue with Python: the parts show where time is spent,
and the unsynchronised env step (timed separately, first) is the true total.
Zero actions, style curriculum dropped (every style term runs). Figures only.

    python benchmarks/psm_step_time.py --num-envs 4096 --device cuda
    python benchmarks/psm_step_time.py --num-envs 4096 --device cuda --predictor-dtype float16
    python benchmarks/psm_step_time.py --num-envs 4096 --device cuda --compile
    python benchmarks/psm_step_time.py --num-envs 4096 --device cuda --cuda-graph
"""

from __future__ import annotations

import argparse
import time
from collections import Counter
from collections.abc import Callable

from psm_step_ops import PARTS, TASKS, build, device_name, parse_device_args, sync


class PartTimer:
  """Seconds per part of PARTS, recorded only while `active`."""

  def __init__(self, device: str):
    self.device = device
    self.active = False
    self.seconds: Counter = Counter()

  def wrap(self, fn: Callable, label: str) -> Callable:
    def wrapped(*a, **kw):
      if not self.active:
        return fn(*a, **kw)
      sync(self.device)
      t0 = time.perf_counter()
      out = fn(*a, **kw)
      sync(self.device)
      self.seconds[label] += time.perf_counter() - t0
      return out

    return wrapped


def step_times(env, steps: int, warmup: int, timer: PartTimer) -> float:
  """Seconds per unsynchronised env step; then fills `timer` with the
  synchronised parts' seconds over a second run of `steps` steps."""
  import torch

  device = timer.device
  action = torch.zeros(env.num_envs, env.action_manager.total_action_dim, device=device)
  env.reset()
  with torch.inference_mode():
    for _ in range(warmup):
      env.step(action)
    sync(device)
    t0 = time.perf_counter()
    for _ in range(steps):
      env.step(action)
    sync(device)
    free = (time.perf_counter() - t0) / steps
    timer.active = True
    for _ in range(steps):
      sync(device)
      t0 = time.perf_counter()
      env.step(action)
      sync(device)
      timer.seconds[PARTS["env step"]] += time.perf_counter() - t0
  return free


def main() -> None:
  ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  ap.add_argument("--steps", type=int, default=48)
  ap.add_argument(
    "--warmup",
    type=int,
    default=100,
    help="untimed steps first: past the zero-action robots' first fall and "
    "reset (~72 steps), whose one-time costs would otherwise land in the "
    "timing of the task that runs first",
  )
  args = parse_device_args(ap)
  rows: dict[str, dict[str, float]] = {}
  for key, task in TASKS.items():
    timer = PartTimer(args.device)
    env = build(
      task,
      args.num_envs,
      args.device,
      timer.wrap,
      args.predictor_dtype,
      args.compile,
      args.cuda_graph,
      args.fused_style,
      args.reward_weights,
    )
    free = step_times(env, args.steps, args.warmup, timer)
    env.close()
    rows[key] = {k: 1e3 * v / args.steps for k, v in timer.seconds.items()}
    rows[key]["unsynchronised env step"] = 1e3 * free
  print(
    f"ms per env step ({device_name(args.device)}, {args.num_envs} envs, {args.steps} steps, "
    f"predictor {args.predictor_dtype}, compiled features: {args.compile}, "
    f"CUDA graphs: {args.cuda_graph}); "
    "parts synchronised, see the docstring"
  )
  print(f"{'part':<26}{'vanilla':>10}{'psm':>10}{'psm - vanilla':>15}")
  for label in ["unsynchronised env step", *filter(None, PARTS.values())]:
    name = next((k for k, v in PARTS.items() if v == label), label)
    v, p = rows["vanilla"].get(label, 0.0), rows["psm"].get(label, 0.0)
    print(f"{name:<26}{v:>10.2f}{p:>10.2f}{p - v:>15.2f}")


if __name__ == "__main__":
  main()
