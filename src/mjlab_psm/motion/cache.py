"""Any clip as mjlab's tracking npz, converted once into a cache."""

from __future__ import annotations

import hashlib
import os
import zipfile
from pathlib import Path

import numpy as np

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.motion.load import load_clip
from mjlab_psm.motion.npz import write_tracking_npz
from mjlab_psm.robots import RobotSpec


def default_cache_dir() -> Path:
  base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
  return Path(base) / "mjlab-psm" / "motions"


def tracking_npz(
  path: str | os.PathLike, robot: RobotSpec, cache_dir: str = ""
) -> Path:
  """`path` itself if it is a tracking npz at the control rate, else its
  conversion under `cache_dir`, named by a hash of the robot and the file's bytes
  (so an edited clip is converted again, a renamed one is not)."""
  path = Path(path)
  if path.suffix.lower() == ".npz" and _npz_fps(path) == CONTROL_FPS:
    return path
  digest = hashlib.sha256(robot.name.encode())
  digest.update(path.read_bytes())
  out = (
    Path(cache_dir or default_cache_dir()).expanduser() / f"{digest.hexdigest()}.npz"
  )
  if not out.exists():
    out.parent.mkdir(parents=True, exist_ok=True)
    write_tracking_npz(load_clip(path, robot), out, robot)
  return out


def _npz_fps(path: Path) -> float | None:
  """The npz's frame rate; None if unreadable (then `load_clip` says why)."""
  try:
    with np.load(path) as data:
      return float(np.ravel(data["fps"])[0])
  except (OSError, KeyError, IndexError, ValueError, zipfile.BadZipFile):
    return None
