"""PSM vs Vanilla: torch ops per env step, split by where they are issued.

At GPU sizes the env step is kernel-launch bound, so the op count (not FLOPs)
is what PSM's iteration-time overhead follows. Both tasks are built on the CPU
with a few envs and stepped with zero actions under torch.profiler; the style
curriculum is dropped so every style reward runs (late-training cost).

Per env step it prints two counts per part: every aten op, nested ones
included (an op called inside another counts too), and the innermost compute
ops (non-view, non-allocation aten ops with no such op inside them): about one
kernel launch each on a GPU. Parts: the whole env step, the StyleState update,
its all-env part (what `StyleStateCfg.cuda_graph` records), its predictor call,
the gait match (`StyleState._write_gait`: the present's
descriptors measured from simulator state and all gait kernels, once per step
for all gait rewards, also recorded), the upper-body reward's recorded part
and the reward manager (all terms). It also estimates the launches left
outside the three graphs with `cuda_graph`.
`--fused-style` counts PSM with its style rewards as one term
(`fused_style.py`). Figures only.

    CUDA_VISIBLE_DEVICES= python benchmarks/psm_step_ops.py --num-envs 16
"""

from __future__ import annotations

import argparse
import os
from collections import Counter
from collections.abc import Callable, Mapping

TASKS = {"vanilla": "G1-Velocity-Vanilla", "psm": "G1-Velocity-PSM"}
PARTS = {
  "env step": "ops/env_step",
  "StyleState update": "ops/style_update",
  "  all-env update": "ops/update_all",
  "  predictor call": "ops/predictor",
  "  non-predictor": None,
  "gait match": "ops/match",
  "upper-body reward": "ops/upper_body",
  "reward terms": "ops/rewards",
}
NO_KERNEL = {
  "aten::_reshape_alias",
  "aten::alias",
  "aten::as_strided_",
  "aten::chunk",
  "aten::cudnn_is_acceptable",
  "aten::detach_",
  "aten::resolve_conj",
  "aten::resolve_neg",
  "aten::result_type",
  "aten::scalar_tensor",
  "aten::to",
  "aten::unsafe_split",
  "aten::as_strided",
  "aten::detach",
  "aten::empty",
  "aten::empty_like",
  "aten::empty_strided",
  "aten::expand",
  "aten::flatten",
  "aten::lift_fresh",
  "aten::narrow",
  "aten::permute",
  "aten::reshape",
  "aten::resize_",
  "aten::select",
  "aten::slice",
  "aten::split",
  "aten::squeeze",
  "aten::t",
  "aten::transpose",
  "aten::unbind",
  "aten::unflatten",
  "aten::unsqueeze",
  "aten::view",
  "aten::_unsafe_view",
}


HOST_SYNC = {"aten::nonzero", "aten::_local_scalar_dense"}
"""Ops that wait for the device on a GPU: boolean indexing, `.item()`, `len()` of
a nonzero, `.tolist()`; each drains the queue the launch-bound step relies on."""


def _scalar_conversion(ev) -> bool:
  """A Python number wrapped for a CPU op: on a GPU it is an argument, no kernel."""
  shapes = ev.input_shapes
  return ev.name in ("aten::to", "aten::_to_copy") and bool(shapes) and shapes[0] == []


def _labelled(fn: Callable, label: str) -> Callable:
  import torch

  def wrapped(*args, **kwargs):
    with torch.profiler.record_function(label):
      return fn(*args, **kwargs)

  return wrapped


def parse_device_args(ap: argparse.ArgumentParser) -> argparse.Namespace:
  """Adds the device benchmarks' --num-envs, --device, --predictor-dtype,
  --compile and --cuda-graph, parses, and hides CUDA for a CPU run (before
  torch or Warp starts)."""
  ap.add_argument("--num-envs", type=int, default=4096)
  ap.add_argument("--device", default="cuda")
  ap.add_argument(
    "--predictor-dtype", choices=("float32", "float16"), default="float32"
  )
  ap.add_argument(
    "--compile",
    action="store_true",
    help="PSM's per-step feature code through torch.compile (StyleStateCfg.compile)",
  )
  ap.add_argument(
    "--cuda-graph",
    action="store_true",
    help="PSM's per-step update and gait match replayed from CUDA graphs "
    "(StyleStateCfg.cuda_graph)",
  )
  _add_fused_style(ap)
  args = ap.parse_args()
  if args.device == "cpu":
    os.environ["CUDA_VISIBLE_DEVICES"] = ""
  check_reward_weights(ap, args)
  return args


def _add_fused_style(ap: argparse.ArgumentParser) -> None:
  ap.add_argument(
    "--fused-style",
    action="store_true",
    help="PSM's nine style rewards as one reward term (fused_style.py; "
    "benchmark only: what the fusion would save)",
  )
  ap.add_argument(
    "--reward-weight",
    nargs=2,
    action="append",
    default=[],
    metavar=("NAME", "W"),
    help="a reward term's weight in each task that has it, e.g. track_turn_rate "
    "2.0 (on in PSM, off in Vanilla) or style_arm_swing 0 (PSM)",
  )


