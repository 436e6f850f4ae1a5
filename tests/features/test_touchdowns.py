"""Touchdown events on synthetic gaits with known stride and period."""

import math

import torch

from mjlab_psm.features.touchdowns import (
  MIN_SWING,
  StepState,
  held_steps,
  step_events,
  touchdown_flags,
)

CONTROL_FPS = 50.0


def gait(lead_left: float, lead_right: float, period: int, frames: int = 200):
  """Contacts and sole positions of a walk along +x: the left lands at 0, 2P,
  4P, ..., the right at P, 3P, ... (P = `period` frames), each after a swing
  of P / 2 frames and `lead_*` metres ahead of the other foot."""
  contact = torch.ones(frames, 2, dtype=torch.bool)
  feet = torch.zeros(frames, 2, 3)
  feet[:, 1, 1] = -0.2  # right foot to the right
  for t in range(frames):
    phase = t % (2 * period)
    for foot, lands in ((0, 2 * period), (1, period)):
      if lands - period // 2 <= phase < lands:
        contact[t, foot] = False
    sep = lead_left if phase < period else -lead_right  # left minus right
    feet[t, 0, 0], feet[t, 1, 0] = sep / 2, -sep / 2
  return contact, feet


def run(contact, feet, yaw: float = 0.0):
  quat = torch.tensor([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]).expand(
    len(contact), 4
  )
  direction = torch.tensor([1.0, 0.0]).expand(len(contact), 2)
  return held_steps(contact, quat, feet, direction, CONTROL_FPS)


def test_an_alternating_walk_holds_its_stride_and_period():
  contact, feet = gait(0.4, 0.4, period=30)
  steps = run(contact, feet)
  landed = (steps.age == 0) & (steps.count == 2)
  assert landed.sum() >= 4
  assert torch.allclose(steps.stride[landed], torch.tensor(0.4), atol=1e-6)
  assert torch.allclose(steps.period[landed], torch.tensor(30 / CONTROL_FPS), atol=1e-6)
  # Held between touchdowns, and the age counts the frames since the last one.
  assert steps.age[steps.count > 0].max() == 29


def test_a_gait_that_keeps_one_foot_ahead_lands_the_other_behind():
  contact, feet = gait(0.3, -0.3, period=30)  # the left always leads
  steps = run(contact, feet)
  landed = (steps.age == 0) & (steps.count == 2)
  strides = steps.stride[landed]
  assert (strides > 0.29).any() and (strides < -0.29).any()


def test_the_travel_direction_is_the_yaw_frames():
  contact, feet = gait(0.4, 0.4, period=30)
  yaw = 0.7
  rot = torch.tensor([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
  turned = feet.clone()
  turned[..., :2] = feet[..., :2] @ rot.T  # the same walk, heading yaw
  a, b = run(contact, feet), run(contact, turned, yaw)
  assert torch.allclose(a.stride, b.stride, atol=1e-5)


def test_a_flicker_in_stance_is_no_touchdown():
  contact = torch.ones(40, 2, dtype=torch.bool)
  contact[:5, 0] = False
  contact[12, 0] = False  # one frame out of contact mid-stance
  contact[20 : 20 + MIN_SWING, 0] = False  # a real swing
  down = touchdown_flags(contact)
  assert torch.nonzero(down[:, 0]).flatten().tolist() == [5, 20 + MIN_SWING]
  assert not down[:, 1].any()  # a foot that never lifts never lands


def test_the_first_step_after_a_reset_lands_nothing():
  state = StepState.zeros(1)
  on = torch.ones(1, 2, dtype=torch.bool)
  state = step_events(state, on, on, torch.zeros(1), CONTROL_FPS)
  assert state.count.item() == 0 and state.age.item() == 1
