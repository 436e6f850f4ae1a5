"""Steps as events: the stride and period of the latest touchdown, held until the next.

A touchdown is a foot's contact flag (the features' kinematic rule) rising
after at least `MIN_SWING` frames out of contact: a shorter gap is the rule
flickering in stance, not a step (`touchdown`, the one rule for rewards and
evaluation). At each touchdown two numbers are measured and then held:
- stride (m): how far the landing foot lands ahead of the other along the
  direction of travel u (a unit vector in the yaw frame, e.g. the commanded
  planar velocity's), (p_land - p_other) . u. A shuffle lands its feet close
  together; a gait that keeps one foot in front lands the trailing one behind
  (negative), so only alternating long steps hold a long stride;
- period (s): time since the previous touchdown of either foot (half a gait
  cycle in an alternating gait; 1 / (2 period) steps per foot per second).
`age` counts control steps since the latest touchdown, so that a held value
can be ignored once it is stale, and `count` the touchdowns seen (up to 2):
a stride needs one, a period two.

`step_events` advances this state by one control step for a batch (online,
all envs); `held_steps` runs the same update along a clip's frames, and
`touchdown_flags` the touchdown rule alone.
"""

from __future__ import annotations

from typing import NamedTuple

import torch

from mjlab_psm.features.frames import x_axis

MIN_SWING = 3
"""Frames (60 ms at 50 Hz) out of contact before a rising flag is a touchdown."""


class StepState(NamedTuple):
  """Per-env step state; each field (N,)."""

  age: torch.Tensor
  """Control steps since the latest touchdown (float)."""
  stride: torch.Tensor
  """Stride (m) of the latest touchdown."""
  period: torch.Tensor
  """Seconds between the latest two touchdowns."""
  count: torch.Tensor
  """Touchdowns seen since the reset, at most 2 (float)."""
  air: torch.Tensor
  """(N, 2) frames each foot has been out of contact (0 in contact)."""

  @staticmethod
  def zeros(n: int, device: torch.device | str = "cpu") -> StepState:
    """The state at a reset: no step yet; a foot in the air counts as long
    airborne, so that its first landing is a touchdown."""
    z = torch.zeros(n, device=device)
    air = torch.full((n, 2), float(MIN_SWING), device=device)
    return StepState(z.clone(), z.clone(), z.clone(), z.clone(), air)


def touchdown(
  contact_before: torch.Tensor, contact: torch.Tensor, air: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor]:
  """(touchdowns, air after this frame), each (..., 2), from the contact flags
  before and now and each foot's frames out of contact before (`air`)."""
  down = contact & ~contact_before & (air >= MIN_SWING)
  return down, torch.where(contact, 0.0, air + 1.0)


def lead_along(
  root_quat: torch.Tensor, foot_pos_w: torch.Tensor, direction: torch.Tensor
) -> torch.Tensor:
  """(...,) how far the left sole is ahead of the right along `direction`
  (..., 2), a yaw-frame unit vector; root (..., 4), soles (..., 2, 3)."""
  x = x_axis(root_quat)
  h = torch.nn.functional.normalize(x[..., :2], dim=-1)
  lateral = torch.stack([-h[..., 1], h[..., 0]], dim=-1)
  sep = foot_pos_w[..., 0, :2] - foot_pos_w[..., 1, :2]
  sep_yaw = torch.stack([(sep * h).sum(-1), (sep * lateral).sum(-1)], dim=-1)
  return (sep_yaw * direction).sum(-1)


def step_events(
  state: StepState,
  contact_before: torch.Tensor,
  contact: torch.Tensor,
  lead: torch.Tensor,
  fps: float,
) -> StepState:
  """The state after one control step: contacts (N, 2) before and now, and
  the left sole's lead (N,) now (`lead_along`). A left touchdown measures
  `lead`, a right one `-lead` (the left first when both land at once)."""
  down, air = touchdown(contact_before, contact, state.air)
  left, any_down = down[:, 0], down.any(-1)
  stride = torch.where(left, lead, -lead)
  period = (state.age + 1.0) / fps
  return StepState(
    age=torch.where(any_down, 0.0, state.age + 1.0),
    stride=torch.where(any_down, stride, state.stride),
    period=torch.where(any_down & (state.count > 0), period, state.period),
    count=torch.clamp(state.count + any_down.float(), max=2.0),
    air=air,
  )


def held_steps(
  contact: torch.Tensor,
  root_quat: torch.Tensor,
  foot_pos_w: torch.Tensor,
  direction: torch.Tensor,
  fps: float,
) -> StepState:
  """`step_events` along a sequence: state after each of T frames, fields (T,).

  contact (T, 2), root (T, 4), soles (T, 2, 3), direction (T, 2); the first
  frame starts the count (no touchdown can be seen on it)."""
  lead = lead_along(root_quat, foot_pos_w, direction)
  state = StepState.zeros(1, contact.device)
  out = []
  for t in range(contact.shape[0]):
    before = contact[max(t - 1, 0)][None]
    state = step_events(state, before, contact[t][None], lead[t][None], fps)
    out.append(state)
  return StepState(*(torch.cat(field) for field in zip(*out, strict=True)))


def travel_direction(twist: torch.Tensor) -> torch.Tensor:
  """(..., 2) unit direction of a yaw-frame twist's planar velocity (zero
  where it has none)."""
  return torch.nn.functional.normalize(twist[..., :2], dim=-1)


def touchdown_flags(contact: torch.Tensor) -> torch.Tensor:
  """(T, F) the frames at which each of F feet touches down, from (T, F)
  contact flags of one sequence; never on its first frame."""
  air = torch.full(contact.shape[1:], float(MIN_SWING), device=contact.device)
  out = torch.zeros_like(contact)
  for t in range(1, contact.shape[0]):
    out[t], air = touchdown(contact[t - 1], contact[t], air)
  return out
