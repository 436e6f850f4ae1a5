"""Shrink the forecast toward the training mean, per channel, on held-out clips.

With three training subjects, much of what the network learns beyond the mean
pose is one subject's style and does not carry over to a new person. Scaling
each channel's deviation from the training mean by a factor fitted on clips
the network never trained on keeps the part that transfers and damps the rest.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mjlab_psm.predictor.dataset import PredictorDataset
from mjlab_psm.predictor.evaluate import predict_windows
from mjlab_psm.predictor.loading import LoadedPredictor


def shrinkage_factors(
  pred: np.ndarray,
  target: np.ndarray,
  mean: np.ndarray,
  mirror_perm: np.ndarray | None = None,
) -> np.ndarray:
  """Per-channel a minimising |mean + a * (pred - mean) - target|^2.

  pred, target: (..., D); mean: (D,). In closed form a_j = <d_j, e_j> / <d_j, d_j>
  with d = pred - mean, e = target - mean, summed over windows and horizon
  steps, and over both channels of a mirror pair when `mirror_perm` is given
  (so the calibration keeps left-right symmetry); clipped to [0, 1] because
  the calibration may damp the forecast but never amplify or invert it.
  A channel whose forecast never leaves the mean gets 1 (no change).
  """
  dim = mean.shape[-1]
  d = (np.asarray(pred, np.float64) - mean).reshape(-1, dim)
  e = (np.asarray(target, np.float64) - mean).reshape(-1, dim)
  num, den = (d * e).sum(0), (d * d).sum(0)
  if mirror_perm is not None:
    num, den = num + num[mirror_perm], den + den[mirror_perm]
  a = np.divide(num, den, out=np.ones(dim), where=den > 0)
  return np.clip(a, 0.0, 1.0)


def fit_calibration(predictor: LoadedPredictor, ds: PredictorDataset) -> np.ndarray:
  """Mirror-tied shrinkage factors (D,) of `predictor`'s forecasts on `ds`.

  `predictor` must be uncalibrated (output_scale all ones): the factors scale
  its raw deviation from the mean.
  """
  if ds.num_windows == 0:
    raise ValueError(f"{ds.source}: no windows to calibrate on")
  pred = predict_windows(predictor, ds.history, ds.command)
  return shrinkage_factors(
    pred,
    ds.target,
    predictor.normalization("target_mean").astype(np.float64),
    predictor.mirror("target").perm,
  )


def calibration_summary(scale: np.ndarray, clips: tuple[str, ...]) -> dict[str, Any]:
  """The metadata entry: on which clips, toward what, and the factors (in
  target_names order, like the normalisation stats)."""
  return {
    "clips": list(clips),
    "toward": "target_mean",
    "output_scale": [float(a) for a in scale],
  }
