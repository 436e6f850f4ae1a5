"""`mjlab-psm export`: a checkpoint as its task's ONNX policy (and a slim checkpoint)."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from mjlab_psm.inputs import check_clips, check_policy_checkpoint


@dataclass
class Export:
  """Export a checkpoint (e.g. carried back from the GPU) as the task's ONNX policy."""

  checkpoint: Path
  """An rsl-rl checkpoint (model_N.pt, full or slim; GPU ones load on CPU)."""
  out: Path
  """Output .onnx file."""
  task: str = "G1-Velocity-PSM"
  """The task the checkpoint was trained on."""
  motion_file: Path | None = None
  """Tracking tasks only (G1-Tracking, G1-Tracking-FullBody): the clip the policy tracks."""
  slim_checkpoint: Path | None = None
  """Also write the checkpoint without Adam's moments here (a third of the size; resumes with fresh moments)."""


def run(args: Export) -> None:
  os.environ["CUDA_VISIBLE_DEVICES"] = ""
  check_policy_checkpoint("--checkpoint", args.checkpoint)
  if args.motion_file is not None:
    check_clips("--motion-file", args.motion_file)
  from mjlab_psm.tasks.export import export_onnx, slim_checkpoint

  path = export_onnx(args.task, args.checkpoint, args.out, args.motion_file)
  print(f"wrote {path}")
  if args.slim_checkpoint is not None:
    print(f"wrote {slim_checkpoint(args.checkpoint, args.slim_checkpoint)}")
