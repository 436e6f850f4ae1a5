"""Posture-free figures of a forecast: its swing and its arm swing's shape.

A source's retargeting fixes a static arm posture (wrist roll, elbow bend)
that no lower-body history can tell; raw upper-body RMSE on another source
mostly measures that posture. These figures leave it out:

- swing error (rad): RMSE of (forecast - its clip mean) - (target - its clip
  mean), each clip's mean over its windows and horizon steps, per joint and
  over all measured upper-body joints. Its zero-swing baseline forecasts the
  clip's own mean pose (an error equal to the target's swing).
- arm swing: `mjlab_psm.predictor.arm_swing`'s shoulder swing and arm-leg phase of the
  one-step-ahead forecast and of the clip, per walking segment (windows that
  follow each other with stride 1), averaged over segments weighted by their
  windows. The leg is the clip's own hip pitch, one step later than the last
  history step, so that it lines up with the forecast.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from mjlab_psm.predictor.arm_swing import ARM_LEG, swing_amplitude, swing_phase
from mjlab_psm.predictor.dataset import PredictorDataset

ARM_SWING = tuple(
  f"{kind}_{side}"
  for kind in ("shoulder_swing", "arm_leg_phase")
  for side, _, _ in ARM_LEG
)
"""Keys of `arm_swing`, as eval's naturalness names them."""


def clip_centred(values: np.ndarray, clip_index: np.ndarray) -> np.ndarray:
  """(N, K, D) values less the mean over each clip's windows and steps."""
  out = np.asarray(values, dtype=np.float64).copy()
  for c in np.unique(clip_index):
    rows = clip_index == c
    out[rows] -= out[rows].mean(axis=(0, 1))
  return out


def segments(ds: PredictorDataset) -> list[slice]:
  """Runs of windows of one clip that follow each other with stride 1 (window
  i + 1's history is window i's shifted by one step)."""
  if ds.num_windows == 0:
    return []
  h = ds.history
  follows = np.all(h[1:, :-1] == h[:-1, 1:], axis=(1, 2)) & (
    ds.clip_index[1:] == ds.clip_index[:-1]
  )
  cuts = np.concatenate([[0], np.flatnonzero(~follows) + 1, [ds.num_windows]])
  return [slice(int(a), int(b)) for a, b in zip(cuts[:-1], cuts[1:], strict=True)]


def arm_swing(
  ds: PredictorDataset, forecasts: Mapping[str, np.ndarray]
) -> dict[str, dict[str, float | None]]:
  """`ARM_SWING` of the clip and of each (N, K, D) forecast, {key: {name: value}}."""
  targets = {"clip": ds.target, **forecasts}
  cols = {}
  for side, shoulder, hip in ARM_LEG:
    if shoulder in ds.target_names and hip in ds.history_names:
      cols[side] = (ds.target_names.index(shoulder), ds.history_names.index(hip))
  measured = ds.window_mask()
  sums = {key: {name: 0.0 for name in targets} for key in ARM_SWING}
  weights = {key: {name: 0.0 for name in targets} for key in ARM_SWING}
  for seg in segments(ds):
    n = seg.stop - seg.start
    if n < 3:
      continue
    for side, (arm_col, leg_col) in cols.items():
      if measured is not None and not measured[seg.start, arm_col]:
        continue
      leg = ds.history[seg, -1, leg_col][1:]
      for name, values in targets.items():
        arm = np.asarray(values[seg, 0, arm_col], dtype=np.float64)[:-1]
        for key, value in (
          (f"shoulder_swing_{side}", swing_amplitude(arm)),
          (f"arm_leg_phase_{side}", swing_phase(arm, leg)),
        ):
          if np.isfinite(value):
            sums[key][name] += n * value
            weights[key][name] += n
  return {
    key: {
      name: (sums[key][name] / weights[key][name] if weights[key][name] else None)
      for name in targets
    }
    for key in ARM_SWING
  }
