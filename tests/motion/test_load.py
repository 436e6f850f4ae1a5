"""`load_clip` picks the format by extension and header; `load_clips` a folder."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mjlab_psm.motion import (
  ClipError,
  load_clip,
  load_clips,
  write_bones_seed_csv,
  write_tracking_npz,
)


@pytest.fixture
def motion_dir(tmp_path: Path, make_clip, write_lafan) -> Path:
  """One clip of each format, the same motion: LAFAN1 at 30 fps, the others 50."""
  write_lafan(make_clip(fps=30.0), tmp_path / "a_lafan.csv")
  (tmp_path / "nested").mkdir()
  write_bones_seed_csv(make_clip(), tmp_path / "nested" / "b_seed.csv")
  write_tracking_npz(make_clip(), tmp_path / "c_tracking.npz")
  (tmp_path / "notes.txt").write_text("not a clip")
  return tmp_path


def test_dispatch(motion_dir: Path) -> None:
  clips = load_clips(motion_dir)
  assert [c.name for c in clips] == ["a_lafan", "c_tracking", "b_seed"]
  reference = clips[1]
  for clip in clips:
    assert clip.fps == 50.0 and clip.num_frames == reference.num_frames
    # Every 5th frame is on all three source grids (30, 50, 120 Hz).
    np.testing.assert_allclose(clip.joint_pos[::5], reference.joint_pos[::5], atol=1e-5)
  assert load_clip(motion_dir / "c_tracking.npz").name == "c_tracking"
  # One file is a source of one clip, its name checked like a directory's.
  (one,) = load_clips(motion_dir / "nested" / "b_seed.csv", names=["b_seed"])
  np.testing.assert_array_equal(one.joint_pos, clips[2].joint_pos)
  with pytest.raises(FileNotFoundError, match="no clip or source named"):
    load_clips(motion_dir / "nested" / "b_seed.csv", exclude=["a_lafan"])


def test_unknown_suffix(motion_dir: Path) -> None:
  with pytest.raises(ClipError, match="unknown motion format '.txt'"):
    load_clip(motion_dir / "notes.txt")


def test_empty_or_missing_directory(tmp_path: Path) -> None:
  (tmp_path / "readme.md").write_text("no clips here")
  with pytest.raises(
    ClipError, match=r"no motion files \(.csv, .npz, .pkl, .npy\) found"
  ):
    load_clips(tmp_path)
  with pytest.raises(ClipError, match="no such clip file or directory"):
    load_clips(tmp_path / "absent")
