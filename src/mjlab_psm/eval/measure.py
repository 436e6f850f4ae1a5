"""What is measured on one policy's rollouts of the plan (`eval.protocol`).

Nominal trajectories that did not fall: velocity and yaw-rate RMSE, style DTW
against the source clip (clip windows) and gait naturalness, beside the clip's
own; disturbed ones: falls and, per disturbance, T_vel and the post-disturbance
error (`eval.metrics`); the envelope: survival per cell. The result is a
`Measured` (`eval.results` dataclasses), which `eval.run` names after its policy.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict

import numpy as np

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.eval.config import ProtocolCfg
from mjlab_psm.eval.metrics import (
  StyleSigmas,
  planar_error,
  rate_stat,
  recovery,
  rmse,
  stat,
  steering_rmse,
  style_dtw,
  target_features,
)
from mjlab_psm.eval.naturalness import NATURALNESS, naturalness
from mjlab_psm.eval.protocol import Trial, envelope_grid
from mjlab_psm.eval.results import (
  DisturbanceResult,
  Envelope,
  GroupResult,
  Measured,
  RateStat,
  RecoveryEvent,
  RecoverySummary,
  Stat,
  Trajectory,
)
from mjlab_psm.eval.rollout import Rollouts


def measure(
  trials: Sequence[Trial], r: Rollouts, cfg: ProtocolCfg, sigmas: StyleSigmas
) -> Measured:
  """What is measured on one policy's rollouts of `trials` (module doc)."""
  warm = round(cfg.warmup_s * CONTROL_FPS)
  err = planar_error(r)
  yaw_err = r.command[..., 2] - r.twist[..., 2]
  features = target_features(r)
  contact = r.contact()
  pairs = []
  rows = []
  for n, t in enumerate(trials):
    fell = bool(r.fell[n])
    row = Trajectory(
      t.group,
      t.name,
      t.scenario,
      t.clip,
      t.replica,
      fell,
      float(r.fall_step[n] / CONTROL_FPS) if fell else None,
    )
    if t.group == "nominal" and not fell:
      frames = slice(warm, int(r.length[n]))
      row.velocity_rmse = rmse(err[n, frames])
      row.yaw_rate_rmse = rmse(yaw_err[n, frames])
      row.steering_rmse = steering_rmse(r.twist[n, frames, 2], r.command[n, frames, 2])
      if t.reference is not None:
        row.upper_body_dtw, row.gait_dtw = style_dtw(
          features[n, frames], t.reference, sigmas
        )
      mine = naturalness(
        r.joint_pos[n, frames], contact[n, frames], features[n, frames]
      )
      row.naturalness = _finite(mine)
      if t.reference_joint_pos is not None:
        clip = naturalness(t.reference_joint_pos, t.reference_contact, t.reference)
        row.clip_naturalness = _finite(clip)
        pairs.append((mine, clip))
    rows.append(row)
  events = _events(trials, r, err, cfg)
  nominal = [x for x in rows if x.group == "nominal"]
  disturbed = [x for x in rows if x.group == "disturbed"]
  return Measured(
    upper_body_dtw=_stat(nominal, "upper_body_dtw"),
    gait_dtw=_stat(nominal, "gait_dtw"),
    velocity_rmse=_stat(nominal, "velocity_rmse"),
    yaw_rate_rmse=_stat(nominal, "yaw_rate_rmse"),
    steering_rmse=_stat(nominal, "steering_rmse"),
    fall_rate=_fall_rate(disturbed),
    nominal_fall_rate=_fall_rate(nominal),
    recovery=_recovery_summary(events),
    naturalness={k: stat(m[k] for m, _ in pairs) for k in NATURALNESS},
    clip_naturalness={k: stat(c[k] for _, c in pairs) for k in NATURALNESS},
    per_scenario=_per_key(rows, "scenario"),
    per_clip=_per_key(rows, "clip"),
    per_disturbance=_per_disturbance(events),
    envelope=_envelope(trials, r, cfg),
    trajectories=rows,
  )


def _finite(values: dict[str, float]) -> dict[str, float | None]:
  """`values` for JSON: None where NaN (nothing to measure)."""
  return {k: v if np.isfinite(v) else None for k, v in values.items()}


