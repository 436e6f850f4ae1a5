"""Naturalness metrics on synthetic gaits of known cadence, step length and arm swing.

The feet of a synthetic gait are planted for a share `duty` of each cycle and
swing at constant speed to the next footprint, `2 * step` ahead along the
heading, so that the contact rule flags each stance but its first frame (whose
backward-difference speed is the swing's) and up to its lift-off frame (where
the swing has not moved yet). The target features come from the features' own
`target_step`, on a heading of 30 deg.
"""

import numpy as np
import pytest
import torch

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.eval.naturalness import (
  NATURALNESS,
  naturalness,
  swing_amplitude,
  touchdowns,
)
from mjlab_psm.features.gait import ContactRule, duty_cycle, foot_contact
from mjlab_psm.features.layout import FeatureLayout
from mjlab_psm.features.pose import BodyPose
from mjlab_psm.features.vectors import target_step
from mjlab_psm.robots import G1

YAW = np.radians(30.0)
SPREAD = 2 * np.sin(0.45 * np.pi)
"""95th - 5th percentile of sin: the swing amplitude of A sin is SPREAD * A."""


def gait(freq, step, duty, arm, arm_lag_deg, seconds=10.0):
  """(joint_pos, contact, target) of a gait at `freq` Hz per foot.

  Hip pitch swings 0.4 rad peak to peak, the right leg furthest forward (most
  negative) at its touchdown; each shoulder pitch swings `arm` rad amplitude
  with the opposite hip, `arm_lag_deg` behind it, on a slow drift.
  """
  frames = np.arange(round(seconds * CONTROL_FPS))
  t = frames / CONTROL_FPS
  h = np.array([np.cos(YAW), np.sin(YAW), 0.0])
  lateral = np.array([-np.sin(YAW), np.cos(YAW), 0.0])
  stride = 2 * step
  feet = []
  for offset, side in ((0.0, 1.0), (0.5, -1.0)):
    cycle = freq * t - offset + 1e-9
    k, s = np.floor(cycle), cycle - np.floor(cycle)
    swing = np.clip((s - duty) / (1 - duty), 0.0, 1.0)
    along = (k + offset + swing) * stride
    up = 0.02 + 0.1 * np.sin(np.pi * swing)
    feet.append(along[:, None] * h + 0.1 * side * lateral + up[:, None] * [0, 0, 1])
  foot_pos = np.stack(feet, axis=1)
  root_pos = freq * stride * t[:, None] * h + [0.0, 0.0, 0.75]
  root_quat = np.tile([np.cos(YAW / 2), 0.0, 0.0, np.sin(YAW / 2)], (len(t), 1))
  joints = np.zeros((len(t), len(G1.joint_names)))
  w = 2 * np.pi * freq * t
  lag = np.radians(arm_lag_deg)
  drift = 0.1 * t / seconds
  for name, value in (
    ("right_hip_pitch_joint", 0.2 * np.cos(w)),
    ("left_hip_pitch_joint", -0.2 * np.cos(w)),
    ("left_shoulder_pitch_joint", 0.3 + drift + arm * np.cos(w - lag)),
    ("right_shoulder_pitch_joint", 0.3 - drift - arm * np.cos(w - lag)),
  ):
    joints[:, G1.joint_names.index(name)] = value
  f32 = {"dtype": torch.float32}
  pos = torch.tensor(foot_pos, **f32)
  contact = foot_contact(pos, CONTROL_FPS, ContactRule())
  pose = BodyPose(
    joint_pos=torch.tensor(joints, **f32),
    root_pos=torch.tensor(root_pos, **f32),
    root_quat=torch.tensor(root_quat, **f32),
    foot_pos_w=pos,
    foot_quat_w=torch.tensor(root_quat, **f32)[:, None].expand(-1, 2, -1),
  )
  target = target_step(
    FeatureLayout.from_robot(G1), pose, duty_cycle(contact, ContactRule().duty_window)
  )
  return joints, contact.numpy(), target.numpy().astype(np.float64)


