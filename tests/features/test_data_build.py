"""`mjlab-psm data build`: windows and statistics from clips, clear errors on bad
input, and the swing-only upper-body targets (`--upper-highpass-s`)."""

from dataclasses import replace

import numpy as np
import pytest

from mjlab_psm.cli import main
from mjlab_psm.constants import HISTORY_LEN
from mjlab_psm.features.dataset import DatasetSummary, build_dataset
from mjlab_psm.motion import Clip, kinematics_for
from mjlab_psm.predictor import PredictorConfig, load_dataset
from mjlab_psm.predictor.card import model_card
from mjlab_psm.predictor.export import predictor_metadata
from mjlab_psm.robots import G1


def test_builds_windows_from_a_clip_directory(shared_clips_dir, tmp_path, capsys):
  clips = tmp_path / "clips"
  clips.mkdir()
  (clips / "walk4_subject1.csv").symlink_to(shared_clips_dir / "walk4_subject1.csv")
  out = tmp_path / "windows.npz"
  main(["data", "build", "--clips", str(clips), "--out", str(out)])
  printed = capsys.readouterr().out
  assert "walk4_subject1" in printed and "windows" in printed
  data = np.load(out)
  n = data["history"].shape[0]
  assert data["history"].shape == (n, 25, 17) and data["target"].shape == (n, 10, 25)
  assert data["command"].shape == (n, 18) and n > 1000
  assert np.all(data["history_std"] >= 1e-3)
  assert sorted(data["history_mirror_perm"]) == list(range(17))
  # One clip file gives the same windows as a directory holding only it.
  one = tmp_path / "one.npz"
  main(
    ["data", "build", "--clips", str(clips / "walk4_subject1.csv"), "--out", str(one)]
  )
  np.testing.assert_array_equal(np.load(one)["target"], data["target"])
  # So does a .csv clip given where `predictor train --data` and `predictor
  # eval --clips` take windows or clips.
  from mjlab_psm.features.dataset import windows_source

  windows = windows_source(clips / "walk4_subject1.csv")
  np.testing.assert_array_equal(np.asarray(windows["target"]), data["target"])


def test_a_misspelt_held_out_clip_is_refused(shared_clips_dir, tmp_path, capsys):
  """`--exclude walk4_subjet1` must not quietly train on walk4_subject1."""
  clips = tmp_path / "clips"
  clips.mkdir()
  (clips / "walk4_subject1.csv").symlink_to(shared_clips_dir / "walk4_subject1.csv")
  out = tmp_path / "windows.npz"
  args = ["data", "build", "--clips", str(clips), "--out", str(out)]
  with pytest.raises(SystemExit) as exc:
    main([*args, "--exclude", "walk4_subjet1"])
  assert exc.value.code == 1
  assert "no clip or source named ['walk4_subjet1']" in capsys.readouterr().err
  assert not out.exists()


def test_bad_clip_exits_non_zero_and_writes_nothing(tmp_path, capsys):
  clips = tmp_path / "clips"
  clips.mkdir()
  (clips / "broken.csv").write_text("0.0,1.0,2.0\n")
  out = tmp_path / "windows.npz"
  with pytest.raises(SystemExit) as exc:
    main(["data", "build", "--clips", str(clips), "--out", str(out)])
  assert exc.value.code != 0
  err = capsys.readouterr().err
  assert "broken.csv" in err
  assert not out.exists()


CONTROL_FPS = 50.0
OFFSETS = (0.1, -0.2)
"""Static upper-body posture (rad) of the two synthetic walkers: differs by clip."""
SWING = 0.2
"""Arm swing amplitude (rad), at one stride per second."""


def _walker(name: str, offset: float, seconds: float = 8.0) -> Clip:
  """Walks along x at 1 m/s; upper body = mid-range + offset + a 1 Hz sine."""
  limits = kinematics_for(G1).joint_limits
  t = np.arange(round(seconds * CONTROL_FPS)) / CONTROL_FPS
  root_pos = np.column_stack([t, np.zeros_like(t), np.full_like(t, 0.76)])
  root_quat = np.tile([1.0, 0.0, 0.0, 0.0], (len(t), 1))
  joints = np.tile(limits.mean(axis=1), (len(t), 1))
  upper = list(G1.index(G1.upper_body_joints))
  joints[:, upper] += offset + SWING * np.sin(2 * np.pi * t)[:, None]
  return Clip(name, CONTROL_FPS, root_pos, root_quat, joints)


@pytest.fixture(scope="module")
def builds() -> dict[str, tuple[dict, DatasetSummary]]:
  clips = [_walker(f"w{i}", o) for i, o in enumerate(OFFSETS)]
  return {
    "raw": build_dataset(clips, progress=False),
    "swing": build_dataset(clips, progress=False, upper_highpass_s=1.0),
  }


def test_option_off_keeps_the_joint_angles(builds):
  data, summary = builds["raw"]
  nu = len(G1.upper_body_joints)
  assert summary.minutes_kept == summary.minutes_total  # every frame walks
  mid = kinematics_for(G1).joint_limits.mean(axis=1)[G1.index(G1.upper_body_joints)]
  for ci, offset in enumerate(OFFSETS):
    first = data["target"][data["clip_index"] == ci][0, 0, :nu]
    frame = HISTORY_LEN / CONTROL_FPS  # the first target follows the first history
    np.testing.assert_allclose(
      first, mid + offset + SWING * np.sin(2 * np.pi * frame), atol=1e-5
    )
  assert "upper_highpass_s" not in data
  assert "moving average" not in summary.table()


