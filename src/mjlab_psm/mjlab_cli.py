"""`mjlab train|play|list-envs ...`: one command in front of mjlab's own scripts.

mjlab 1.6 installs separate `train`, `play` and `list-envs` scripts; this
forwards `mjlab <script> ARGS` to the same function with the same arguments,
so `mjlab train G1-Velocity-PSM` works once mjlab-psm is installed.

mjlab's `train` defaults to `--gpu-ids [0]`, which fails with an IndexError
where torch sees no CUDA device; here it trains on the CPU instead when no
`--gpu-ids` is given (`play` picks the CPU itself).

`mjlab train` ends, as `mjlab-psm train` does, by listing what the run wrote
and the `mjlab play` command that replays it. `mjlab play TASK --style-ghost
...` (a task with PSM terms) also draws the style target as a translucent ghost
robot beside the robot (`style.ghost`).
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable
from pathlib import Path
from types import ModuleType

from mjlab_psm.notices import torchscript_notices_hidden

SCRIPTS = {
  "train": "mjlab.scripts.train",
  "play": "mjlab.scripts.play",
  "list-envs": "mjlab.scripts.list_envs",
}

GPU_FLAGS = ("--gpu-ids", "--gpu_ids")
GHOST_FLAG = "--style-ghost"


def gpu_ids_given(args: list[str]) -> list[str] | None:
  """The values of `--gpu-ids` in `args` (None when absent)."""
  for i, arg in enumerate(args):
    flag, eq, value = arg.partition("=")
    if flag in GPU_FLAGS:
      if eq:
        return [value]
      rest = args[i + 1 :]
      end = next((j for j, a in enumerate(rest) if a.startswith("-")), len(rest))
      return rest[:end]
  return None


def train_args(args: list[str], cuda: bool) -> list[str]:
  """`mjlab train` arguments that run where torch sees CUDA devices or not:
  `--gpu-ids None` appended without CUDA unless given; GPUs asked for
  without CUDA are refused (`SystemExit` with the reason)."""
  gpu_ids = gpu_ids_given(args)
  if cuda or gpu_ids == ["None"] or "-h" in args or "--help" in args:
    return args
  if gpu_ids is not None:
    raise SystemExit(
      f"error: --gpu-ids {' '.join(gpu_ids)}: torch sees no CUDA device here; "
      "leave --gpu-ids out (or pass --gpu-ids None) to train on the CPU"
    )
  print("mjlab train: torch sees no CUDA device; training on the CPU", flush=True)
  return [*args, "--gpu-ids", "None"]


def style_ghost_args(play: ModuleType, args: list[str]) -> list[str]:
  """`mjlab play` arguments without `--style-ghost`, `play.run_play` made to
  load its config with the style ghost; a registered task without PSM terms
  is refused (`SystemExit` with the reason)."""
  from mjlab_psm.style.ghost import with_style_ghost

  load = with_style_ghost(play.load_env_cfg)
  if args and args[0] in play.list_tasks():
    try:
      load(args[0], play=True)
    except ValueError as e:
      raise SystemExit(f"error: {GHOST_FLAG}: task {args[0]!r}: {e}") from None
  play.load_env_cfg = load
  return [a for a in args if a != GHOST_FLAG]


def reporting(launch: Callable) -> Callable:
  """mjlab's `launch_training`, followed by the list of what the run wrote."""
  from mjlab_psm.scripts.train import report_new_run, run_dirs

  def launch_and_report(task_id: str, args=None):
    experiment_dir = Path(args.log_root) / args.agent.experiment_name
    before = run_dirs(experiment_dir)
    launch(task_id=task_id, args=args)
    motion = args.env.commands.get("motion")
    motion_file = getattr(motion, "motion_file", None) or None
    report_new_run(experiment_dir, before, task_id, motion_file)

  return launch_and_report


def main(argv: list[str] | None = None) -> None:
  argv = sys.argv[1:] if argv is None else argv
  if not argv or argv[0] in ("-h", "--help") or argv[0] not in SCRIPTS:
    print("usage: mjlab {train,play,list-envs} [ARGS...]")
    print("Forwards to mjlab's own scripts; e.g. `mjlab train G1-Velocity-PSM`.")
    sys.exit(0 if not argv or argv[0] in ("-h", "--help") else 2)
  name, rest = argv[0], argv[1:]
  with torchscript_notices_hidden():
    if name == "train" and rest and not rest[0].startswith("-"):
      import torch

      # NVML's count, as mjlab's select_gpus takes it: it leaves CUDA
      # uninitialised, so mjlab can still narrow CUDA_VISIBLE_DEVICES.
      rest = train_args(rest, torch.cuda.device_count() > 0)
    module = importlib.import_module(SCRIPTS[name])
    if name == "train":
      module.launch_training = reporting(module.launch_training)
    if name == "play" and GHOST_FLAG in rest:
      rest = style_ghost_args(module, rest)
    sys.argv = [f"mjlab {name}", *rest]
    module.main()


if __name__ == "__main__":
  main()
