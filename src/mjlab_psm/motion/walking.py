"""Keep the upright walking of a clip, drop standing, crouching and lying down.

The style reward should imitate walking only, but mocap walking takes contain
crouched walks, pauses and floor work too. A frame is walking when

- the root is upright: its height (per frame, never smoothed or bridged, so a
  crouch always splits a segment) is above `min_height_ratio` x the robot's
  standing height, and
- the root moves: its horizontal speed, averaged over `smooth_s` (about one
  stride, which removes the pelvis's lateral sway), lies in
  [`min_speed`, `max_speed`]. Pauses below `min_speed` of at most `max_pause_s`
  (a turn on the spot, a hesitation) are bridged so they do not cut a walk in
  two; bursts above `max_speed` are not.

Runs of walking frames shorter than `min_duration_s` are dropped.

Defaults come from the LAFAN1 G1 walks: 0.88 of the G1's default height splits
their upright walking, whose root dips only a little below it, from their
crouched walks, which sit lower.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import uniform_filter1d

from mjlab_psm.motion.clip import Clip
from mjlab_psm.robots import G1, RobotSpec


@dataclass(frozen=True)
class WalkingFilterCfg:
  min_speed: float = 0.2
  """m/s, smoothed horizontal root speed."""
  max_speed: float = 2.0
  """m/s; above is running."""
  min_height_ratio: float = 0.88
  """Root height over `RobotSpec.default_height` below which a frame is crouched."""
  min_duration_s: float = 2.0
  smooth_s: float = 1.0
  max_pause_s: float = 0.5


def walking_segments(
  clip: Clip, cfg: WalkingFilterCfg, robot: RobotSpec = G1
) -> list[Clip]:
  """The walking segments, each named `<clip>_f<start>-<stop>` (frames, stop excl.)."""
  return [seg for _, seg in located_walking_segments(clip, cfg, robot)]


def located_walking_segments(
  clip: Clip, cfg: WalkingFilterCfg, robot: RobotSpec = G1
) -> list[tuple[int, Clip]]:
  """`walking_segments`, each with its first frame in `clip`."""
  return [
    (start, clip.segment(start, stop, f"_f{start}-{stop}"))
    for start, stop in _walking_runs(clip, cfg, robot)
  ]


def _walking_runs(
  clip: Clip, cfg: WalkingFilterCfg, robot: RobotSpec
) -> list[tuple[int, int]]:
  if clip.num_frames < 2:
    return []
  velocity = np.gradient(clip.root_pos[:, :2], 1.0 / clip.fps, axis=0)
  window = max(1, round(cfg.smooth_s * clip.fps))
  speed = uniform_filter1d(np.linalg.norm(velocity, axis=1), window, mode="nearest")
  moving = _bridge(speed >= cfg.min_speed, round(cfg.max_pause_s * clip.fps))
  upright = clip.root_pos[:, 2] > cfg.min_height_ratio * robot.default_height
  keep = moving & (speed <= cfg.max_speed) & upright
  min_len = round(cfg.min_duration_s * clip.fps)
  return [(a, b) for a, b in _runs(keep) if b - a >= min_len]


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
  """[start, stop) of each run of True."""
  edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
  starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
  return [(int(a), int(b)) for a, b in zip(starts, stops, strict=True)]


def _bridge(mask: np.ndarray, max_gap: int) -> np.ndarray:
  """`mask` with interior False gaps of at most `max_gap` frames filled."""
  out = mask.copy()
  runs = _runs(mask)
  for (_, stop), (start, _) in zip(runs[:-1], runs[1:], strict=True):
    if start - stop <= max_gap:
      out[stop:start] = True
  return out
