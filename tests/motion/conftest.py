"""Fixtures for the motion tests: synthetic gaits (the shared LAFAN1 clips are
the root conftest's `shared_clips_dir`).

The LAFAN1 data may not be redistributed, so it is read in place, never copied
into the repository; bad inputs are synthesised in `tmp_path`.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from mjlab_psm.motion import Clip, kinematics_for, load_lafan1_csv
from mjlab_psm.robots import G1


@pytest.fixture(scope="session")
def lafan_clips(shared_clips_dir: Path) -> dict[str, Clip]:
  """Every shared clip, loaded once per session."""
  return {p.stem: load_lafan1_csv(p) for p in sorted(shared_clips_dir.glob("*.csv"))}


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
