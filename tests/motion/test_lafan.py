"""LAFAN1 G1 CSV: the real clips load, and every kind of bad file is refused."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.motion import ClipError, load_lafan1_csv, require_length
from mjlab_psm.robots import G1


def test_shared_clips_load(shared_clips_dir: Path, lafan_clips) -> None:
  paths = sorted(shared_clips_dir.glob("*.csv"))
  assert len(paths) == 10
  for path in paths:
    clip = lafan_clips[path.stem]
    rows = sum(1 for line in path.open() if line.strip())
    assert clip.fps == CONTROL_FPS
    assert clip.joint_pos.shape == (clip.num_frames, len(G1.joint_names))
    assert clip.root_pos.shape == (clip.num_frames, 3)
    assert clip.root_quat.shape == (clip.num_frames, 4)
    np.testing.assert_allclose(np.linalg.norm(clip.root_quat, axis=1), 1.0, atol=1e-9)
    # Resampling keeps the span; only the last partial 20 ms step may be cut.
    assert (rows - 1) / 30 - 1 / CONTROL_FPS <= clip.duration <= (rows - 1) / 30
    assert abs(np.median(clip.root_pos[:, 2]) - G1.default_height) < 0.05


def test_synthetic_round_trip(tmp_path: Path, make_clip, write_lafan) -> None:
  clip = make_clip(fps=30.0)
  loaded = load_lafan1_csv(write_lafan(clip, tmp_path / "gait.csv"))
  assert loaded.name == "gait" and loaded.source == str(tmp_path / "gait.csv")
  np.testing.assert_allclose(loaded.root_pos[::5], clip.root_pos[::3], atol=1e-6)
  np.testing.assert_allclose(loaded.root_quat[::5], clip.root_quat[::3], atol=1e-6)
  np.testing.assert_allclose(loaded.joint_pos[::5], clip.joint_pos[::3], atol=1e-6)


def _corrupt(path: Path, line: int, edit) -> Path:
  """`path` with its 1-based `line` replaced by `edit(cells)`."""
  lines = path.read_text().splitlines()
  lines[line - 1] = ",".join(edit(lines[line - 1].split(",")))
  path.write_text("\n".join(lines) + "\n")
  return path


@pytest.mark.parametrize(
  ("edit", "message"),
  [
    (lambda c: c[:-1], "line 5 has 35 columns, expected 36"),
    (lambda c: c + ["0.0"], "line 5 has 37 columns, expected 36"),
    (lambda c: c[:9] + ["nan"] + c[10:], "line 5, column 10 is 'nan' (NaN or inf)"),
    (lambda c: c[:9] + ["-inf"] + c[10:], "line 5, column 10 is '-inf' (NaN or inf)"),
    (lambda c: c[:2] + ["0.7x"] + c[3:], "line 5, column 3 is not a number: '0.7x'"),
    (lambda c: c[:2] + [""] + c[3:], "line 5, column 3 is not a number: ''"),
  ],
)
def test_malformed_rows(tmp_path, make_clip, write_lafan, edit, message) -> None:
  path = _corrupt(write_lafan(make_clip(fps=30.0), tmp_path / "bad.csv"), 5, edit)
  with pytest.raises(ClipError, match=re.escape(str(path))) as err:
    load_lafan1_csv(path)
  assert message in str(err.value)


def test_empty_file(tmp_path: Path) -> None:
  path = tmp_path / "empty.csv"
  path.write_text("\n\n")
  with pytest.raises(ClipError, match="file is empty"):
    load_lafan1_csv(path)


def test_non_unit_quaternion(tmp_path: Path, make_clip, write_lafan) -> None:
  clip = make_clip(fps=30.0)
  clip.root_quat[7] *= 1.2
  with pytest.raises(ClipError, match="quaternion at frame 7 has norm 1.2000"):
    load_lafan1_csv(write_lafan(clip, tmp_path / "quat.csv"))


def test_degrees_refused(tmp_path: Path, make_clip, write_lafan) -> None:
  clip = make_clip(fps=30.0)
  clip.joint_pos[:] = np.rad2deg(clip.joint_pos)
  with pytest.raises(ClipError, match=r"degrees read as radians\?"):
    load_lafan1_csv(write_lafan(clip, tmp_path / "deg.csv"))


def test_require_length(make_clip) -> None:
  """35 frames = history + horizon: one short of that yields no window."""
  require_length(make_clip(seconds=34 / 50), 35)
  with pytest.raises(ClipError, match="shorter than the 35 frames"):
    require_length(make_clip(seconds=33 / 50), 35)
