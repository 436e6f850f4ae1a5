"""Fixtures for the motion tests: the shared LAFAN1 clips and synthetic gaits.

The LAFAN1 data may not be redistributed, so it is read in place, never copied
into the repository; bad inputs are synthesised in `tmp_path`.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from mjlab_psm.motion import Clip, kinematics_for, load_lafan1_csv
from mjlab_psm.robots import G1

REPO = Path(__file__).resolve().parents[2]
LAFAN_SUBDIR = "lafan1_g1_walk"


@pytest.fixture(scope="session")
def lafan_dir() -> Path:
  """The LAFAN1 G1 walks: `$MJLAB_PSM_DATA` (the data root holding
  `lafan1_g1_walk/`, or that folder itself), else `<repo>/../shared/data/...`."""
  env = os.environ.get("MJLAB_PSM_DATA")
  candidates = (
    [Path(env) / LAFAN_SUBDIR, Path(env)]
    if env
    else [REPO.parent / "shared" / "data" / LAFAN_SUBDIR]
  )
  for path in candidates:
    if sorted(path.glob("*.csv")):
      return path
  pytest.skip(
    f"LAFAN1 G1 data not found in {[str(p) for p in candidates]}; set "
    "MJLAB_PSM_DATA or check out ../shared beside the repository"
  )


@pytest.fixture(scope="session")
def lafan_clips(lafan_dir: Path) -> dict[str, Clip]:
  """Every shared clip, loaded once per session (~0.5 s each)."""
  return {p.stem: load_lafan1_csv(p) for p in sorted(lafan_dir.glob("*.csv"))}


@pytest.fixture(scope="session")
def make_clip() -> Callable[..., Clip]:
  """A synthetic sinusoidal gait: forward walk with sway, bob and a slow turn."""
  limits = kinematics_for(G1).joint_limits
  mid, half = limits.mean(axis=1), (limits[:, 1] - limits[:, 0]) / 2

  def make(
    seconds: float = 4.0,
    fps: float = 50.0,
    speed: float = 1.0,
    height: float = 0.76,
    yaw_rate: float = 0.3,
  ) -> Clip:
    t = np.arange(round(seconds * fps) + 1) / fps
    gait = 2 * np.pi * 1.0 * t  # one stride per second
    yaw = yaw_rate * t
    roll = 0.03 * np.sin(gait)
    root_pos = np.column_stack(
      [speed * t, 0.02 * np.sin(gait), height + 0.01 * np.sin(2 * gait)]
    )
    # q = q_yaw * q_roll (wxyz), a tilt that sways with the stride.
    root_quat = np.column_stack(
      [
        np.cos(yaw / 2) * np.cos(roll / 2),
        np.cos(yaw / 2) * np.sin(roll / 2),
        np.sin(yaw / 2) * np.sin(roll / 2),
        np.sin(yaw / 2) * np.cos(roll / 2),
      ]
    )
    phase = np.linspace(0, np.pi, len(mid))
    joint_pos = mid + 0.3 * half * np.sin(gait[:, None] + phase)
    return Clip("synthetic", fps, root_pos, root_quat, joint_pos, "synthetic")

  return make


@pytest.fixture(scope="session")
def write_lafan() -> Callable[[Clip, Path], Path]:
  """Writes a clip in the LAFAN1 G1 layout (headerless, xyzw), as the data has it."""

  def write(clip: Clip, path: Path) -> Path:
    xyzw = clip.root_quat[:, [1, 2, 3, 0]]
    table = np.column_stack([clip.root_pos, xyzw, clip.joint_pos])
    np.savetxt(path, table, fmt="%.6f", delimiter=",")
    return path

  return write
