"""Which trajectories one policy runs, and what is measured on each.

Every schedule runs twice per replica (seed): *nominal* (no disturbance:
style DTW, velocity RMSE, falls) and *disturbed* (the fixed push schedule:
falls, post-disturbance velocity error, T_vel per disturbance type). The
*envelope* adds one single push per (direction, impulse) cell and replica
while walking straight ahead: survival over the grid.

Each trajectory starts with `warmup_s` in which the command ramps linearly
from standing to u(0) (the robot is dropped at rest); metrics skip it. The
schedule is clamped to the task's command ranges first: the velocity error is
measured against the command actually given.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Literal

import numpy as np

from mjlab_psm.eval.disturbances import EnvelopeGrid, push, standard_schedule
from mjlab_psm.eval.env import CommandLimits
from mjlab_psm.eval.metrics import (
  StyleSigmas,
  planar_error,
  rate_stat,
  recovery,
  rmse,
  stat,
  style_dtw,
  target_features,
)
from mjlab_psm.eval.rollout import Rollouts, RolloutSpec
from mjlab_psm.eval.schedules import Schedule
from mjlab_psm.features.layout import FPS


@dataclass
class ProtocolCfg:
  duration_s: float = 10.0
  """Length of every schedule (clip windows and scripted), after the warm-up."""
  warmup_s: float = 1.0
  seeds: int = 2
  """Replicas of every trajectory (independent reset and randomisation draws)."""
  push_impulse: float = 40.0
  """Impulse (N s) of the scheduled pushes: 1.2 m/s on the 33.3 kg G1, about
  twice the largest training push."""
  envelope: Literal["full", "small", "none"] = "full"
  """Push-envelope grid: 8 directions x 5 impulses (30-150 N s), 2 x 2, or none."""
  envelope_speed: float = 0.5
  """Forward command (m/s) while the envelope pushes land."""
  envelope_push_s: float = 1.0
  """Time after the warm-up at which the envelope push lands."""
  envelope_watch_s: float = 3.0
  """Time after the envelope push within which a fall counts."""
  recovery_eps: float = 0.25
  """Planar velocity error (m/s) below which the robot has recovered."""
  recovery_hold_s: float = 0.2
  """How long the error must stay below `recovery_eps`."""
  post_window_s: float = 1.0
  """Window after a disturbance of the post-disturbance velocity error."""
  fall_height: float = 0.4
  """Root height (m) below which the robot counts as fallen."""


@dataclass(frozen=True)
class Trial:
  group: Literal["nominal", "disturbed", "envelope"]
  name: str
  scenario: str
  """'clip/<kind>' or 'scripted/<kind>' (the envelope's: 'envelope')."""
  replica: int
  spec: RolloutSpec
  reference: np.ndarray | None = None
  cell: tuple[int, int] | None = None


def plan(
  schedules: Sequence[Schedule], cfg: ProtocolCfg, limits: CommandLimits
) -> list[Trial]:
  """Nominal and disturbed trials of every schedule, then the envelope's."""
  warm = round(cfg.warmup_s * FPS)
  end_s = cfg.warmup_s + cfg.duration_s
  pushes = standard_schedule(cfg.warmup_s, end_s, cfg.push_impulse)
  trials = []
  for s in schedules:
    twist = _with_warmup(limits.clamp(s.twist), warm)
    scenario = f"{'clip' if s.reference is not None else 'scripted'}/{s.kind}"
    for r in range(cfg.seeds):
      trials.append(
        Trial("nominal", s.name, scenario, r, RolloutSpec(twist), s.reference)
      )
      trials.append(Trial("disturbed", s.name, scenario, r, RolloutSpec(twist, pushes)))
  grid = _grid(cfg.envelope)
  if grid is not None:
    steps = round((cfg.envelope_push_s + cfg.envelope_watch_s) * FPS)
    forward = np.tile([cfg.envelope_speed, 0.0, 0.0], (steps, 1))
    twist = _with_warmup(limits.clamp(forward), warm)
    t_push = cfg.warmup_s + cfg.envelope_push_s
    for i, j in grid.cells():
      d, imp = grid.directions[i], grid.impulses[j]
      event = push(f"push_{d:g}deg", t_push, d, imp)
      for r in range(cfg.seeds):
        spec = RolloutSpec(twist, (event,))
        trials.append(
          Trial("envelope", f"{d:g}deg_{imp:g}Ns", "envelope", r, spec, cell=(i, j))
        )
  return trials


def _grid(kind: str) -> EnvelopeGrid | None:
  if kind == "none":
    return None
  return EnvelopeGrid.full() if kind == "full" else EnvelopeGrid.small()


def _with_warmup(twist: np.ndarray, steps: int) -> np.ndarray:
  ramp = twist[:1] * (np.arange(steps) / max(steps, 1))[:, None]
  return np.concatenate([ramp, twist]).astype(np.float32)


def measure(
  trials: Sequence[Trial], r: Rollouts, cfg: ProtocolCfg, sigmas: StyleSigmas
) -> dict:
  """metrics.json's entry for one policy, from its rollouts of `trials`."""
  warm = round(cfg.warmup_s * FPS)
  err = planar_error(r)
  yaw_err = r.command[..., 2] - r.twist[..., 2]
  features = target_features(r)
  rows = []
  for n, t in enumerate(trials):
    fell = bool(r.fell[n])
    row = {
      "group": t.group,
      "name": t.name,
      "scenario": t.scenario,
      "replica": t.replica,
      "fell": fell,
      "fall_time_s": float(r.fall_step[n] / FPS) if fell else None,
    }
    if t.group == "nominal" and not fell:
      frames = slice(warm, int(r.length[n]))
      row["velocity_rmse"] = rmse(err[n, frames])
      row["yaw_rate_rmse"] = rmse(yaw_err[n, frames])
      if t.reference is not None:
        row["upper_body_dtw"], row["gait_dtw"] = style_dtw(
          features[n, frames], t.reference, sigmas
        )
    rows.append(row)
  events = _events(trials, r, err, cfg)
  return {
    **_summary(rows, events),
    "per_scenario": _per_scenario(rows),
    "per_disturbance": _per_disturbance(events),
    "envelope": _envelope(trials, r, cfg),
    "trajectories": rows,
  }


def _events(
  trials: Sequence[Trial], r: Rollouts, err: np.ndarray, cfg: ProtocolCfg
) -> list[dict]:
  hold = round(cfg.recovery_hold_s * FPS)
  post = round(cfg.post_window_s * FPS)
  out = []
  for n, t in enumerate(trials):
    if t.group != "disturbed":
      continue
    steps = [e.step(FPS) for e in t.spec.disturbances] + [int(r.length[n])]
    fall = int(r.fall_step[n])
    for e, start, stop in zip(t.spec.disturbances, steps[:-1], steps[1:], strict=True):
      if 0 <= fall < start:
        break
      rec = recovery(err[n], start, stop, fall, cfg.recovery_eps, hold, post)
      out.append({"kind": e.kind, "replica": t.replica, **asdict(rec)})
  return out


def _summary(rows: list[dict], events: list[dict]) -> dict:
  nominal = [x for x in rows if x["group"] == "nominal"]
  disturbed = [x for x in rows if x["group"] == "disturbed"]
  return {
    "upper_body_dtw": stat(x.get("upper_body_dtw", np.nan) for x in nominal),
    "gait_dtw": stat(x.get("gait_dtw", np.nan) for x in nominal),
    "velocity_rmse": stat(x.get("velocity_rmse", np.nan) for x in nominal),
    "yaw_rate_rmse": stat(x.get("yaw_rate_rmse", np.nan) for x in nominal),
    "fall_rate": _fall_rate(disturbed),
    "nominal_fall_rate": _fall_rate(nominal),
    **_recovery_summary(events),
  }


def _fall_rate(rows: list[dict]) -> dict:
  return rate_stat(
    np.array([x["fell"] for x in rows]), np.array([x["replica"] for x in rows])
  )


def _recovery_summary(events: list[dict]) -> dict:
  outcomes = [e["outcome"] for e in events]
  return {
    "t_vel": stat(e["t_vel"] for e in events),
    "post_disturbance_velocity_error": stat(e["post_error"] for e in events),
    "disturbances": len(events),
    "recovered": outcomes.count("recovered"),
    "censored": outcomes.count("censored"),
    "fell": outcomes.count("fell"),
  }


def _per_scenario(rows: list[dict]) -> dict:
  out = {}
  for scenario in sorted({x["scenario"] for x in rows if x["group"] != "envelope"}):
    nominal = [x for x in rows if x["scenario"] == scenario and x["group"] == "nominal"]
    disturbed = [
      x for x in rows if x["scenario"] == scenario and x["group"] == "disturbed"
    ]
    out[scenario] = {
      "trajectories": len(nominal),
      "upper_body_dtw": stat(x.get("upper_body_dtw", np.nan) for x in nominal),
      "gait_dtw": stat(x.get("gait_dtw", np.nan) for x in nominal),
      "velocity_rmse": stat(x.get("velocity_rmse", np.nan) for x in nominal),
      "nominal_fall_rate": _fall_rate(nominal),
      "fall_rate": _fall_rate(disturbed),
    }
  return out


def _per_disturbance(events: list[dict]) -> dict:
  out = {}
  for kind in dict.fromkeys(e["kind"] for e in events):
    mine = [e for e in events if e["kind"] == kind]
    fell = np.array([e["outcome"] == "fell" for e in mine])
    out[kind] = {
      "fall_rate": rate_stat(fell, np.array([e["replica"] for e in mine])),
      **_recovery_summary(mine),
    }
  return out


def _envelope(trials: Sequence[Trial], r: Rollouts, cfg: ProtocolCfg) -> dict | None:
  grid = _grid(cfg.envelope)
  if grid is None:
    return None
  fell = np.zeros((len(grid.directions), len(grid.impulses)))
  count = np.zeros_like(fell)
  for n, t in enumerate(trials):
    if t.group == "envelope":
      fell[t.cell] += r.fell[n]
      count[t.cell] += 1
  return {
    "directions_deg": list(grid.directions),
    "impulses_ns": list(grid.impulses),
    "survival": (100.0 * (1 - fell / np.maximum(count, 1))).tolist(),
    "trials_per_cell": int(count.max()),
  }
