"""Impulsive pushes and velocity kicks at set times, and the push envelope.

Model: a disturbance changes the floating base's velocity instantly, as
mjlab's `push_by_setting_velocity` does. The free joint's velocity is that of
the whole robot, so adding dv to the root's linear velocity adds dv to every
body and changes the robot's momentum by M dv. A push of impulse J (N s) on
the pelvis is therefore dv = J / M with M the robot's total mass (33.3 kg for
the G1): the momentum it delivers is exact, the rotation a real off-centre
push would cause is left out. A velocity kick sets dv (m/s) and an angular
change dw (rad/s) directly, like the training-time pushes. Directions are in
the robot's yaw frame at the moment of the disturbance (x forward, y left).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch
from mjlab.entity import Entity
from mjlab.utils.lab_api.math import quat_apply, yaw_quat

PUSH_DIRECTIONS = {
  "push_forward": 0.0,
  "push_lateral": 90.0,
  "push_backward": 180.0,
  "push_combined": 135.0,
}
"""Push direction (degrees from forward, counter-clockwise) of each push type."""
KICK_LIN = (0.0, -0.3, 0.2)
"""Linear part (m/s, yaw frame) of the scheduled velocity kick."""
KICK_ANG = (0.5, 0.5, 0.8)
"""Angular part (rad/s about the yaw frame's x, y, z) of the kick, about the
largest the training pushes sample."""
SCHEDULE_ORDER = (
  "push_forward",
  "push_lateral",
  "push_backward",
  "push_combined",
  "kick",
)


@dataclass(frozen=True)
class Disturbance:
  kind: str
  """Type label, for the per-disturbance breakdown."""
  time_s: float
  """Time since the episode start at which it acts (before that control step)."""
  impulse: tuple[float, float] = (0.0, 0.0)
  """Horizontal impulse (N s), yaw frame."""
  lin_kick: tuple[float, float, float] = (0.0, 0.0, 0.0)
  """Extra linear velocity change (m/s), yaw frame."""
  ang_kick: tuple[float, float, float] = (0.0, 0.0, 0.0)
  """Angular velocity change (rad/s), yaw frame."""

  def step(self, fps: float) -> int:
    return round(self.time_s * fps)


def push(kind: str, time_s: float, direction_deg: float, impulse: float) -> Disturbance:
  a = math.radians(direction_deg)
  return Disturbance(
    kind, time_s, impulse=(impulse * math.cos(a), impulse * math.sin(a))
  )


def standard_schedule(
  start_s: float,
  end_s: float,
  impulse: float = 40.0,
  first_s: float = 1.0,
  spacing_s: float = 1.8,
) -> tuple[Disturbance, ...]:
  """The fixed schedule: push forward, lateral (left), backward, combined
  (back-left), then a kick, one every `spacing_s` from `start_s + first_s`.

  Each keeps `spacing_s` to itself (its recovery window); those whose window
  would pass `end_s` are left out.
  """
  out = []
  for i, kind in enumerate(SCHEDULE_ORDER):
    t = start_s + first_s + i * spacing_s
    if t + spacing_s > end_s + 1e-9:
      break
    if kind == "kick":
      out.append(Disturbance(kind, t, lin_kick=KICK_LIN, ang_kick=KICK_ANG))
    else:
      out.append(push(kind, t, PUSH_DIRECTIONS[kind], impulse))
  return tuple(out)


@dataclass(frozen=True)
class EnvelopeGrid:
  """Push directions (degrees) x impulses (N s) of the push envelope."""

  directions: tuple[float, ...]
  impulses: tuple[float, ...]

  @staticmethod
  def full() -> EnvelopeGrid:
    """Up to 150 N s (4.5 m/s on the G1), past what the stock policy survives."""
    return EnvelopeGrid(
      tuple(45.0 * i for i in range(8)), (30.0, 60.0, 90.0, 120.0, 150.0)
    )

  @staticmethod
  def small() -> EnvelopeGrid:
    return EnvelopeGrid((0.0, 90.0), (30.0, 120.0))

  def cells(self) -> list[tuple[int, int]]:
    """(direction index, impulse index) of every cell."""
    return [
      (i, j) for i in range(len(self.directions)) for j in range(len(self.impulses))
    ]


def robot_mass(robot: Entity) -> torch.Tensor:
  """Total mass (kg) of the robot in each env, (N,)."""
  return robot.data.model.body_mass[:, robot.indexing.body_ids].sum(-1)


def apply_disturbances(
  robot: Entity,
  env_ids: torch.Tensor,
  impulse: torch.Tensor,
  lin_kick: torch.Tensor,
  ang_kick: torch.Tensor,
) -> None:
  """Change the root velocity of `env_ids` (see module doc).

  `impulse` (K, 2) N s, `lin_kick` (K, 3) m/s and `ang_kick` (K, 3) rad/s are
  in each robot's yaw frame. Call between env steps (derived state fresh).
  """
  mass = robot_mass(robot)[env_ids]
  dv = lin_kick.clone()
  dv[:, :2] += impulse / mass[:, None]
  q = yaw_quat(robot.data.root_link_quat_w[env_ids])
  vel = robot.data.root_link_vel_w[env_ids].clone()
  vel[:, :3] += quat_apply(q, dv)
  vel[:, 3:] += quat_apply(q, ang_kick)
  robot.write_root_link_velocity_to_sim(vel, env_ids=env_ids)
