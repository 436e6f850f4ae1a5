"""`mjlab-psm data build`: the predictor's training windows from clips."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Annotated

from mjlab_psm.inputs import check_clips, check_positive
from mjlab_psm.scripts import EMPTY_BY_DEFAULT


@dataclass
class DataBuild:
  """Build predictor training windows (history 25, horizon 10, 50 Hz) from clips."""

  clips: Path
  """A directory of clips (LAFAN1-G1 CSV, BONES-SEED G1 CSV or mjlab npz), searched recursively, or one clip file."""
  out: Path
  """Output .npz (windows, channel names, mirror tables, statistics)."""
  exclude: Annotated[tuple[str, ...], EMPTY_BY_DEFAULT] = ()
  """Clip names (file stems) to leave out, e.g. held-out evaluation clips."""
  upper_highpass_s: float | None = None
  """Swing-only upper-body targets: mean pose + (angle - its centred moving average over this many seconds). Score such a model against raw targets."""


def run(args: DataBuild) -> None:
  check_clips("--clips", args.clips)
  check_positive("--upper-highpass-s", args.upper_highpass_s)
  from mjlab_psm.features.dataset import save_dataset, windows_from_clips

  data = windows_from_clips(
    args.clips, exclude=args.exclude, upper_highpass_s=args.upper_highpass_s
  )
  save_dataset(data, args.out)
  print(f"wrote {args.out}")