def _stat(rows: list[Trajectory], key: str) -> Stat:
  """`stat` of a measurement over the rows that have it."""
  values = (getattr(x, key) for x in rows)
  return stat(np.nan if v is None else v for v in values)


def _events(
  trials: Sequence[Trial], r: Rollouts, err: np.ndarray, cfg: ProtocolCfg
) -> list[RecoveryEvent]:
  hold = round(cfg.recovery_hold_s * CONTROL_FPS)
  post = round(cfg.post_window_s * CONTROL_FPS)
  out = []
  for n, t in enumerate(trials):
    if t.group != "disturbed":
      continue
    steps = [e.step(CONTROL_FPS) for e in t.spec.disturbances] + [int(r.length[n])]
    fall = int(r.fall_step[n])
    for e, start, stop in zip(t.spec.disturbances, steps[:-1], steps[1:], strict=True):
      if 0 <= fall < start:
        break
      rec = recovery(err[n], start, stop, fall, cfg.recovery_eps, hold, post)
      out.append(RecoveryEvent(e.kind, t.replica, **asdict(rec)))
  return out


def _fall_rate(rows: list[Trajectory]) -> RateStat:
  return rate_stat(
    np.array([x.fell for x in rows]), np.array([x.replica for x in rows])
  )


def _recovery_summary(events: list[RecoveryEvent]) -> RecoverySummary:
  outcomes = [e.outcome for e in events]
  return RecoverySummary(
    t_vel=stat(e.t_vel for e in events),
    post_disturbance_velocity_error=stat(e.post_error for e in events),
    disturbances=len(events),
    recovered=outcomes.count("recovered"),
    censored=outcomes.count("censored"),
    fell=outcomes.count("fell"),
  )


def _per_key(rows: list[Trajectory], key: str) -> dict[str, GroupResult]:
  """Nominal and disturbed figures per value of `key` ("scenario" or "clip").

  Per clip, a tracking policy meets the velocity policies on its own clip's
  windows; those it leaves out (no room for its warm-up) the velocity
  policies still run.
  """
  out = {}
  groups = ("nominal", "disturbed")
  values = {getattr(x, key) for x in rows if x.group in groups} - {None}
  for value in sorted(values):
    mine = [x for x in rows if getattr(x, key) == value]
    nominal = [x for x in mine if x.group == "nominal"]
    disturbed = [x for x in mine if x.group == "disturbed"]
    out[value] = GroupResult(
      trajectories=len(nominal),
      upper_body_dtw=_stat(nominal, "upper_body_dtw"),
      gait_dtw=_stat(nominal, "gait_dtw"),
      velocity_rmse=_stat(nominal, "velocity_rmse"),
      nominal_fall_rate=_fall_rate(nominal),
      fall_rate=_fall_rate(disturbed),
    )
  return out


def _per_disturbance(events: list[RecoveryEvent]) -> dict[str, DisturbanceResult]:
  out = {}
  for kind in dict.fromkeys(e.kind for e in events):
    mine = [e for e in events if e.kind == kind]
    fell = np.array([e.outcome == "fell" for e in mine])
    out[kind] = DisturbanceResult(
      rate_stat(fell, np.array([e.replica for e in mine])), _recovery_summary(mine)
    )
  return out


def _envelope(
  trials: Sequence[Trial], r: Rollouts, cfg: ProtocolCfg
) -> Envelope | None:
  grid = envelope_grid(cfg.envelope)
  if grid is None:
    return None
  fell = np.zeros((len(grid.directions), len(grid.impulses)))
  count = np.zeros_like(fell)
  before = 0
  for n, t in enumerate(trials):
    if t.group != "envelope":
      continue
    if 0 <= r.fall_step[n] < t.spec.disturbances[0].step(CONTROL_FPS):
      before += 1  # says nothing about the push: left out of its cell
      continue
    fell[t.cell] += r.fell[n]
    count[t.cell] += 1
  return Envelope(
    directions_deg=list(grid.directions),
    impulses_ns=list(grid.impulses),
    survival=[  # None: no trial left in the cell
      [float(100.0 * (1 - f / c)) if c else None for f, c in zip(*row, strict=True)]
      for row in zip(fell, count, strict=True)
    ],
    trials_per_cell=int(count.max()),
    fell_before_push=before,
  )
