"""BONES-SEED G1 CSV: header, units, Euler convention, and bad headers."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from mjlab_psm.motion import ClipError, load_bones_seed_csv, write_bones_seed_csv
from mjlab_psm.robots import G1


def _rotation_error(a: np.ndarray, b: np.ndarray) -> np.ndarray:
  ra = Rotation.from_quat(a, scalar_first=True)
  return (ra * Rotation.from_quat(b, scalar_first=True).inv()).magnitude()


def test_lafan_clip_round_trip(tmp_path: Path, lafan_clips) -> None:
  """50 -> 120 -> 50 Hz, cm, degrees, Euler: what survives and how well.

  Every 5th 50 Hz frame (t = k/10 s) is also a 120 Hz frame, so it comes back
  up to float formatting (6 decimals of cm and degrees): 1e-6. Frames between
  are linear interpolations of linear interpolations, which cut the corners of
  the 50 Hz polyline by at most |velocity jump| x (1/120 s) / 4; the mocap's
  sharpest corners make that up to 0.02 rad in a joint, 5 mm and 0.005 rad at
  the root. The last frame is lost when 2.4 x (T - 1) is not an integer.
  """
  clip = lafan_clips["walk2_subject3"]
  path = tmp_path / "seed.csv"
  write_bones_seed_csv(clip, path)
  back = load_bones_seed_csv(path)
  n = back.num_frames
  assert clip.num_frames - 1 <= n <= clip.num_frames
  assert back.fps == 50.0
  rot_err = _rotation_error(back.root_quat, clip.root_quat[:n])
  pos_err = np.abs(back.root_pos - clip.root_pos[:n]).max(axis=1)
  joint_err = np.abs(back.joint_pos - clip.joint_pos[:n]).max(axis=1)
  on_grid = slice(0, n, 5)
  assert rot_err[on_grid].max() < 1e-6
  assert pos_err[on_grid].max() < 1e-6
  assert joint_err[on_grid].max() < 1e-6
  assert rot_err.max() < 0.005 and pos_err.max() < 0.005 and joint_err.max() < 0.02


def test_file_format(tmp_path: Path, make_clip) -> None:
  """Header, 120 fps, cm, degrees, and extrinsic XYZ Euler in degrees."""
  clip = make_clip(seconds=1.1, yaw_rate=1.0)
  path = tmp_path / "seed.csv"
  write_bones_seed_csv(clip, path)
  lines = path.read_text().splitlines()
  header = lines[0].split(",")
  assert header[:7] == [
    "Frame",
    "root_translateX",
    "root_translateY",
    "root_translateZ",
    "root_rotateX",
    "root_rotateY",
    "root_rotateZ",
  ]
  assert header[7:] == [f"{j}_dof" for j in G1.joint_names]
  assert header[7] == "left_hip_pitch_joint_dof"
  assert len(lines) == 1 + 133  # 1.1 s at 120 fps, both ends
  last = np.array(lines[-1].split(","), dtype=float)
  assert last[0] == 132
  np.testing.assert_allclose(last[1:4], clip.root_pos[-1] * 100, atol=1e-5)
  # R = Rz(yaw) Rx(roll) is extrinsic x (roll), then z (yaw): [roll, 0, yaw].
  roll, yaw = 0.03 * np.sin(2 * np.pi * 1.1), 1.1
  np.testing.assert_allclose(last[4:7], np.rad2deg([roll, 0.0, yaw]), atol=1e-4)
  np.testing.assert_allclose(last[7:], np.rad2deg(clip.joint_pos[-1]), atol=1e-5)


def _write_seed(path: Path, make_clip) -> Path:
  write_bones_seed_csv(make_clip(seconds=1.0), path)
  return path


def test_unknown_joint_column(tmp_path: Path, make_clip) -> None:
  path = _write_seed(tmp_path / "seed.csv", make_clip)
  text = path.read_text().replace("left_hip_pitch_joint_dof", "left_hip_pitch_dof", 1)
  path.write_text(text)
  with pytest.raises(ClipError) as err:
    load_bones_seed_csv(path)
  message = str(err.value)
  assert str(path) in message
  assert "unknown columns ['left_hip_pitch_dof']" in message
  assert "missing columns ['left_hip_pitch_joint_dof']" in message


def test_missing_joint_columns(tmp_path: Path, make_clip) -> None:
  path = _write_seed(tmp_path / "seed.csv", make_clip)
  gone = {"waist_roll_joint_dof", "right_elbow_joint_dof"}
  rows = [line.split(",") for line in path.read_text().splitlines()]
  keep = [i for i, name in enumerate(rows[0]) if name not in gone]
  path.write_text("\n".join(",".join(r[i] for i in keep) for r in rows) + "\n")
  with pytest.raises(ClipError, match="missing columns") as err:
    load_bones_seed_csv(path)
  assert "['waist_roll_joint_dof', 'right_elbow_joint_dof']" in str(err.value)
  assert "unknown" not in str(err.value)


def test_column_order_is_free(tmp_path: Path, make_clip) -> None:
  path = _write_seed(tmp_path / "seed.csv", make_clip)
  rows = [line.split(",") for line in path.read_text().splitlines()]
  order = [0, *range(len(rows[0]) - 1, 0, -1)]
  path.write_text("\n".join(",".join(r[i] for i in order) for r in rows) + "\n")
  reordered = load_bones_seed_csv(path)
  original = load_bones_seed_csv(_write_seed(tmp_path / "plain.csv", make_clip))
  np.testing.assert_allclose(reordered.joint_pos, original.joint_pos)
  np.testing.assert_allclose(reordered.root_quat, original.root_quat)


@pytest.mark.parametrize(
  ("edit", "message"),
  [
    (lambda c: c[:-2], "line 4 has 34 columns, expected 36"),
    (lambda c: c[:8] + ["nan"] + c[9:], "column 9 (left_hip_roll_joint_dof) is 'nan'"),
    (lambda c: c[:3] + ["12cm"] + c[4:], "column 4 (root_translateZ) is not a number"),
  ],
)
def test_malformed_rows(tmp_path: Path, make_clip, edit, message) -> None:
  path = _write_seed(tmp_path / "seed.csv", make_clip)
  lines = path.read_text().splitlines()
  lines[3] = ",".join(edit(lines[3].split(",")))
  path.write_text("\n".join(lines) + "\n")
  with pytest.raises(ClipError, match=re.escape(str(path))) as err:
    load_bones_seed_csv(path)
  assert message in str(err.value)


def test_invalid_clip_writes_nothing(tmp_path: Path, make_clip) -> None:
  clip = make_clip()
  clip.root_pos[2, 1] = np.inf
  with pytest.raises(ClipError, match="NaN or inf in root position"):
    write_bones_seed_csv(clip, tmp_path / "seed.csv")
  assert list(tmp_path.iterdir()) == []
