"""Our tracking npz: round trip, mjlab's MotionLoader reads it, atomic writes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

from mjlab_psm.motion import (
  ClipError,
  kinematics_for,
  load_tracking_npz,
  write_tracking_npz,
)
from mjlab_psm.motion import npz as npz_module
from mjlab_psm.robots import G1


def test_entity_orders_match_mjlab() -> None:
  """npz rows are indexed by mjlab's entity order; ours must be the same."""
  from mjlab.asset_zoo.robots import get_g1_robot_cfg
  from mjlab.entity import Entity

  entity = Entity(get_g1_robot_cfg())
  assert entity.body_names == kinematics_for(G1).body_names
  assert entity.joint_names == G1.joint_names


def test_round_trip(tmp_path: Path, make_clip) -> None:
  clip = make_clip()
  write_tracking_npz(clip, tmp_path / "m.npz")
  back = load_tracking_npz(tmp_path / "m.npz")
  assert back.fps == clip.fps and back.num_frames == clip.num_frames
  np.testing.assert_allclose(back.root_pos, clip.root_pos, atol=1e-5)
  np.testing.assert_allclose(back.root_quat, clip.root_quat, atol=1e-5)
  np.testing.assert_allclose(back.joint_pos, clip.joint_pos, atol=1e-5)


def test_real_clip_round_trip(tmp_path: Path, lafan_clips) -> None:
  clip = lafan_clips["walk1_subject1"].segment(0, 1500)
  write_tracking_npz(clip, tmp_path / "m.npz")
  back = load_tracking_npz(tmp_path / "m.npz")
  for field in ("root_pos", "root_quat", "joint_pos"):
    np.testing.assert_allclose(getattr(back, field), getattr(clip, field), atol=1e-5)


def test_layout_and_velocities(tmp_path: Path, make_clip) -> None:
  """Same keys, shapes and dtypes as mjlab's csv_to_npz, world-frame velocities."""
  clip = make_clip(speed=0.8, yaw_rate=0.3)
  write_tracking_npz(clip, tmp_path / "m.npz")
  data = np.load(tmp_path / "m.npz")
  t, nb, nj = clip.num_frames, len(kinematics_for(G1).body_names), len(G1.joint_names)
  assert data["fps"].shape == (1,) and data["fps"][0] == 50.0
  shapes = {
    "joint_pos": (t, nj),
    "joint_vel": (t, nj),
    "body_pos_w": (t, nb, 3),
    "body_quat_w": (t, nb, 4),
    "body_lin_vel_w": (t, nb, 3),
    "body_ang_vel_w": (t, nb, 3),
  }
  for key, shape in shapes.items():
    assert data[key].shape == shape and data[key].dtype == np.float32, key
  inner = slice(5, -5)
  pelvis_vel = data["body_lin_vel_w"][inner, 0]
  np.testing.assert_allclose(pelvis_vel[:, 0], 0.8, atol=0.01)
  # The root yaws at 0.3 rad/s and rolls at 0.03 * 2 pi cos(2 pi t) about its
  # (yawing) x axis: world z sees the yaw rate alone.
  np.testing.assert_allclose(data["body_ang_vel_w"][inner, 0, 2], 0.3, atol=0.01)
  expected_joint_vel = np.gradient(clip.joint_pos, 1 / 50, axis=0)
  np.testing.assert_allclose(data["joint_vel"], expected_joint_vel, atol=1e-4)


def test_mjlab_motion_loader_accepts(tmp_path: Path, lafan_clips) -> None:
  from mjlab.tasks.tracking.mdp.commands import MotionLoader

  clip = lafan_clips["walk3_subject2"].segment(0, 500)
  write_tracking_npz(clip, tmp_path / "m.npz")
  names = kinematics_for(G1).body_names
  picked = ["pelvis", "left_ankle_roll_link", "torso_link", "right_wrist_yaw_link"]
  index = torch.tensor([names.index(n) for n in picked], dtype=torch.long)
  motion = MotionLoader(str(tmp_path / "m.npz"), index, device="cpu")
  assert motion.time_step_total == clip.num_frames
  assert motion.joint_pos.shape == (clip.num_frames, len(G1.joint_names))
  assert motion.joint_vel.shape == (clip.num_frames, len(G1.joint_names))
  for field, width in [("body_pos_w", 3), ("body_quat_w", 4)]:
    assert getattr(motion, field).shape == (clip.num_frames, len(picked), width)
  for field in ("body_lin_vel_w", "body_ang_vel_w"):
    assert getattr(motion, field).shape == (clip.num_frames, len(picked), 3)
  np.testing.assert_allclose(motion.body_pos_w[:, 0].numpy(), clip.root_pos, atol=1e-5)
  np.testing.assert_allclose(motion.joint_pos.numpy(), clip.joint_pos, atol=1e-5)


def test_invalid_clip_writes_nothing(tmp_path: Path, make_clip) -> None:
  clip = make_clip()
  clip.joint_pos[3, 4] = np.nan
  with pytest.raises(ClipError, match="NaN or inf in joint angles at frame 3"):
    write_tracking_npz(clip, tmp_path / "m.npz")
  assert list(tmp_path.iterdir()) == []


def test_failed_write_keeps_old_file(tmp_path: Path, make_clip, monkeypatch) -> None:
  target = tmp_path / "m.npz"
  target.write_bytes(b"previous")

  def fail(*args, **kwargs):
    raise OSError("disk full")

  monkeypatch.setattr(npz_module.np, "savez", fail)
  with pytest.raises(OSError, match="disk full"):
    write_tracking_npz(make_clip(), target)
  assert list(tmp_path.iterdir()) == [target]
  assert target.read_bytes() == b"previous"


def test_not_a_tracking_file(tmp_path: Path) -> None:
  np.savez(tmp_path / "other.npz", joint_pos=np.zeros((3, 29)))
  with pytest.raises(ClipError, match=r"missing keys \['fps', 'joint_vel'"):
    load_tracking_npz(tmp_path / "other.npz")
  (tmp_path / "junk.npz").write_text("not a zip")
  with pytest.raises(ClipError, match="not a readable npz"):
    load_tracking_npz(tmp_path / "junk.npz")