def check_reward_weights(ap: argparse.ArgumentParser, args: argparse.Namespace) -> None:
  """--reward-weight as a dict (args.reward_weights), each name some task's term."""
  from mjlab.tasks.registry import load_env_cfg

  try:
    args.reward_weights = {name: float(w) for name, w in args.reward_weight}
  except ValueError as e:
    ap.error(f"--reward-weight: {e}")
  terms = {n for task in TASKS.values() for n in load_env_cfg(task).rewards}
  unknown = sorted(set(args.reward_weights) - terms)
  if unknown:
    ap.error(f"--reward-weight: no task has a reward term {unknown}")


def sync(device: str) -> None:
  """Wait for the device's queue (nothing to wait for on the CPU)."""
  if device != "cpu":
    import torch

    torch.cuda.synchronize()


def device_name(device: str) -> str:
  import torch

  return torch.cuda.get_device_name() if device != "cpu" else "cpu"


def benchmark_env_cfg(
  task: str,
  num_envs: int,
  predictor_dtype: str = "float32",
  curriculum: bool = False,
  compile_features: bool = False,
  cuda_graph: bool = False,
  fused_style: bool = False,
  reward_weights: Mapping[str, float] | None = None,
):
  """The task's env config at `num_envs`; without `curriculum` PSM's style
  curriculum is dropped, so every style term runs at full weight (mjlab skips
  a zero-weight term); `fused_style`: its style rewards as one term;
  `reward_weights`: weights of the terms of these names that the task has
  (`track_turn_rate` in both tasks, on in PSM only; `style_arm_swing` in
  PSM's)."""
  from fused_style import fuse_style_terms
  from mjlab.tasks.registry import load_env_cfg

  from mjlab_psm.tasks.weights import set_reward_weights

  if fused_style and curriculum:
    raise ValueError("fused_style drops the style terms the curriculum names")

  cfg = load_env_cfg(task)
  cfg.scene.num_envs = num_envs
  weights = reward_weights or {}
  set_reward_weights(cfg, task, {k: w for k, w in weights.items() if k in cfg.rewards})
  if not curriculum:
    cfg.curriculum.pop("style", None)
  if "psm" in cfg.commands:
    cfg.commands["psm"].predictor_dtype = predictor_dtype
    cfg.commands["psm"].compile = compile_features
    cfg.commands["psm"].cuda_graph = cuda_graph
    if fused_style:
      fuse_style_terms(cfg)
  return cfg


def build(
  task: str,
  num_envs: int,
  device: str = "cpu",
  wrap: Callable[[Callable, str], Callable] = _labelled,
  predictor_dtype: str = "float32",
  compile_features: bool = False,
  cuda_graph: bool = False,
  fused_style: bool = False,
  reward_weights: Mapping[str, float] | None = None,
):
  """The task's env with its style curriculum dropped and each part of PARTS
  wrapped by `wrap(fn, label)` (but the predictor inside a CUDA graph)."""
  from mjlab.envs import ManagerBasedRlEnv

  cfg = benchmark_env_cfg(
    task,
    num_envs,
    predictor_dtype,
    compile_features=compile_features,
    cuda_graph=cuda_graph,
    fused_style=fused_style,
    reward_weights=reward_weights,
  )
  env = ManagerBasedRlEnv(cfg, device=device)
  env.reward_manager.compute = wrap(env.reward_manager.compute, PARTS["reward terms"])
  if "psm" in env.command_manager.active_terms:
    state = env.command_manager.get_term("psm")
    state._update_command = wrap(state._update_command, PARTS["StyleState update"])
    state._write_all = wrap(state._write_all, PARTS["  all-env update"])
    state._write_gait = wrap(state._write_gait, PARTS["gait match"])
    for term in upper_body_terms(env):
      term._write = wrap(term._write, PARTS["upper-body reward"])
    if not cuda_graph:  # recorded in the update's graph: no syncs inside it
      state.predictor = wrap(state.predictor, PARTS["  predictor call"])
  return env


def upper_body_terms(env) -> list:
  """The env's `style_upper_body` term objects (a fused term holds its own)."""
  from mjlab_psm.style.rewards import style_upper_body

  rm = env.reward_manager
  funcs = [rm.get_term_cfg(name).func for name in rm.active_terms]
  funcs += [f for func in funcs for _, f, _ in getattr(func, "others", ())]
  return [f for f in funcs if isinstance(f, style_upper_body)]


