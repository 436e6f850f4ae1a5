"""`mjlab-psm`: data, predictor, evaluation and the default training job."""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import tyro

from mjlab_psm.motion.clip import ClipError


@dataclass
class DataBuild:
  """Build predictor training windows (history 25, horizon 10, 50 Hz) from clips."""

  clips: Path
  """Directory of clips (LAFAN1-G1 CSV, BONES-SEED G1 CSV or mjlab npz)."""
  out: Path
  """Output .npz (windows, channel names, mirror tables, statistics)."""
  exclude: tuple[str, ...] = ()
  """Clip names (file stems) to leave out, e.g. held-out evaluation clips."""


def data_build(args: DataBuild) -> None:
  from mjlab_psm.features.dataset import build_dataset, save_dataset
  from mjlab_psm.motion import load_clips

  clips = [c for c in load_clips(args.clips) if c.name not in args.exclude]
  data, summary = build_dataset(clips)
  save_dataset(data, args.out)
  print(summary.table())
  print(f"wrote {args.out}")


@dataclass
class Train:
  """Train a policy with mjlab (default: a short CPU run of G1-Velocity-PSM)."""

  task: str = "G1-Velocity-PSM"
  num_envs: int = 8
  iterations: int = 3
  """PPO iterations (24 env steps each)."""
  device: str = "cpu"
  """'cpu', or 'cuda' for GPU 0 (use `mjlab train` for multi-GPU)."""
  log_root: str = "logs/rsl_rl"


def train(args: Train) -> None:
  if args.device == "cpu":
    os.environ["CUDA_VISIBLE_DEVICES"] = ""
  from dataclasses import replace

  from mjlab.scripts.train import TrainConfig, launch_training
  from mjlab.tasks.registry import list_tasks

  if args.task not in list_tasks():
    raise ValueError(f"unknown task {args.task!r}; known: {', '.join(list_tasks())}")
  cfg = TrainConfig.from_task(args.task)
  cfg.env.scene.num_envs = args.num_envs
  cfg.agent.max_iterations = args.iterations
  gpu_ids = None if args.device == "cpu" else [0]
  launch_training(args.task, replace(cfg, log_root=args.log_root, gpu_ids=gpu_ids))


COMMANDS: dict[str, tuple[type, Callable]] = {
  "train": (Train, train),
  "data build": (DataBuild, data_build),
}


def _usage() -> str:
  lines = ["usage: mjlab-psm COMMAND [OPTIONS]", "", "commands:"]
  for name, (cfg, _) in COMMANDS.items():
    doc = (cfg.__doc__ or "").strip().splitlines()[0]
    lines.append(f"  {name:<18}{doc}")
  lines.append("\nRun 'mjlab-psm COMMAND --help' for its options.")
  return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
  argv = sys.argv[1:] if argv is None else argv
  for name, (cfg, func) in COMMANDS.items():
    words = name.split()
    if argv[: len(words)] == words:
      args = tyro.cli(cfg, args=argv[len(words) :], prog=f"mjlab-psm {name}")
      try:
        func(args)
      except (ClipError, FileNotFoundError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        sys.exit(1)
      return
  print(
    _usage(),
    file=sys.stderr if argv and argv[0] not in ("-h", "--help") else sys.stdout,
  )
  sys.exit(0 if not argv or argv[0] in ("-h", "--help") else 2)


if __name__ == "__main__":
  os.environ.setdefault("MJLAB_WARP_QUIET", "1")
  main()
