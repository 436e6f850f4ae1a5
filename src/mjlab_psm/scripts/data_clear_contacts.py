"""`mjlab-psm data clear-contacts`: clips' arms moved out of the robot's body."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from mjlab_psm.inputs import InputError, check_clips, check_positive


@dataclass
class DataClearContacts:
  """Move clips' arms out of the robot's body and write them as npz clips."""

  clips: Path
  """A directory of clips (LAFAN1-G1 CSV, BONES-SEED G1 CSV or mjlab npz), or one clip file."""
  out: Path
  """Output directory: <clip name>.npz at 50 Hz, for every command that reads clips (data build, predictor train, eval, G1-Tracking's --motion-file)."""
  clearance: float = 0.01
  """Distance (m) kept between any two of the robot's collision geoms."""


def run(args: DataClearContacts) -> None:
  check_clips("--clips", args.clips)
  check_positive("--clearance", args.clearance)
  if args.out.resolve() == args.clips.resolve():
    raise InputError(f"--out {args.out}: must not be the --clips directory")
  from mjlab_psm.motion import load_clips, write_tracking_npz
  from mjlab_psm.motion.clearance import (
    ClearanceCfg,
    ClearanceReport,
    clear_self_contacts,
  )
  from mjlab_psm.robots import G1

  cfg = ClearanceCfg(clearance=args.clearance)  # refuses bad settings first
  clips = load_clips(args.clips)  # refuses two clips of one name (one <name>.npz)
  args.out.mkdir(parents=True, exist_ok=True)
  rows = []
  for clip in clips:
    cleared, report = clear_self_contacts(clip, G1, cfg)
    write_tracking_npz(cleared, args.out / f"{clip.name}.npz", G1)
    rows.append(report.row())
  print(ClearanceReport.header())
  print("\n".join(rows))
  print(f"wrote {len(clips)} clips to {args.out}")