def test_highpass_leaves_mean_pose_plus_swing(builds):
  raw, _ = builds["raw"]
  data, summary = builds["swing"]
  nu = len(G1.upper_body_joints)
  mean = raw["target"][..., :nu].reshape(-1, nu).mean(0)
  np.testing.assert_allclose(data["target_mean"][:nu], mean, atol=5e-3)
  # Sine of target step k of window i: frame i + HISTORY_LEN + k of its clip.
  for ci in range(len(OFFSETS)):
    tgt = data["target"][data["clip_index"] == ci][..., :nu]
    frames = np.arange(len(tgt))[:, None] + HISTORY_LEN + np.arange(tgt.shape[1])
    want = mean + SWING * np.sin(2 * np.pi * frames / CONTROL_FPS)[..., None]
    # Half a window from the ends, only the 51-frame window vs 50-frame period
    # mismatch remains (~SWING / 51).
    inner = (frames[:, 0] >= 25) & (frames[:, -1] < 8 * CONTROL_FPS - 25)
    np.testing.assert_allclose(tgt[inner], want[inner], atol=0.01)
    assert np.abs(tgt - want).max() < SWING  # edges: off, but bounded
  for key in ("history", "command"):
    np.testing.assert_array_equal(data[key], raw[key])
  np.testing.assert_array_equal(data["target"][..., nu:], raw["target"][..., nu:])
  assert float(data["upper_highpass_s"]) == 1.0
  assert "1 s moving average removed" in summary.table()
  card = model_card(predictor_metadata(load_dataset(data), PredictorConfig()))
  assert "swing only" in card and "centred 1 s moving average" in card


def test_cli_option_and_bad_window(tmp_path, capsys):
  clips = tmp_path / "clips"
  clips.mkdir()
  for i, offset in enumerate(OFFSETS):
    c = _walker(f"w{i}", offset)
    table = np.column_stack([c.root_pos, c.root_quat[:, [1, 2, 3, 0]], c.joint_pos])
    np.savetxt(clips / f"{c.name}.csv", table, fmt="%.6f", delimiter=",")
  out = tmp_path / "swing.npz"
  main(
    ["data", "build", "--clips", str(clips), "--out", str(out)]
    + ["--upper-highpass-s", "0.5"]
  )
  assert float(np.load(out)["upper_highpass_s"]) == 0.5
  assert "0.5 s moving average removed" in capsys.readouterr().out
  with pytest.raises(ValueError, match="positive"):
    build_dataset([_walker("w", 0.0)], progress=False, upper_highpass_s=0.0)


def test_unmeasured_joints_stay_out_of_the_statistics():
  """A source without wrists: its wrist targets hold the mean of the clips
  that have them, its mask says so, and the statistics ignore it."""
  nu = len(G1.upper_body_joints)
  full = _walker("full", 0.1)
  wrists = [i for i, n in enumerate(G1.joint_names) if "wrist" in n]
  mask = np.ones(len(G1.joint_names), dtype=bool)
  mask[wrists] = False
  lacking = replace(_walker("lacking", -0.2), joint_mask=mask, source_name="other")
  data, summary = build_dataset([full, lacking], progress=False)
  upper_wrists = [G1.upper_body_joints.index(G1.joint_names[i]) for i in wrists]
  assert data["target_mask"].shape == (2, 25)
  assert data["target_mask"][0].all()
  assert not data["target_mask"][1, upper_wrists].any()
  assert list(data["clip_sources"]) == ["-", "other"]
  only_full = data["target"][data["clip_index"] == 0][..., :nu].reshape(-1, nu)
  np.testing.assert_allclose(
    data["target_mean"][upper_wrists], only_full.mean(0)[upper_wrists], atol=1e-6
  )
  np.testing.assert_allclose(
    data["target_std"][upper_wrists], only_full.std(0)[upper_wrists], rtol=1e-3
  )
  held = data["target"][data["clip_index"] == 1][..., upper_wrists]
  np.testing.assert_allclose(
    held, np.broadcast_to(data["target_mean"][upper_wrists], held.shape), atol=1e-6
  )
  # Other joints of the lacking clip are its own angles.
  elbow = G1.upper_body_joints.index("left_elbow_joint")
  assert data["target"][data["clip_index"] == 1][..., elbow].std() > 0.1
  assert "other" in summary.table()


def test_concatenated_swing_targets_equal_one_build():
  """Windows built apart and concatenated (`concat_datasets`) centre their
  swing-only targets on the mean pose of the union, as one build does."""
  from mjlab_psm.predictor.dataset import concat_datasets

  clips = [_walker(f"w{i}", o) for i, o in enumerate(OFFSETS)]
  joint, _ = build_dataset(clips, progress=False, upper_highpass_s=1.0)
  apart = [
    load_dataset(build_dataset([c], progress=False, upper_highpass_s=1.0)[0])
    for c in clips
  ]
  merged = concat_datasets(apart)
  one = load_dataset(joint)
  np.testing.assert_allclose(merged.target, one.target, atol=1e-5)
  np.testing.assert_allclose(merged.highpass_centre, one.highpass_centre, atol=1e-6)
  np.testing.assert_allclose(
    merged.stats["target"].mean, one.stats["target"].mean, atol=1e-5
  )
  assert merged.clip_names == one.clip_names
