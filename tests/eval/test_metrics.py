"""Metric building blocks on synthetic data, and clip features as rollout logs."""

import numpy as np
import pytest

from mjlab_psm.eval.metrics import (
  StyleSigmas,
  rate_stat,
  recovery,
  rmse,
  stat,
  steering_rmse,
  style_dtw,
  target_features,
)
from mjlab_psm.eval.rollout import Rollouts
from mjlab_psm.features.layout import FeatureLayout
from mjlab_psm.features.offline import SMOOTH_WINDOW, clip_features
from mjlab_psm.motion import RobotKinematics, load_clip, resample, walking_segments
from mjlab_psm.motion.walking import WalkingFilterCfg
from mjlab_psm.robots import G1


def test_sigmas_resolve_per_joint():
  s = StyleSigmas.from_style()
  names = G1.upper_body_joints
  assert s.upper.shape == (17,) and s.gait.shape == (8,)
  assert s.upper[names.index("waist_yaw_joint")] == 0.2
  assert s.upper[names.index("left_elbow_joint")] == 0.3
  assert s.upper[names.index("right_wrist_yaw_joint")] == 0.4
  assert s.gait[6] == 0.04  # root_height


def test_recovery_outcomes():
  err = np.full(100, 0.1)
  err[20:35] = 0.6
  err[37] = 0.5  # a blip shorter than the hold restarts the clock
  rec = recovery(err, start=20, stop=80, fall_step=-1, eps=0.25, hold=10, post=10)
  assert rec.outcome == "recovered"
  assert rec.t_vel == pytest.approx((38 - 20) / 50)
  assert rec.post_error == pytest.approx(0.6)
  short = recovery(err, start=20, stop=45, fall_step=-1, eps=0.25, hold=10, post=10)
  assert short.outcome == "censored" and np.isnan(short.t_vel)
  fell = recovery(err, start=20, stop=80, fall_step=50, eps=0.25, hold=10, post=10)
  assert fell.outcome == "fell" and np.isnan(fell.t_vel)


def test_stats():
  # The sample std: sqrt(((1 - 2)^2 + (3 - 2)^2) / (2 - 1)).
  two = {"mean": 2.0, "std": np.sqrt(2), "n": 2}
  assert stat([1.0, 3.0, float("nan")]).to_json() == two
  assert stat([5.0]).to_json() == {"mean": 5.0, "std": None, "n": 1}
  assert stat([]).to_json() == {"mean": None, "std": None, "n": 0}
  flags = np.array([True, False, True, True])
  replica = np.array([0, 0, 1, 1])
  rate = rate_stat(flags, replica).to_json()
  assert {k: rate[k] for k in ("mean", "std", "n", "count")} == {
    "mean": 75.0,
    "std": 25.0 * np.sqrt(2),  # replicas at 50 % and 100 %
    "n": 4,
    "count": 3,
  }
  # Wilson's interval, by its formula: (p + z^2/2n +- z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n)
  z, n, p = 1.959964, 4, 0.75
  half = z * np.sqrt(p * (1 - p) / n + z**2 / (4 * n**2))
  centre = p + z**2 / (2 * n)
  expected = [
    100 * (centre - half) / (1 + z**2 / n),
    100 * (centre + half) / (1 + z**2 / n),
  ]
  np.testing.assert_allclose(rate["ci95"], expected, rtol=1e-5)
  assert rate_stat(np.zeros(0, bool), np.zeros(0)).ci95 is None
  # No falls in 68 rollouts still allows up to ~5 %.
  assert 5.0 < rate_stat(np.zeros(68, bool), np.zeros(68)).ci95[1] < 5.5


def test_clip_replayed_as_a_rollout_matches_its_reference(shared_clips_dir):
  """Rollout features are the clip's features: a clip logged as a rollout has DTW 0."""
  clip = resample(load_clip(shared_clips_dir / "walk1_subject2.csv"), 50.0)
  seg = walking_segments(clip, WalkingFilterCfg())[0].segment(0, 250)
  kin = RobotKinematics(G1).forward(seg)
  ref = clip_features(seg, kin, FeatureLayout.from_robot(G1)).target.numpy()
  f32 = np.float32
  r = Rollouts(
    command=np.zeros((1, 250, 3), f32),
    twist=np.zeros((1, 250, 3), f32),
    joint_pos=seg.joint_pos[None].astype(f32),
    root_pos=seg.root_pos[None].astype(f32),
    root_quat=seg.root_quat[None].astype(f32),
    foot_pos=kin.foot_pos_w[None].astype(f32),
    foot_quat=kin.foot_quat_w[None].astype(f32),
    length=np.array([250]),
    fall_step=np.array([-1]),
  )
  feats = target_features(r)[0]
  np.testing.assert_allclose(feats, ref, atol=1e-5)
  upper, gait = style_dtw(feats, ref, StyleSigmas.from_style())
  assert upper < 1e-9 and gait < 1e-9
  # A lag of a few frames is mostly absorbed by the warping.
  sigmas = StyleSigmas.from_style()
  upper_shift, _ = style_dtw(feats[5:], ref[:-5], sigmas)
  framewise = np.mean(((feats[5:, :17] - ref[:-5, :17]) / sigmas.upper) ** 2)
  assert upper_shift < 0.2 * framewise


def test_steering_leaves_the_sway_of_each_gait_cycle_out():
  t = np.arange(10 * SMOOTH_WINDOW)
  sway = 0.6 * np.sin(2 * np.pi * t / SMOOTH_WINDOW)
  command = np.full(len(t), 0.4)
  assert rmse(command + sway - command) > 0.4
  assert steering_rmse(command + sway, command) < 0.05
  # Turning at 0.3 of the command: the steering error is what is missing.
  assert steering_rmse(0.3 * command + sway, command) == pytest.approx(0.28, abs=0.03)
  assert np.isnan(steering_rmse(np.array([]), np.array([])))
