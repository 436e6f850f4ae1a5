"""Which trajectories one policy runs, and what is measured on each.

Every schedule runs twice per replica (seed): *nominal* (no disturbance:
style DTW, gait naturalness, velocity RMSE, falls) and *disturbed* (the fixed
push schedule: falls, post-disturbance velocity error, T_vel per disturbance
type). The *envelope* adds one single push per (direction, impulse) cell and
replica while walking straight ahead: survival over the grid.

Gait naturalness (`mjlab_psm.eval.naturalness`) is measured on every nominal
trajectory that did not fall and, on a clip window, on the source clip over
the same window too; the summary's "naturalness" and "clip_naturalness" pool
the clip windows' pairs, so that the clip's figures weight the windows as
the policy's do (a window run by two replicas counts twice for both).

Each trajectory starts with `warmup_s` in which the command ramps linearly
from standing to u(0) (the robot is dropped at rest); metrics skip it. The
schedule is clamped to the task's command ranges first: the velocity error is
measured against the command actually given.

A tracking task (G1-Tracking) cannot follow a velocity schedule: it follows
its clip. It runs the clip windows of its own clip only (no scripted ones),
each on the clip's own frames: the warm-up is the `warmup_s` of the clip
before the window, so that frame `warm` of the trajectory is the window's
first frame, with the same pushes at the same times. The robot starts as its
task resets it (G1-Tracking: standing at rest, like the velocity tasks; on
the clip's reference state of the frame before the warm-up where the motion
command has `reset_to_clip`), and after the last step the motion's frame
counter sits one past the window (`EvalEnv.start`); so a window needs
`warm + 1` clip frames before it and one after it, and those without them (a
walk from the clip's very first frames, one ending on its last) are left out
for tracking. Its envelope pushes land while it follows its clip from the
start of its first window that leaves room for the envelope's trajectory.
Its velocity error is against the clip twist its env commands
(`ClipTwistCommand`), smoothed over the whole clip: within half a smoothing
window (0.5 s) of a walking segment's start or end it differs a little from
the window's u(t), smoothed over the segment.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from typing import Literal

import numpy as np

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.eval.disturbances import EnvelopeGrid, push, standard_schedule
from mjlab_psm.eval.env import CommandLimits, EvalError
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
from mjlab_psm.eval.naturalness import NATURALNESS, naturalness
from mjlab_psm.eval.rollout import Rollouts, RolloutSpec
from mjlab_psm.eval.schedules import Schedule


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
  """Forward command (m/s) while the envelope pushes land (a tracking task
  follows its clip instead, module doc)."""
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
  """(T, 25) target features of the source clip window (nominal clip trials)."""
  reference_joint_pos: np.ndarray | None = None
  """(T, J) joint angles of the source clip window, idem."""
  reference_contact: np.ndarray | None = None
  """(T, 2) contact flags of the source clip window, idem."""
  cell: tuple[int, int] | None = None
  clip: str | None = None
  """Stem of the source clip; None for scripted schedules and the envelope."""


def plan(
  schedules: Sequence[Schedule], cfg: ProtocolCfg, limits: CommandLimits | None
) -> list[Trial]:
  """Nominal and disturbed trials of every schedule, then the envelope's.

  `limits`: the task's command limits; None for a tracking task, which is
  given the clip windows of its own clip (module doc).
  """
  warm = round(cfg.warmup_s * CONTROL_FPS)
  end_s = cfg.warmup_s + cfg.duration_s
  pushes = standard_schedule(cfg.warmup_s, end_s, cfg.push_impulse)
  if limits is None:
    schedules = _trackable(schedules, warm)
  trials = []
  for s in schedules:
    if limits is None:
      nominal = RolloutSpec(clip_frames=_frames(s.start_frame, warm, len(s.twist)))
    else:
      nominal = RolloutSpec(_with_warmup(limits.clamp(s.twist), warm))
    pushed = replace(nominal, disturbances=pushes)
    scenario = f"{'clip' if s.reference is not None else 'scripted'}/{s.kind}"
    for r in range(cfg.seeds):
      trials.append(
        Trial(
          "nominal",
          s.name,
          scenario,
          r,
          nominal,
          s.reference,
          s.reference_joint_pos,
          s.reference_contact,
          clip=s.clip,
        )
      )
      trials.append(Trial("disturbed", s.name, scenario, r, pushed, clip=s.clip))
  grid = _grid(cfg.envelope)
  if grid is not None:
    steps = round((cfg.envelope_push_s + cfg.envelope_watch_s) * CONTROL_FPS)
    if limits is None:
      walk = RolloutSpec(clip_frames=_envelope_frames(schedules, warm, steps))
    else:
      forward = np.tile([cfg.envelope_speed, 0.0, 0.0], (steps, 1))
      walk = RolloutSpec(_with_warmup(limits.clamp(forward), warm))
    t_push = cfg.warmup_s + cfg.envelope_push_s
    for i, j in grid.cells():
      d, imp = grid.directions[i], grid.impulses[j]
      spec = replace(walk, disturbances=(push(f"push_{d:g}deg", t_push, d, imp),))
      for r in range(cfg.seeds):
        trials.append(
          Trial("envelope", f"{d:g}deg_{imp:g}Ns", "envelope", r, spec, cell=(i, j))
        )
  return trials


def _frames(start: int, warm: int, steps: int) -> range:
  """Clip frames of a tracking trajectory: `warm` before `start`, then `steps`."""
  return range(start - warm, start + steps)


def _fits(frames: range, clip_frames: int) -> bool:
  """Whether the clip has the frame before `frames` and the one after (module doc)."""
  return frames.start >= 1 and frames.stop < clip_frames


def _trackable(schedules: Sequence[Schedule], warm: int) -> list[Schedule]:
  """The clip windows (all of one clip) a tracking task can run (module doc)."""
  clips = {s.clip for s in schedules}
  if None in clips or len(clips) != 1:
    got = ", ".join(sorted(c or "(scripted)" for c in clips))
    raise EvalError(
      f"a tracking task runs the clip windows of its own clip only, got: {got}"
    )
  out = [
    s
    for s in schedules
    if _fits(_frames(s.start_frame, warm, len(s.twist)), s.clip_frames)
  ]
  if not out:
    raise EvalError(
      f"no window of clip {schedules[0].clip!r} has the {warm + 1} clip frames "
      "before it (the warm-up and one) and one after it that tracking needs"
    )
  return out


def _envelope_frames(schedules: Sequence[Schedule], warm: int, steps: int) -> range:
  """A tracking task's envelope trajectory: from its first window that leaves
  room for it."""
  for s in schedules:
    frames = _frames(s.start_frame, warm, steps)
    if _fits(frames, s.clip_frames):
      return frames
  raise EvalError(
    f"clip {schedules[0].clip!r} has no window followed by the {steps} frames "
    "of an envelope trajectory; use a shorter envelope or --envelope none"
  )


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
  warm = round(cfg.warmup_s * CONTROL_FPS)
  err = planar_error(r)
  yaw_err = r.command[..., 2] - r.twist[..., 2]
  features = target_features(r)
  contact = r.contact()
  pairs = []
  rows = []
  for n, t in enumerate(trials):
    fell = bool(r.fell[n])
    row = {
      "group": t.group,
      "name": t.name,
      "scenario": t.scenario,
      "clip": t.clip,
      "replica": t.replica,
      "fell": fell,
      "fall_time_s": float(r.fall_step[n] / CONTROL_FPS) if fell else None,
    }
    if t.group == "nominal" and not fell:
      frames = slice(warm, int(r.length[n]))
      row["velocity_rmse"] = rmse(err[n, frames])
      row["yaw_rate_rmse"] = rmse(yaw_err[n, frames])
      if t.reference is not None:
        row["upper_body_dtw"], row["gait_dtw"] = style_dtw(
          features[n, frames], t.reference, sigmas
        )
      mine = naturalness(
        r.joint_pos[n, frames], contact[n, frames], features[n, frames]
      )
      row["naturalness"] = _finite(mine)
      if t.reference_joint_pos is not None:
        clip = naturalness(t.reference_joint_pos, t.reference_contact, t.reference)
        row["clip_naturalness"] = _finite(clip)
        pairs.append((mine, clip))
    rows.append(row)
  events = _events(trials, r, err, cfg)
  return {
    **_summary(rows, events),
    "naturalness": {k: stat(m[k] for m, _ in pairs) for k in NATURALNESS},
    "clip_naturalness": {k: stat(c[k] for _, c in pairs) for k in NATURALNESS},
    "per_scenario": _per_key(rows, "scenario"),
    "per_clip": _per_key(rows, "clip"),
    "per_disturbance": _per_disturbance(events),
    "envelope": _envelope(trials, r, cfg),
    "trajectories": rows,
  }


def _finite(values: dict[str, float]) -> dict[str, float | None]:
  """`values` for JSON: None where NaN (nothing to measure)."""
  return {k: v if np.isfinite(v) else None for k, v in values.items()}


def _events(
  trials: Sequence[Trial], r: Rollouts, err: np.ndarray, cfg: ProtocolCfg
) -> list[dict]:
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


def _per_key(rows: list[dict], key: str) -> dict:
  """Nominal and disturbed figures per value of `key` ("scenario" or "clip").

  Per clip, a tracking policy meets the velocity policies on its own clip's
  windows; those it leaves out (no room for its warm-up) the velocity
  policies still run.
  """
  out = {}
  groups = ("nominal", "disturbed")
  for value in sorted({x[key] for x in rows if x["group"] in groups} - {None}):
    nominal = [x for x in rows if x[key] == value and x["group"] == "nominal"]
    disturbed = [x for x in rows if x[key] == value and x["group"] == "disturbed"]
    out[value] = {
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
  before = 0
  for n, t in enumerate(trials):
    if t.group != "envelope":
      continue
    if 0 <= r.fall_step[n] < t.spec.disturbances[0].step(CONTROL_FPS):
      before += 1  # says nothing about the push: left out of its cell
      continue
    fell[t.cell] += r.fell[n]
    count[t.cell] += 1
  return {
    "directions_deg": list(grid.directions),
    "impulses_ns": list(grid.impulses),
    "survival": [  # None: no trial left in the cell
      [float(100.0 * (1 - f / c)) if c else None for f, c in zip(*row, strict=True)]
      for row in zip(fell, count, strict=True)
    ],
    "trials_per_cell": int(count.max()),
    "fell_before_push": before,
  }
