"""PSM vs Vanilla: wall-clock time per PPO iteration, measured side by side.

Both tasks are built in one process on the same device; iterations alternate
between them (V, P, V, P, ...) after a warm-up, so drift affects both alike.
Prints per-iteration medians and the PSM/Vanilla ratio (paper: ~1.10;
target here: <= 1.03 at 4096 envs on one GPU), the median and range of
the ratio within each round (the run-to-run noise), and each task's first,
untimed iteration, which carries what a run pays once at start
(`--compile`'s compilation, graph capture, the allocator). PSM's style curriculum is
dropped, so every style term runs at full weight as in most of training (a
zero-weight term is skipped: with the curriculum, the first iterations would
time PSM without its rewards); `--style-curriculum` keeps it.
`--predictor-dtype float16` runs PSM's predictor in half precision
(`StyleStateCfg.predictor_dtype`), `--compile` its per-step feature code
through torch.compile (`StyleStateCfg.compile`; compiled in the warm-up),
`--cuda-graph` replays its per-step update and gait match from CUDA graphs
(`StyleStateCfg.cuda_graph`, the package's default on CUDA; recorded in the
warm-up; without the flag PSM runs eager here), and
`--fused-style` gives PSM its nine style rewards as one reward term
(`fused_style.py`, benchmark only) and times it beside the same PSM with
nine (`psm_unfused`), `--with-uncompiled-psm` times the same PSM without
`--compile` beside it (`psm_uncompiled`: what compiling gains inside the
graphs), and `--with-eager-psm` times PSM with none of these in the same
rounds too. `--reward-weight NAME W` sets a term's weight in each task that
has it (`track_turn_rate`: on in PSM, off in Vanilla; `style_arm_swing` in PSM).

    python benchmarks/psm_overhead.py --num-envs 4096 --device cuda
    python benchmarks/psm_overhead.py --num-envs 4096 --device cuda --predictor-dtype float16
    python benchmarks/psm_overhead.py --num-envs 4096 --device cuda --cuda-graph
    python benchmarks/psm_overhead.py --device cuda --cuda-graph --with-eager-psm
    python benchmarks/psm_overhead.py --device cuda --cuda-graph --predictor-dtype float16 --fused-style --with-eager-psm
    python benchmarks/psm_overhead.py --device cuda --cuda-graph --predictor-dtype float16 --compile --with-uncompiled-psm
    CUDA_VISIBLE_DEVICES= python benchmarks/psm_overhead.py --num-envs 64 --device cpu
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from dataclasses import asdict

from psm_step_ops import (
  TASKS,
  benchmark_env_cfg,
  device_name,
  parse_device_args,
  sync,
)


def build(
  task: str,
  num_envs: int,
  device: str,
  log_dir: str,
  curriculum: bool,
  dtype: str,
  compile_features: bool,
  cuda_graph: bool,
  fused_style: bool,
  reward_weights: dict[str, float],
):
  from mjlab.envs import ManagerBasedRlEnv
  from mjlab.rl import RslRlVecEnvWrapper
  from mjlab.tasks.registry import load_rl_cfg, load_runner_cls

  env_cfg = benchmark_env_cfg(
    task,
    num_envs,
    dtype,
    curriculum,
    compile_features,
    cuda_graph,
    fused_style,
    reward_weights,
  )
  agent_cfg = load_rl_cfg(task)
  env = RslRlVecEnvWrapper(ManagerBasedRlEnv(cfg=env_cfg, device=device))
  runner = load_runner_cls(task)(env, asdict(agent_cfg), log_dir, device)
  return runner


def timed_iteration(runner, device: str) -> float:
  """Seconds of one PPO iteration, the device synchronised on both sides."""
  sync(device)
  t0 = time.perf_counter()
  runner.learn(1)
  sync(device)
  return time.perf_counter() - t0


def main() -> None:
  ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  ap.add_argument("--rounds", type=int, default=5, help="timed iterations per task")
  ap.add_argument(
    "--style-curriculum",
    action="store_true",
    help="keep PSM's style curriculum: its first iterations run the style "
    "terms at weight 0 (skipped), so this times the start of training only",
  )
  ap.add_argument(
    "--with-eager-psm",
    action="store_true",
    help="also time PSM eager in float32 (no graphs, no compile) in the same "
    "rounds: what --predictor-dtype, --compile or --cuda-graph gain on this card",
  )
  ap.add_argument(
    "--with-uncompiled-psm",
    action="store_true",
    help="with --compile, also time the same PSM without it in the same rounds",
  )
  args = parse_device_args(ap)
  if args.with_uncompiled_psm and not args.compile:
    ap.error("--with-uncompiled-psm compares against --compile: pass both")
  options = (args.predictor_dtype, args.compile, args.cuda_graph, args.fused_style)
  jobs = {k: (t, options) for k, t in TASKS.items()}
  if args.fused_style:  # the same PSM with its nine terms, in the same rounds
    jobs["psm_unfused"] = (TASKS["psm"], (*options[:3], False))
  if args.with_uncompiled_psm:
    jobs["psm_uncompiled"] = (TASKS["psm"], (options[0], False, *options[2:]))
  if args.with_eager_psm:
    jobs["psm_eager"] = (TASKS["psm"], ("float32", False, False, False))
  times: dict[str, list[float]] = {k: [] for k in jobs}
  with tempfile.TemporaryDirectory() as tmp:
    runners = {
      k: build(
        t,
        args.num_envs,
        args.device,
        f"{tmp}/{k}",
        args.style_curriculum,
        *opts,
        args.reward_weights,
      )
      for k, (t, opts) in jobs.items()
    }
    first: dict[str, float] = {}
    for k, r in runners.items():
      first[k] = timed_iteration(r, args.device)
    for _ in range(args.rounds):
      for k, r in runners.items():
        times[k].append(timed_iteration(r, args.device))
  med = {k: statistics.median(v) for k, v in times.items()}
  name = device_name(args.device)
  steps = args.num_envs * 24
  style = "curriculum (weights 0 at first)" if args.style_curriculum else "full weights"
  print(
    f"device: {name}, envs: {args.num_envs}, timed iterations per task: "
    f"{args.rounds}, style terms: {style}, predictor {args.predictor_dtype}, "
    f"compiled features: {args.compile}, CUDA graphs: {args.cuda_graph}, "
    f"fused style rewards: {args.fused_style}, "
    f"reward weights set: {args.reward_weights or 'none'}"
  )
  for k, v in med.items():
    print(
      f"  {k:<14} {v:.3f} s/iteration  ({steps / v:,.0f} env-steps/s); "
      f"first iteration {first[k]:.1f} s"
    )
  for k in (k for k in jobs if k != "vanilla"):
    print(f"  {k} / vanilla iteration-time ratio: {med[k] / med['vanilla']:.3f}")
    # Each round's PSM iteration follows its Vanilla one: their ratio cancels
    # the drift the two medians would each carry; its spread shows the noise.
    paired = sorted(p / v for v, p in zip(times["vanilla"], times[k], strict=True))
    print(
      f"    paired per-round ratio: median {statistics.median(paired):.3f}, "
      f"range {paired[0]:.3f}-{paired[-1]:.3f} over {len(paired)} rounds"
    )


if __name__ == "__main__":
  main()