@pytest.fixture(scope="module")
def walk():
  return naturalness(*gait(freq=0.9, step=0.3, duty=0.6, arm=0.25, arm_lag_deg=0))


@pytest.fixture(scope="module")
def shuffle():
  return naturalness(*gait(freq=2.0, step=0.08, duty=0.8, arm=0.03, arm_lag_deg=180))


def test_walk_is_measured_as_built(walk):
  assert list(walk) == list(NATURALNESS)
  # Touchdowns land on whole frames only: within one frame over eight intervals.
  assert walk["step_frequency"] == pytest.approx(0.9, rel=3e-3)
  assert walk["step_length"] == pytest.approx(0.3, abs=1e-5)
  # Two double supports of 0.1 cycle each, within a frame each (55.6 a cycle).
  assert walk["double_support"] == pytest.approx(0.2, abs=2 * 0.9 / CONTROL_FPS)
  for side in ("left", "right"):
    assert walk[f"shoulder_swing_{side}"] == pytest.approx(SPREAD * 0.25, rel=0.01)
    assert walk[f"arm_leg_phase_{side}"] == pytest.approx(0.0, abs=1.0)


def test_a_shuffle_reads_differently(walk, shuffle):
  assert shuffle["step_frequency"] == pytest.approx(2.0, rel=1e-6)
  assert shuffle["step_length"] == pytest.approx(0.08, abs=1e-5)
  assert shuffle["double_support"] == pytest.approx(0.6, abs=2 * 2.0 / CONTROL_FPS)
  for side in ("left", "right"):
    assert shuffle[f"shoulder_swing_{side}"] == pytest.approx(SPREAD * 0.03, rel=0.02)
    assert shuffle[f"arm_leg_phase_{side}"] == pytest.approx(180.0, abs=1.0)
  for key in NATURALNESS:
    assert abs(shuffle[key] - walk[key]) > 0.05 * max(abs(walk[key]), 0.1), key


def test_phase_reads_a_lag_either_way():
  """An arm 40 deg behind its opposite leg, or ahead of it, reads 40 deg."""
  behind = naturalness(*gait(1.0, 0.3, 0.6, 0.2, arm_lag_deg=40))
  ahead = naturalness(*gait(1.0, 0.3, 0.6, 0.2, arm_lag_deg=-40))
  for side in ("left", "right"):
    assert behind[f"arm_leg_phase_{side}"] == pytest.approx(40.0, abs=1.0)
    assert ahead[f"arm_leg_phase_{side}"] == pytest.approx(40.0, abs=1.0)


def test_a_still_arm_has_no_phase_and_a_still_robot_no_steps():
  joints, contact, target = gait(1.0, 0.3, 0.6, 0.0, arm_lag_deg=0)
  assert np.isnan(naturalness(joints, contact, target)["arm_leg_phase_left"])
  standing = np.ones_like(contact)
  still = naturalness(joints, standing, target)
  assert still["step_frequency"] == 0.0 and np.isnan(still["step_length"])
  assert still["double_support"] == 1.0


def test_a_flicker_in_stance_is_no_touchdown():
  flags = np.zeros(40, dtype=bool)
  flags[5:20] = flags[30:] = True
  flags[12] = False  # one frame out of contact mid-stance
  assert touchdowns(flags).tolist() == [5, 30]
  flags[10:15] = False  # a real swing of five frames
  assert touchdowns(flags).tolist() == [5, 15, 30]


def test_the_trend_is_not_the_swing():
  """A step in posture (0.5 rad held forward from mid-window) is no swing."""
  t = np.arange(500) / CONTROL_FPS
  swing = 0.1 * np.sin(2 * np.pi * t)
  posture = np.where(t > 5.0, 0.5, 0.0)
  assert swing_amplitude(swing + posture) < 1.5 * swing_amplitude(swing)
  assert swing_amplitude(swing) == pytest.approx(SPREAD * 0.1, rel=0.01)