def count_ops(env, steps: int, warmup: int) -> tuple[dict[str, Counter], Counter]:
  """Per label: aten ops (all, compute) over `steps` steps; and label call counts."""
  import torch
  from torch.profiler import ProfilerActivity, profile, record_function

  action = torch.zeros(env.num_envs, env.action_manager.total_action_dim)
  env.reset()
  for _ in range(warmup):
    env.step(action)
  with profile(activities=[ProfilerActivity.CPU], record_shapes=True) as prof:
    for _ in range(steps):
      with record_function(PARTS["env step"]):
        env.step(action)
  ops: dict[str, Counter] = {}
  calls: Counter = Counter()
  labels = {v for v in PARTS.values() if v}
  kernel: dict[int, bool] = {}
  holds: dict[int, bool] = {}

  def holds_kernel(ev) -> bool:
    """Whether `ev` or an op inside it launches; marks innermost compute ops."""
    if ev.id not in holds:
      if _scalar_conversion(ev):
        stack = [ev]
        while stack:
          e = stack.pop()
          kernel[e.id] = holds[e.id] = False
          stack += e.cpu_children
        return False
      inner = any([holds_kernel(c) for c in ev.cpu_children])
      own = ev.name.startswith("aten::") and ev.name not in NO_KERNEL and not inner
      kernel[ev.id], holds[ev.id] = own, own or inner
    return holds[ev.id]

  events = prof.events()
  for ev in events:
    if ev.cpu_parent is None:
      holds_kernel(ev)  # top-down, so whole scalar conversions drop out
  for ev in events:
    if not ev.name.startswith("aten::"):
      if ev.name in labels:
        calls[ev.name] += 1
      continue
    if ev.name in HOST_SYNC:
      calls["host syncs"] += 1
    compute = kernel[ev.id]
    seen = set()
    parent = ev.cpu_parent
    while parent is not None:
      if parent.name in labels and parent.name not in seen:
        seen.add(parent.name)
        c = ops.setdefault(parent.name, Counter())
        c["all"] += 1
        c["compute"] += compute
      parent = parent.cpu_parent
  return ops, calls


def main() -> None:
  ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  ap.add_argument("--num-envs", type=int, default=16)
  ap.add_argument("--steps", type=int, default=20, help="profiled env steps per task")
  ap.add_argument("--warmup", type=int, default=30, help="env steps before profiling")
  _add_fused_style(ap)
  args = ap.parse_args()
  os.environ["CUDA_VISIBLE_DEVICES"] = ""
  check_reward_weights(ap, args)
  import torch

  torch.set_num_threads(1)
  per_step: dict[str, dict[str, tuple[float, float]]] = {}
  calls: dict[str, Counter] = {}
  for key, task in TASKS.items():
    env = build(
      task,
      args.num_envs,
      fused_style=args.fused_style,
      reward_weights=args.reward_weights,
    )
    ops, calls[key] = count_ops(env, args.steps, args.warmup)
    env.close()
    per_step[key] = {
      label: (ops.get(label, Counter())["all"], ops.get(label, Counter())["compute"])
      for label in filter(None, PARTS.values())
    }
    upd, pred = (
      per_step[key][PARTS["StyleState update"]],
      per_step[key][PARTS["  predictor call"]],
    )
    per_step[key]["non-predictor"] = (upd[0] - pred[0], upd[1] - pred[1])
  n = args.steps
  print(
    f"aten ops per env step (cpu, {args.num_envs} envs, {n} steps); "
    "all = nested ops counted, compute = innermost non-view ops; "
    f"reward weights set: {args.reward_weights or 'none'}"
  )
  head = f"{'part':<25}{'vanilla':>16}{'psm':>16}{'psm/vanilla':>16}"
  print(head)
  print(f"{'':<25}" + f"{'all':>8}{'compute':>8}" * 2 + f"{'all':>8}{'compute':>8}")
  for name, label in PARTS.items():
    key = label or "non-predictor"
    div = {k: n for k in TASKS}
    if label == PARTS["gait match"]:
      div = {k: max(calls[k][label], 1) for k in TASKS}
    v = [x / div["vanilla"] for x in per_step["vanilla"][key]]
    p = [x / div["psm"] for x in per_step["psm"][key]]
    ratio = "".join(
      f"{a / b:>8.3f}" if b else f"{'-':>8}" for a, b in zip(p, v, strict=True)
    )
    print(f"{name:<25}{v[0]:>8.0f}{v[1]:>8.0f}{p[0]:>8.0f}{p[1]:>8.0f}{ratio}")
  m = calls["psm"][PARTS["gait match"]] / n
  print(f"gait match row: per call, {m:g} call(s) per PSM env step")
  syncs = {k: calls[k]["host syncs"] / n for k in TASKS}
  print(
    f"host syncs per env step (nonzero, item, tolist): vanilla {syncs['vanilla']:g}, "
    f"psm {syncs['psm']:g}"
  )
  step, update, match, upper = (
    per_step["psm"][PARTS[k]][1] / n
    for k in ("env step", "  all-env update", "gait match", "upper-body reward")
  )
  graphed = step - update - match - upper + 3
  vanilla = per_step["vanilla"][PARTS["env step"]][1] / n
  print(
    f"with StyleStateCfg.cuda_graph (estimate): {graphed:.0f} launches per PSM env "
    f"step outside the three graphs (compute ops less the recorded ones, plus 3 "
    f"replays), Vanilla {vanilla:.0f}: {graphed / vanilla:.3f}x"
  )


if __name__ == "__main__":
  main()
