"""The posture head: the upper-body posture of a source, forecast from its legs.

A swing-only predictor (`data build --upper-highpass-s 1`) forecasts the
training-mean pose plus the gait-locked swing. Each retargeting has its own
static arm posture (elbow bend, wrist roll), and on another source that
constant pose is most of the upper-body error. The lower body's own posture
(knee bend, foot placement, root height) differs between retargetings too,
and tells part of it.

The head is a ridge regression, fitted on raw windows of several sources,
from the window-mean normalised history f (the predictor's own statistics)
to the window's mean upper-body angle y over the horizon:

  min over c, W of sum_i w_i |y_i - c - (f_i - f_mean) W|^2 + ridge |W|^2

with w_i proportional to (windows of window i's source)^-source_balance,
summing to 1 (1: every source weighs alike, whatever its size), channel by
channel over the windows whose source measured it. The forecast's upper body
becomes its swing about `target_mean` plus c + (f - f_mean) W: the module
adds `f @ posture_weight + posture_bias` (`MotionPredictor.set_posture`). A
large `ridge` keeps W small: posture differences within a source (between
its subjects) move the forecast little, the larger ones between sources more.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mjlab_psm.predictor.dataset import PredictorDataset
from mjlab_psm.predictor.model import MotionPredictor

RIDGE = 1.0
"""Default `ridge`, in units of the weighted mean squared error (weights sum to 1)."""


def fit_posture(
  model: MotionPredictor,
  ds: PredictorDataset,
  ridge: float = RIDGE,
  source_balance: float = 1.0,
) -> dict[str, Any]:
  """Fit the posture head of `model` on the raw (not swing-only) windows of
  `ds`, set it on the model, and return what the metadata records."""
  if ds.upper_highpass_s is not None:
    raise ValueError(
      f"{ds.source}: swing-only targets hold no posture; fit the posture head on "
      "windows built without --upper-highpass-s"
    )
  if ridge <= 0:
    raise ValueError(f"ridge must be positive, got {ridge}")
  if ds.num_windows == 0:
    raise ValueError(f"{ds.source}: no windows to fit the posture head on")
  nu = ds.num_upper
  mean = model.history_mean.double().numpy()
  std = model.history_std.double().numpy()
  feats = ((ds.history.astype(np.float64) - mean) / std).mean(axis=1)
  posture = ds.target[..., :nu].astype(np.float64).mean(axis=1)
  sources = ds.window_sources
  counts = {s: int((sources == s).sum()) for s in set(sources)}
  weight = np.array([counts[s] ** -source_balance for s in sources])
  measured = ds.window_mask()
  measured = np.ones((ds.num_windows, nu), bool) if measured is None else measured
  dims = (feats.shape[1], model.target_dim)
  w_full, b_full = np.zeros(dims), np.zeros(model.target_dim)
  centre = model.target_mean.double().numpy()
  for j in range(nu):
    w = weight * measured[:, j]
    if w.sum() == 0:
      continue  # no source measured the joint: the forecast keeps target_mean
    w = w / w.sum()
    f_mean, y_mean = w @ feats, w @ posture[:, j]
    fc = feats - f_mean
    gram = (fc * w[:, None]).T @ fc + ridge * np.eye(dims[0])
    w_full[:, j] = np.linalg.solve(gram, (fc * w[:, None]).T @ (posture[:, j] - y_mean))
    b_full[j] = y_mean - f_mean @ w_full[:, j] - centre[j]
  model.set_posture(w_full, b_full)
  return {
    "ridge": float(ridge),
    "source_balance": float(source_balance),
    "sources": {s: {"windows": n} for s, n in sorted(counts.items())},
    "clips": list(ds.present_clips),
  }
