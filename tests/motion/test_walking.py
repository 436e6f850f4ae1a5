"""The walking filter: keeps upright walks, drops crouches, pauses and standing."""

from __future__ import annotations

import numpy as np

from mjlab_psm.motion import Clip, WalkingFilterCfg, walking_segments
from mjlab_psm.robots import G1

CFG = WalkingFilterCfg()
CONTROL_FPS = 50.0
CROUCHED = 0.66
"""m: the LAFAN1 crouched walks sit below this; upright walking never does."""


def _profile(pieces: list[tuple[float, float, float]]) -> Clip:
  """A clip from (seconds, speed m/s, root height m) pieces, walking along x."""
  speed = np.concatenate([np.full(round(s * CONTROL_FPS), v) for s, v, _ in pieces])
  height = np.concatenate([np.full(round(s * CONTROL_FPS), h) for s, _, h in pieces])
  t = len(speed)
  root_pos = np.column_stack([np.cumsum(speed) / CONTROL_FPS, np.zeros(t), height])
  quat = np.tile([1.0, 0.0, 0.0, 0.0], (t, 1))
  return Clip(
    "profile", CONTROL_FPS, root_pos, quat, np.zeros((t, len(G1.joint_names)))
  )


def _kept(segments: list[Clip]) -> int:
  return sum(s.num_frames for s in segments)


def test_drops_crouch_and_standing() -> None:
  clip = _profile([(5, 1.0, 0.76), (4, 0.5, 0.62), (3, 0.0, 0.76), (3, 1.2, 0.75)])
  segments = walking_segments(clip, CFG)
  assert len(segments) == 2
  first, second = segments
  assert first.name.startswith("profile_f0-")
  start, stop = (int(x) for x in second.name.split("_f")[1].split("-"))
  # Smoothing lets a walk start up to half a window before its first step.
  assert stop == clip.num_frames
  assert 12 * CONTROL_FPS - CFG.smooth_s * CONTROL_FPS / 2 <= start <= 12 * CONTROL_FPS
  assert first.num_frames == 5 * CONTROL_FPS  # walking right up to the crouch
  for s in segments:
    assert s.root_pos[:, 2].min() > CFG.min_height_ratio * G1.default_height


def test_short_pause_bridged_long_pause_splits() -> None:
  """A 1 s halt dips the 1 s-smoothed speed under 0.2 m/s for 0.4 s: bridged."""
  short = _profile([(4, 1.0, 0.76), (1.0, 0.0, 0.76), (4, 1.0, 0.76)])
  assert len(walking_segments(short, CFG)) == 1
  no_bridge = WalkingFilterCfg(max_pause_s=0.0)
  assert len(walking_segments(short, no_bridge)) == 2
  long = _profile([(4, 1.0, 0.76), (2.5, 0.0, 0.76), (4, 1.0, 0.76)])
  assert len(walking_segments(long, CFG)) == 2


def test_too_short_or_too_fast_dropped() -> None:
  assert walking_segments(_profile([(1.5, 1.0, 0.76)]), CFG) == []
  assert walking_segments(_profile([(5, 3.0, 0.76)]), CFG) == []


def test_shared_clips(lafan_clips: dict[str, Clip]) -> None:
  """Crouched walking in walk2/walk3 is dropped; most of walk1/walk4 is kept."""
  print(f"\n{'clip':16} {'total min':>9} {'kept min':>9} {'kept':>5} {'segs':>5}")
  kept_share = {}
  for name, clip in lafan_clips.items():
    segments = walking_segments(clip, CFG)
    kept_share[name] = _kept(segments) / clip.num_frames
    total_min = clip.num_frames / CONTROL_FPS / 60
    kept_min = _kept(segments) / CONTROL_FPS / 60
    print(
      f"{name:16} {total_min:9.2f} {kept_min:9.2f} "
      f"{kept_share[name]:5.0%} {len(segments):5d}"
    )
    for s in segments:
      assert s.duration >= CFG.min_duration_s - 1 / CONTROL_FPS
      assert s.root_pos[:, 2].min() > CROUCHED
    crouched = clip.root_pos[:, 2] < CROUCHED
    if name.startswith(("walk2_subject3", "walk3_subject1", "walk3_subject3")):
      assert crouched.mean() > 0.1, f"{name} was expected to contain crouches"
  for name in ("walk1_subject1", "walk1_subject2"):
    assert kept_share[name] > 0.75
  # walk4 stands still a third of the time; all its walking is upright.
  assert kept_share["walk4_subject1"] > 0.55
  assert kept_share["walk3_subject3"] < 0.5  # half of it is crouched
