"""Data sources: folders of clips from one dataset, described by `source.json`.

A source is a folder (e.g. `../shared/data/twist2_g1_walk/`) of clip files in
the formats `load_clip` reads. A `source.json` in it says what the files
cannot, every key optional:

| key            | default           | meaning                                         |
| -------------- | ----------------- | ----------------------------------------------- |
| `name`         | the folder's name | the source's name in figures and model cards    |
| `licence`      | `""`              | the data's licence, for the model card          |
| `fps`          | `null`            | frame rate of its clips, over the files' own    |
| `train`        | `true`            | `false`: evaluation only (never trained on)     |
| `align_ground` | `false`           | shift each clip so its soles stand at z = 0     |

A clip's source is the nearest folder at or above it, up to the folder the
clips were loaded from, that holds a `source.json`; without one, the root
itself where clip files lie directly in it (a source folder loaded on its
own), else the first folder level below it (a folder of source folders).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, fields, replace
from pathlib import Path

import numpy as np

from mjlab_psm.inputs import CLIP_SUFFIXES
from mjlab_psm.motion.clip import Clip, ClipError
from mjlab_psm.motion.ingest import kinematics_for
from mjlab_psm.robots import RobotSpec

SOURCE_FILE = "source.json"


@dataclass(frozen=True)
class SourceInfo:
  name: str
  licence: str = ""
  fps: float | None = None
  """Frame rate of the source's clips, overriding what the files state."""
  train: bool = True
  """False for evaluation-only data (no licence to train on and ship weights)."""
  align_ground: bool = False
  """Shift each clip vertically so that its lower sole's median height is 0:
  for retargetings whose ground is not the plane z = 0."""


def read_source_info(folder: Path) -> SourceInfo:
  """The folder's `source.json` (its name by default), or defaults without one."""
  path = folder / SOURCE_FILE
  if not path.is_file():
    return SourceInfo(name=folder.name)
  try:
    raw = json.loads(path.read_text())
  except (json.JSONDecodeError, UnicodeDecodeError) as e:
    raise ClipError(f"{path}: not valid JSON ({e})") from None
  known = {f.name for f in fields(SourceInfo)}
  if not isinstance(raw, dict) or set(raw) - known:
    unknown = sorted(set(raw) - known) if isinstance(raw, dict) else raw
    raise ClipError(f"{path}: unknown keys {unknown}; known: {sorted(known)}")
  info = SourceInfo(**{"name": folder.name, **raw})
  if info.fps is not None and not (isinstance(info.fps, int | float) and info.fps > 0):
    raise ClipError(f"{path}: 'fps' must be a positive number, got {info.fps!r}")
  for key in ("train", "align_ground"):
    if not isinstance(getattr(info, key), bool):
      raise ClipError(f"{path}: {key!r} must be true or false")
  return info


def source_of(path: Path, root: Path) -> SourceInfo:
  """The source of the clip file `path` loaded from `root` (module doc)."""
  path, root = path.absolute(), root.absolute()
  top = root if root.is_dir() else root.parent
  folder = path.parent
  while True:
    if (folder / SOURCE_FILE).is_file():
      return read_source_info(folder)
    if folder == top or folder == folder.parent:
      break
    folder = folder.parent
  relative = path.parent.relative_to(top).parts
  if not relative or _holds_clips(top):
    return SourceInfo(name=top.name)
  return SourceInfo(name=relative[0])


def _holds_clips(folder: Path) -> bool:
  """Whether clip files lie directly in `folder` (then it is one source)."""
  return any(
    p.is_file() and p.suffix.lower() in CLIP_SUFFIXES for p in folder.iterdir()
  )


def align_ground(clip: Clip, robot: RobotSpec) -> Clip:
  """The clip moved vertically so that the median over frames of its lower
  sole's height is 0: the stance foot stands on the plane z = 0."""
  soles = kinematics_for(robot).forward(clip).foot_pos_w[..., 2]
  lift = -float(np.median(soles.min(axis=1)))
  return replace(clip, root_pos=clip.root_pos + np.array([0.0, 0.0, lift]))
