"""The public G1 walking formats (GMR pickle, ProtoMotions, humanoid-gym npz):
conventions (xyzw, rates), masked joints and refusals, on synthetic files."""

from __future__ import annotations

import collections
import os
import pickle
from pathlib import Path

import numpy as np
import pytest
import torch

from mjlab_psm.motion import (
  ClipError,
  load_clip,
  load_gmr_pickle,
  load_humanoid_gym_npz,
  load_protomotions,
  write_tracking_npz,
)
from mjlab_psm.robots import G1

RATE = 29.9
"""Frames per second of the synthetic files: the rate TWIST2's walks have."""


def _xyzw(quat_wxyz: np.ndarray) -> np.ndarray:
  return quat_wxyz[:, [1, 2, 3, 0]]


def _assert_same_motion(clip, reference) -> None:
  """`clip`, loaded from a file written at `RATE`, against `reference` (the
  motion resampled to 50 Hz directly): same frames where both grids meet."""
  n = min(clip.num_frames, reference.num_frames)
  np.testing.assert_allclose(clip.root_pos[:n], reference.root_pos[:n], atol=1e-9)
  np.testing.assert_allclose(clip.joint_pos[:n], reference.joint_pos[:n], atol=1e-9)
  dots = np.abs(np.sum(clip.root_quat[:n] * reference.root_quat[:n], axis=1))
  assert dots.min() > 1 - 1e-9


@pytest.fixture
def motion(make_clip):
  """(the motion at `RATE` wxyz, the same motion as our loaders return it)."""
  from mjlab_psm.motion.ingest import finish

  clip = make_clip(seconds=3.0, fps=RATE)
  return clip, finish(clip, G1)


def test_gmr_pickle(tmp_path: Path, motion) -> None:
  clip, expected = motion
  data = {
    "fps": np.float64(RATE),
    "root_pos": clip.root_pos,
    "root_rot": _xyzw(clip.root_quat),
    "dof_pos": clip.joint_pos,
    "local_body_pos": np.zeros((clip.num_frames, 38, 3), np.float32),
    "link_body_list": ["pelvis"] * 38,
  }
  path = tmp_path / "walk.pkl"
  path.write_bytes(pickle.dumps(data))
  loaded = load_clip(path)
  assert loaded.fps == 50.0 and loaded.name == "walk"
  _assert_same_motion(loaded, expected)
  # A stated rate is overridden where the source says otherwise.
  slower = load_gmr_pickle(path, fps=RATE / 2)
  assert slower.num_frames == pytest.approx(2 * expected.num_frames, abs=2)


class _Payload:
  """Pickles into a call of os.getcwd: what a hostile file would do with os.system."""

  def __reduce__(self):
    return (os.getcwd, ())


def test_gmr_pickle_runs_no_code(tmp_path: Path) -> None:
  path = tmp_path / "hostile.pkl"
  path.write_bytes(pickle.dumps({"fps": _Payload()}))
  with pytest.raises(ClipError, match=r"hostile.pkl: not a GMR motion pickle .*posix"):
    load_gmr_pickle(path)
  path.write_bytes(pickle.dumps({"fps": 30.0, "root_pos": np.zeros((5, 3))}))
  with pytest.raises(ClipError, match=r"missing keys \['root_rot', 'dof_pos'\]"):
    load_gmr_pickle(path)


