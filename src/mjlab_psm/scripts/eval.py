"""`mjlab-psm eval`: policies through the evaluation protocol, with its report."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Literal

import tyro

from mjlab_psm.eval.config import ProtocolCfg
from mjlab_psm.inputs import (
  check_at_least,
  check_clips,
  check_out_dir,
  check_policy_args,
  use_device,
)

HELD_OUT = ("walk1_subject2", "walk3_subject2")
"""The LAFAN1-G1 clips of the subject that no predictor or policy here trains on."""


@dataclass
class Eval:
  """Evaluate policies: style DTW, velocity tracking, falls and push recovery."""

  policy: tyro.conf.UseAppendAction[tuple[str, ...]]
  """NAME=[TASK[@CLIP]:]PATH (.pt, .onnx or 'zero'); TASK default: G1-Velocity-Vanilla. A tracking task needs @CLIP, the stem of the evaluated clip it tracks (e.g. G1-Tracking@walk1_subject2:model_500.pt): it runs that clip's windows only, following the clip, with the same pushes. One NAME given for trackers of one task on different clips (one policy per clip) is one method, their trajectories pooled."""
  clips: Path
  """Directory of clips (or one clip file) whose walking gives the schedules (and the clips that tracking policies play)."""
  out: Path
  """Output directory: metrics.json, report.md, PNG figures."""
  clip_names: tuple[str, ...] = HELD_OUT
  """Clip names (file stems) in --clips to use (walk1_subject2 and walk3_subject2 are the held-out subject's); empty: all."""
  device: Literal["cpu", "cuda"] = "cpu"
  """'cpu' or 'cuda' (GPU 0)."""
  num_envs: int = 64
  """Parallel envs (trajectories run in batches of this size)."""
  max_windows: int | None = None
  """At most this many schedules per clip; default: all windows."""
  scripted: bool = True
  """Also run the scripted schedules (forward, lateral, turns, accel-decel; velocity tasks only)."""
  seed: int = 0
  """Base seed of the envs' randomisation and resets."""
  protocol: Annotated[ProtocolCfg, tyro.conf.OmitArgPrefixes] = field(
    default_factory=ProtocolCfg
  )


def check(args: Eval) -> None:
  """Refuse bad flags and files before mjlab's import."""
  check_policy_args("--policy", args.policy)
  check_at_least("--num-envs", args.num_envs, 1)
  check_at_least("--max-windows", args.max_windows, 1)
  args.protocol.check()
  check_out_dir("--out", args.out)
  check_clips("--clips", args.clips)


def run(args: Eval) -> None:
  device = use_device(args.device)
  check(args)
  from mjlab_psm.eval.run import run_report

  run_report(
    args.policy,
    args.clips,
    args.out,
    args.protocol,
    clip_names=args.clip_names,
    max_windows=args.max_windows,
    scripted=args.scripted,
    device=device,
    num_envs=args.num_envs,
    seed=args.seed,
  )
