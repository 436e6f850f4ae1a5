"""One entry point for every motion format, chosen by extension and contents."""

from __future__ import annotations

import os
import zipfile
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from mjlab_psm.inputs import CLIP_SUFFIXES as SUFFIXES
from mjlab_psm.inputs import csv_clip_format, motion_files
from mjlab_psm.motion.bones_seed import load_bones_seed_csv
from mjlab_psm.motion.clip import Clip, ClipError
from mjlab_psm.motion.gmr import load_gmr_pickle
from mjlab_psm.motion.humanoid_gym import is_humanoid_gym_npz, load_humanoid_gym_npz
from mjlab_psm.motion.lafan import load_lafan1_csv
from mjlab_psm.motion.npz import load_tracking_npz
from mjlab_psm.motion.protomotions import load_protomotions
from mjlab_psm.motion.sources import SourceInfo, align_ground, source_of
from mjlab_psm.robots import G1, RobotSpec


def load_clip(
  path: str | os.PathLike, robot: RobotSpec = G1, fps: float | None = None
) -> Clip:
  """`.csv` with a header: BONES-SEED, without: LAFAN1; `.npz`: humanoid-gym's
  (by its keys) or mjlab's tracking npz; `.pkl`: GMR; `.npy`: ProtoMotions.
  `fps` overrides the rate the file states (or its format's default)."""
  path = Path(path)
  suffix = path.suffix.lower()
  rate = {} if fps is None else {"fps": fps}
  if suffix == ".npz":
    if is_humanoid_gym_npz(_npz_keys(path)):
      return load_humanoid_gym_npz(path, robot, **rate)
    return load_tracking_npz(path, robot, **rate)
  if suffix == ".csv":
    if csv_clip_format(path, robot) == "bones_seed":
      return load_bones_seed_csv(path, robot, **rate)
    return load_lafan1_csv(path, robot, **rate)
  if suffix == ".pkl":
    return load_gmr_pickle(path, robot, **rate)
  if suffix == ".npy":
    return load_protomotions(path, robot, **rate)
  raise ClipError(f"{path}: unknown motion format {suffix!r}, expected {SUFFIXES}")


def clip_files(source: str | os.PathLike) -> list[Path]:
  """One clip file, or every motion file under a directory (recursively), in
  sorted path order; refused where two share a name (clips are named by stem)."""
  source = Path(source)
  if source.is_file():
    return [source]
  if not source.is_dir():
    raise ClipError(f"{source}: no such clip file or directory")
  paths = motion_files(source)
  if not paths:
    raise ClipError(f"{source}: no motion files ({', '.join(SUFFIXES)}) found")
  seen: dict[str, Path] = {}
  for p in paths:
    if p.stem in seen:
      raise ClipError(f"{source}: two clips named {p.stem!r}: {seen[p.stem]} and {p}")
    seen[p.stem] = p
  return paths


def clip_sources(source: str | os.PathLike) -> dict[str, SourceInfo]:
  """Each clip's source (`motion.sources`), by clip name."""
  return {p.stem: source_of(p, Path(source)) for p in clip_files(source)}


def load_clips(
  source: str | os.PathLike,
  robot: RobotSpec = G1,
  names: Sequence[str] = (),
  exclude: Sequence[str] = (),
) -> list[Clip]:
  """The clips of `clip_files(source)`, each with its source's name, rate and
  ground (`motion.sources`); only those in `names` if given, none of those in
  `exclude` (a name is a clip's file stem or a whole source's name). A name
  that matches nothing is refused: a misspelt held-out clip would otherwise
  leak into training."""
  paths = clip_files(source)
  infos = clip_sources(source)
  known = set(infos) | {i.name for i in infos.values()}
  unknown = sorted((set(names) | set(exclude)) - known)
  if unknown:
    raise FileNotFoundError(
      f"{source}: no clip or source named {unknown}; clips: {sorted(infos)}"
    )

  def named(stem: str, among: Sequence[str]) -> bool:
    return stem in among or infos[stem].name in among

  clips = []
  for p in paths:
    if (names and not named(p.stem, names)) or named(p.stem, exclude):
      continue
    info = infos[p.stem]
    clip = load_clip(p, robot, info.fps)
    if info.align_ground:
      clip = align_ground(clip, robot)
    clips.append(replace(clip, source_name=info.name))
  return clips


def _npz_keys(path: Path) -> list[str]:
  try:
    with np.load(path, allow_pickle=False) as data:
      return list(data.files)
  except (OSError, ValueError, zipfile.BadZipFile) as e:
    raise ClipError(f"{path}: not a readable npz file ({e})") from None