def test_protomotions_motion(tmp_path: Path, motion) -> None:
  clip, expected = motion
  t = clip.num_frames
  bodies = 33
  translation = np.zeros((t, bodies, 3))
  translation[:, 0] = clip.root_pos
  translation[:, 1:] = clip.root_pos[:, None] + 0.3  # other bodies: ignored
  rotation = np.tile([0.0, 0.0, 0.0, 1.0], (t, bodies, 1))
  rotation[:, 0] = _xyzw(clip.root_quat)
  data = collections.OrderedDict(
    global_translation=torch.tensor(translation, dtype=torch.float32),
    global_rotation=torch.tensor(rotation, dtype=torch.float32),
    dof_pos=torch.tensor(clip.joint_pos, dtype=torch.float32),
    dof_vels=torch.zeros(t, 29),
    fps=RATE,
  )
  path = tmp_path / "g1_walk.npy"
  torch.save(data, path)
  loaded = load_clip(path)
  assert loaded.fps == 50.0
  n = min(loaded.num_frames, expected.num_frames)
  np.testing.assert_allclose(loaded.root_pos[:n], expected.root_pos[:n], atol=1e-5)
  np.testing.assert_allclose(loaded.joint_pos[:n], expected.joint_pos[:n], atol=1e-5)
  # Body 0 is the root: a file whose bodies lack the rotation axis is refused.
  torch.save({**data, "global_rotation": torch.zeros(t, bodies, 3)}, path)
  with pytest.raises(ClipError, match="must be \\(T, B, 3\\) and \\(T, B, 4\\)"):
    load_protomotions(path)
  path.write_bytes(b"not a zip")
  with pytest.raises(ClipError, match="not a ProtoMotions motion file"):
    load_protomotions(path)


def _humanoid_gym(path: Path, clip, names: list[str], fps: float = 100.0) -> None:
  """A humanoid-gym motion_visualization file of `clip`'s `names` joints,
  stating `fps` (their files state 100 Hz for motion at about 30)."""
  cols = G1.index(tuple(names))
  np.savez_compressed(
    path,
    dof_pos=clip.joint_pos[:, cols].astype(np.float32),
    dof_vel=np.empty((0,), np.float32),
    root_pos=clip.root_pos.astype(np.float32),
    root_quat=_xyzw(clip.root_quat).astype(np.float32),
    feet_pos_world=np.zeros((clip.num_frames, 6), np.float32),
    joint_names=np.array(names, dtype="<U64"),
    fps=np.array(fps, np.float32),
    dt=np.array(1.0 / fps, np.float32),
  )


def test_humanoid_gym_masks_the_joints_it_lacks(tmp_path: Path, motion) -> None:
  clip, expected = motion
  # The 20-DoF G1: no waist, no wrists; columns in their own order.
  names = [n for n in G1.joint_names if "waist" not in n and "wrist" not in n][::-1]
  path = tmp_path / "walk1.npz"
  _humanoid_gym(path, clip, names)
  loaded = load_humanoid_gym_npz(path, fps=RATE)
  lacking = [G1.joint_names[i] for i in loaded.missing_joints]
  assert lacking == [n for n in G1.joint_names if n not in names]
  assert len(lacking) == 9
  measured = np.array(G1.index(tuple(names)))
  n = min(loaded.num_frames, expected.num_frames)
  np.testing.assert_allclose(
    loaded.joint_pos[:n, measured], expected.joint_pos[:n, measured], atol=1e-5
  )
  assert np.all(loaded.joint_pos[:, list(loaded.missing_joints)] == 0.0)
  # load_clip tells it from a tracking npz by its keys; its own rate is taken
  # unless overridden.
  assert load_clip(path).num_frames < 0.5 * loaded.num_frames
  # A format without a mask refuses to store the placeholders as angles.
  with pytest.raises(ClipError, match=r"lacks joints \['waist_yaw_joint'"):
    write_tracking_npz(loaded, tmp_path / "out.npz")
  assert not (tmp_path / "out.npz").exists()


def test_humanoid_gym_refuses_unknown_joints(tmp_path: Path, motion) -> None:
  clip, _ = motion
  path = tmp_path / "bad.npz"
  _humanoid_gym(path, clip, list(G1.joint_names[:20]))
  with np.load(path) as data:
    arrays = dict(data)
  arrays["joint_names"] = np.array(["tail_joint", *G1.joint_names[1:20]])
  np.savez(path, **arrays)
  with pytest.raises(ClipError, match=r"unknown: \['tail_joint'\]"):
    load_humanoid_gym_npz(path)
