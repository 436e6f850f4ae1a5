"""Velocity-command cues: the same function of a velocity sequence offline and online.

The block (18 numbers) is the current target twist (vx, vy, wz) and, for each
lookahead L in (15, 30, 45) control steps, the planar pose reached after L
steps of integrating the twist sequence from the current yaw frame:
displacement (dx, dy) in that frame (m), heading direction (cos, sin) of the
yaw change, and the yaw change itself (rad).

Where mocap and simulation meet: *online*, the twist sequence is the velocity
command held constant (a constant-twist arc), or a schedule's future values
when known. *Offline*, it is the clip's own yaw-frame root twist smoothed over
one gait cycle (`smooth_twist`), which removes step-to-step sway that a
command never has. Both then go through `command_cues`, so the predictor sees
the same function of a velocity in both worlds.
"""

from __future__ import annotations

import torch

LOOKAHEADS = (15, 30, 45)
COMMAND_NAMES = ("cmd_vx", "cmd_vy", "cmd_wz") + tuple(
  f"{k}_{la}"
  for la in LOOKAHEADS
  for k in ("dx", "dy", "heading_cos", "heading_sin", "dyaw")
)


def command_cues(twist_seq: torch.Tensor, dt: float) -> torch.Tensor:
  """Cues (..., 18) from twists (..., L+1, 3) at t, t+1, ..., t+L (L = 45).

  Step k moves by the twist at k expressed in the yaw frame reached at k
  (explicit Euler on a unicycle), so a constant twist traces a circular arc.
  """
  horizon = max(LOOKAHEADS)
  if twist_seq.shape[-2] < horizon + 1:
    raise ValueError(f"need {horizon + 1} twists, got {twist_seq.shape[-2]}")
  vx, vy, wz = (
    twist_seq[..., :horizon, 0],
    twist_seq[..., :horizon, 1],
    twist_seq[..., :horizon, 2],
  )
  turn = wz * dt
  yaw = torch.cumsum(turn, dim=-1)
  yaw_before = yaw - turn
  c, s = torch.cos(yaw_before), torch.sin(yaw_before)
  dx = torch.cumsum((c * vx - s * vy) * dt, dim=-1)
  dy = torch.cumsum((s * vx + c * vy) * dt, dim=-1)
  # Pick the lookahead steps first (as views), so cos / sin and the stacking
  # run once over all lookaheads: few small ops per simulator step.
  at = torch.stack(
    [t[..., la - 1] for la in LOOKAHEADS for t in (dx, dy, yaw)], dim=-1
  ).unflatten(-1, (len(LOOKAHEADS), 3))
  d_x, d_y, d_yaw = at[..., 0], at[..., 1], at[..., 2]
  block = torch.stack([d_x, d_y, torch.cos(d_yaw), torch.sin(d_yaw), d_yaw], dim=-1)
  return torch.cat([twist_seq[..., 0, :], block.flatten(-2)], dim=-1)


def constant_twist(twist: torch.Tensor) -> torch.Tensor:
  """A held command (..., 3) as the twist sequence (..., L+1, 3) it implies."""
  return twist.unsqueeze(-2).expand(twist.shape[:-1] + (max(LOOKAHEADS) + 1, 3))


def smooth_twist(twist: torch.Tensor, window: int) -> torch.Tensor:
  """Centred moving average over time (T, 3) with edge padding (offline only)."""
  if window <= 1:
    return twist
  half = window // 2
  padded = torch.cat(
    [twist[:1].expand(half, -1), twist, twist[-1:].expand(half, -1)], dim=0
  )
  kernel = torch.ones(1, 1, 2 * half + 1, dtype=twist.dtype) / (2 * half + 1)
  out = torch.nn.functional.conv1d(padded.T.unsqueeze(1), kernel)
  return out.squeeze(1).T


def future_twists(twist: torch.Tensor) -> torch.Tensor:
  """For each frame t of a clip (T, 3), twists at t..t+L (T, L+1, 3), edge-padded."""
  horizon = max(LOOKAHEADS)
  padded = torch.cat([twist, twist[-1:].expand(horizon, -1)], dim=0)
  return padded.unfold(0, horizon + 1, 1).transpose(-1, -2)
