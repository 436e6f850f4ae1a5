"""Velocity schedules u(t) = (vx, vy, wz) in the yaw frame at 50 Hz.

Two sources:
- held-out clips: each walking segment (`walking_segments`) is cut into
  consecutive windows of `window_s` (the remainder is dropped). u(t) is the
  clip's smoothed yaw-frame root twist, the very signal the predictor's
  command cues are built from offline (`clip_features(...).command[:, :3]`),
  and each window keeps the clip's target features (17 upper-body joints, 8
  gait descriptors; `target_step`) over the same frames as its style reference,
  with the clip's joint angles and contact flags there, on which the
  naturalness metrics (`mjlab_psm.eval.naturalness`) of the clip are measured.
  A window also records where it lies in its clip (`Schedule.start_frame`),
  which a tracking task (G1-Tracking) plays from there instead of following
  u(t).
- scripted: constant forward walking, a lateral sinusoid, heading changes and
  accelerate-decelerate, with no reference (no style DTW is computed for them).

A clip window is classed by its dominant motion: the largest of
|mean vx| / 0.8 m/s (forward), rms vy / 0.3 m/s (lateral), rms wz / 0.5 rad/s
(turn) and std vx / 0.3 m/s (accel_decel): a score of 1 means the motion is
clearly there (0.5 rad/s is the yaw-rate range the velocity tasks train on).

Clip frames are 50 Hz frames of `load_clip(path)`, which resamples every
format to the control rate on loading (`motion.ingest.finish`); the walking
segments and windows index that clip. G1-Tracking's motion command plays
`tracking_npz(path)` (`mdp.tracking`): a 50 Hz npz in place, which
`load_clip` reads as is, or `write_tracking_npz(load_clip(path))`, whose own
resampling to 50 Hz is then the identity. Either way frame i of a window's
clip is frame i of the tracking task's motion.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from itertools import islice
from pathlib import Path

import numpy as np

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.features.gait import ContactRule
from mjlab_psm.features.layout import FeatureLayout
from mjlab_psm.features.offline import clip_features
from mjlab_psm.motion.clip import Clip
from mjlab_psm.motion.kinematics import RobotKinematics
from mjlab_psm.motion.resample import resample
from mjlab_psm.motion.walking import WalkingFilterCfg, located_walking_segments
from mjlab_psm.robots import G1, RobotSpec

KINDS = ("forward", "lateral", "turn", "accel_decel")
CLASS_SCALES = {"forward": 0.8, "lateral": 0.3, "turn": 0.5, "accel_decel": 0.3}
"""Divisors of the dominant-motion scores (m/s, m/s, rad/s, m/s)."""


@dataclass(frozen=True)
class Schedule:
  """One velocity schedule, optionally with the clip slice it came from."""

  name: str
  kind: str
  """One of `KINDS`."""
  twist: np.ndarray
  """(T, 3) commanded (vx, vy, wz), yaw frame, one row per control step."""
  reference: np.ndarray | None = None
  """(T, 25) target features of the source clip slice (17 upper, 8 gait)."""
  reference_joint_pos: np.ndarray | None = None
  """(T, J) joint angles of the source clip slice, robot-spec order."""
  reference_contact: np.ndarray | None = None
  """(T, 2) contact flags (left, right) of the source clip slice, by the
  features' kinematic rule on its sole sites (`ContactRule()`)."""
  source: str = "scripted"
  """Where u(t) came from: `<clip segment>[start:stop]` (frames) or 'scripted'."""
  clip: str | None = None
  """Name (file stem) of the source clip; None for a scripted schedule."""
  clip_file: Path | None = None
  """The source clip's file, which a tracking task plays; None if not from one."""
  start_frame: int | None = None
  """First frame of the window in the whole source clip (50 Hz, module doc)."""
  clip_frames: int | None = None
  """Frames of the whole source clip (50 Hz)."""


def classify(twist: np.ndarray) -> str:
  """Dominant motion of a (T, 3) twist (see module doc)."""
  vx, vy, wz = twist[:, 0], twist[:, 1], twist[:, 2]
  scores = {
    "forward": abs(vx.mean()),
    "lateral": np.sqrt(np.mean(vy**2)),
    "turn": np.sqrt(np.mean(wz**2)),
    "accel_decel": vx.std(),
  }
  return max(KINDS, key=lambda k: scores[k] / CLASS_SCALES[k])


def clip_schedules(
  clips: Sequence[Clip],
  window_s: float = 10.0,
  max_windows: int | None = None,
  walking: WalkingFilterCfg | None = None,
  robot: RobotSpec = G1,
) -> list[Schedule]:
  """Windows of `window_s` of every clip's walking, at most `max_windows` per clip."""
  kin = RobotKinematics(robot)
  out: list[Schedule] = []
  for clip in clips:
    windows = _windows(
      resample(clip, CONTROL_FPS),
      round(window_s * CONTROL_FPS),
      walking or WalkingFilterCfg(),
      kin,
    )
    out += islice(windows, max_windows)
  return out


def _windows(
  clip: Clip, n: int, walking: WalkingFilterCfg, kin: RobotKinematics
) -> Iterator[Schedule]:
  """Consecutive n-frame windows of each walking segment (features computed lazily)."""
  layout = FeatureLayout.from_robot(kin.robot)
  clip_file = Path(clip.source) if clip.source else None
  for seg_start, seg in located_walking_segments(clip, walking, kin.robot):
    if seg.num_frames < n:
      continue
    feats = clip_features(seg, kin.forward(seg), layout, ContactRule())
    twist = feats.command[:, :3].numpy().astype(np.float64)
    target = feats.target.numpy().astype(np.float64)
    contact = feats.contact.numpy()
    for start in range(0, seg.num_frames - n + 1, n):
      window = twist[start : start + n]
      yield Schedule(
        name=f"{seg.name}_w{start // n}",
        kind=classify(window),
        twist=window,
        reference=target[start : start + n],
        reference_joint_pos=seg.joint_pos[start : start + n],
        reference_contact=contact[start : start + n],
        source=f"{seg.name}[{start}:{start + n}]",
        clip=clip.name,
        clip_file=clip_file,
        start_frame=seg_start + start,
        clip_frames=clip.num_frames,
      )


def scripted_schedules(duration_s: float = 10.0) -> list[Schedule]:
  """One schedule of each kind, `duration_s` long."""
  t = np.arange(round(duration_s * CONTROL_FPS)) / CONTROL_FPS
  zero = np.zeros_like(t)
  forward = np.stack([np.full_like(t, 0.8), zero, zero], -1)
  lateral = np.stack([zero, 0.4 * np.sin(2 * np.pi * t / 4.0), zero], -1)
  accel = np.stack([0.6 * (1 - np.cos(2 * np.pi * t / 5.0)), zero, zero], -1)
  return [
    Schedule("scripted_forward", "forward", forward),
    Schedule("scripted_lateral", "lateral", lateral),
    Schedule(
      "scripted_turn", "turn", np.stack([np.full_like(t, 0.5), zero, _turns(t)], -1)
    ),
    Schedule("scripted_accel_decel", "accel_decel", accel),
  ]


def _turns(t: np.ndarray, rate: float = 0.5, straight_s: float = 1.5) -> np.ndarray:
  """Yaw rate of alternating 90 degree turns: straight, left, straight, right."""
  turn_s = (np.pi / 2) / rate
  period = 2 * (straight_s + turn_s)
  phase = np.mod(t, period)
  left = (phase >= straight_s) & (phase < straight_s + turn_s)
  right = phase >= 2 * straight_s + turn_s
  return rate * (left.astype(float) - right.astype(float))
