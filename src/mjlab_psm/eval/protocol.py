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
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.eval.config import EvalError, ProtocolCfg
from mjlab_psm.eval.disturbances import EnvelopeGrid, push, standard_schedule
from mjlab_psm.eval.env import CommandLimits
from mjlab_psm.eval.rollout import RolloutSpec
from mjlab_psm.eval.schedules import Schedule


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
  grid = envelope_grid(cfg.envelope)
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


def envelope_grid(kind: str) -> EnvelopeGrid | None:
  if kind == "none":
    return None
  return EnvelopeGrid.full() if kind == "full" else EnvelopeGrid.small()


def _with_warmup(twist: np.ndarray, steps: int) -> np.ndarray:
  ramp = twist[:1] * (np.arange(steps) / max(steps, 1))[:, None]
  return np.concatenate([ramp, twist]).astype(np.float32)
