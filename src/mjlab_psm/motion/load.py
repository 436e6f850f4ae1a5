"""One entry point for every motion format, chosen by extension and contents."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from mjlab_psm.inputs import CLIP_SUFFIXES as SUFFIXES
from mjlab_psm.inputs import csv_clip_format
from mjlab_psm.motion.bones_seed import load_bones_seed_csv
from mjlab_psm.motion.clip import Clip, ClipError
from mjlab_psm.motion.lafan import load_lafan1_csv
from mjlab_psm.motion.npz import load_tracking_npz
from mjlab_psm.robots import G1, RobotSpec


def load_clip(path: str | os.PathLike, robot: RobotSpec = G1) -> Clip:
  """`.npz`: tracking npz; `.csv` with a header: BONES-SEED; without: LAFAN1."""
  path = Path(path)
  suffix = path.suffix.lower()
  if suffix == ".npz":
    return load_tracking_npz(path, robot)
  if suffix == ".csv":
    if csv_clip_format(path, robot) == "bones_seed":
      return load_bones_seed_csv(path, robot)
    return load_lafan1_csv(path, robot)
  raise ClipError(f"{path}: unknown motion format {suffix!r}, expected {SUFFIXES}")


def load_clips(
  source: str | os.PathLike,
  robot: RobotSpec = G1,
  names: Sequence[str] = (),
  exclude: Sequence[str] = (),
) -> list[Clip]:
  """One clip file, or every `.csv`/`.npz` under a directory (recursively), in
  sorted path order; only the stems in `names` if given, none of those in
  `exclude`. A name that matches no file is refused: a misspelt held-out clip
  would otherwise leak into training."""
  source = Path(source)
  if source.is_file():
    paths = [source]
  elif source.is_dir():
    paths = sorted(
      p for p in source.rglob("*") if p.is_file() and p.suffix.lower() in SUFFIXES
    )
  else:
    raise ClipError(f"{source}: no such clip file or directory")
  if not paths:
    raise ClipError(f"{source}: no motion files ({', '.join(SUFFIXES)}) found")
  stems = {p.stem for p in paths}
  unknown = sorted((set(names) | set(exclude)) - stems)
  if unknown:
    raise FileNotFoundError(
      f"{source}: no clip named {unknown}; clips: {sorted(stems)}"
    )
  return [
    load_clip(p, robot)
    for p in paths
    if (not names or p.stem in names) and p.stem not in exclude
  ]
