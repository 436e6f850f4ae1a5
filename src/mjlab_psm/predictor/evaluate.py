"""Offline evaluation of a predictor against simple baselines.

Units: upper-body errors are in rad; gait descriptors keep their own units
(step_length, step_width, root_height in m; foot pitch / yaw in rad;
duty_cycle as a fraction of the gait cycle), see `GAIT_UNITS`.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from mjlab_psm.constants import GAIT_UNITS
from mjlab_psm.predictor.dataset import PredictorDataset, load_dataset
from mjlab_psm.predictor.loading import LoadedPredictor, load_predictor

_CHUNK = 8192
"""Windows per chunk when building ridge features (bounds float64 memory)."""


def evaluate_predictor(
  predictor: LoadedPredictor | str | Path,
  data: PredictorDataset | Mapping[str, Any] | str | Path,
  *,
  clips: Iterable[str] | None = None,
  train_data: PredictorDataset | Mapping[str, Any] | str | Path | None = None,
  ridge_alpha: float = 1.0,
  batch_size: int = 4096,
) -> dict[str, Any]:
  """Errors of `predictor` on all windows of `clips` (default: all) of `data`.

  - upper_body_rmse: RMSE (rad) over windows, horizon steps and joints, plus
    per joint.
  - gait_error: RMSE per gait descriptor, in the descriptor's unit.
  - baselines.mean_pose: always predict the training target mean (from the
    predictor's normalisation stats). baselines.linear: ridge regression
    (alpha `ridge_alpha` on normalised features) from flattened normalised
    history + command to flattened targets, fitted on `train_data`; None
    without `train_data`.
  - symmetry_error: mean over windows of the L2 norm, over the full
    (horizon x 25) output in raw units, of f(mirror(x)) - mirror(f(x)).
  """
  if not isinstance(predictor, LoadedPredictor):
    predictor = load_predictor(predictor)
  ds = load_dataset(data)
  if clips is not None:
    ds = ds.select_clips(clips)
  _check_compatible(predictor, ds)
  num_upper = ds.num_upper
  names = ds.target_names

  pred = predict_windows(predictor, ds.history, ds.command, batch_size)
  target = ds.target.astype(np.float64)
  mean_pose = np.broadcast_to(predictor.normalization("target_mean"), target.shape)
  linear = None
  if train_data is not None:
    ridge = _fit_ridge(predictor, load_dataset(train_data), ridge_alpha)
    linear = _summary(_ridge_predict(predictor, ds, ridge) - target, names, num_upper)

  m_hist = predictor.mirror("history")
  m_cmd = predictor.mirror("command")
  m_tgt = predictor.mirror("target")
  pred_of_mirror = predict_windows(
    predictor, m_hist.apply(ds.history), m_cmd.apply(ds.command), batch_size
  )
  sym = np.linalg.norm(
    (pred_of_mirror - m_tgt.apply(pred)).reshape(len(pred), -1), axis=1
  )

  result = _summary(pred - target, names, num_upper)
  return {
    "windows": ds.num_windows,
    "clips": list(ds.present_clips),
    "upper_body_rmse": {
      "predictor": result["upper_body_rmse"],
      "per_joint": _per_channel(pred - target, names[:num_upper]),
    },
    "gait_error": result["gait_error"],
    "baselines": {
      "mean_pose": _summary(mean_pose - target, names, num_upper),
      "linear": linear,
    },
    "symmetry_error": float(sym.mean()) if len(sym) else float("nan"),
  }


def format_table(results: Mapping[str, Any]) -> str:
  """Human-readable summary of `evaluate_predictor`'s result."""
  ub = results["upper_body_rmse"]
  base = results["baselines"]
  linear = base["linear"]
  lines = [
    f"windows: {results['windows']}  clips: {', '.join(results['clips'])}",
    "",
    f"{'upper-body RMSE (rad)':<28}{'predictor':>11}{'mean pose':>11}{'linear':>11}",
    f"{'all joints':<28}{ub['predictor']:>11.4f}"
    f"{base['mean_pose']['upper_body_rmse']:>11.4f}"
    f"{_fmt(linear and linear['upper_body_rmse']):>11}",
  ]
  lines += [f"  {name:<26}{err:>11.4f}" for name, err in ub["per_joint"].items()]
  lines += [
    "",
    f"{'gait descriptor RMSE':<28}{'predictor':>11}{'mean pose':>11}{'linear':>11}",
  ]
  for name, err in results["gait_error"].items():
    label = f"{name} ({GAIT_UNITS.get(name, '?')})"
    lines.append(
      f"  {label:<26}{err:>11.4f}{base['mean_pose']['gait_error'][name]:>11.4f}"
      f"{_fmt(linear and linear['gait_error'][name]):>11}"
    )
  lines += ["", f"symmetry error (mean L2, raw units): {results['symmetry_error']:.4f}"]
  return "\n".join(lines)


def _fmt(x: float | None) -> str:
  return "-" if x is None else f"{x:.4f}"


def _check_compatible(p: LoadedPredictor, ds: PredictorDataset) -> None:
  for label, a, b in (
    ("history", p.history_names, ds.history_names),
    ("command", p.command_names, ds.command_names),
    ("target", p.target_names, ds.target_names),
  ):
    if a != b:
      diff = sorted(set(a) ^ set(b)) or "same names, other order"
      raise ValueError(
        f"{ds.source}: {label} names differ from the predictor's: {diff}"
      )
  if (p.history_len, p.horizon) != (ds.history_len, ds.horizon):
    raise ValueError(f"{ds.source}: history_len/horizon differ from the predictor's")


def predict_windows(
  p: LoadedPredictor,
  history: np.ndarray,
  command: np.ndarray,
  batch_size: int = 4096,
) -> np.ndarray:
  """Raw forecasts (N, horizon, D), float64, in batches of `batch_size`."""
  out = []
  for i in range(0, len(history), batch_size):
    h = torch.as_tensor(
      np.ascontiguousarray(history[i : i + batch_size]), dtype=torch.float32
    )
    c = torch.as_tensor(
      np.ascontiguousarray(command[i : i + batch_size]), dtype=torch.float32
    )
    out.append(p(h, c).cpu().double().numpy())
  if not out:
    return np.zeros((0, p.horizon, len(p.target_names)))
  return np.concatenate(out)


def _rmse(err: np.ndarray) -> float:
  return float(np.sqrt(np.mean(np.square(err)))) if err.size else float("nan")


def _per_channel(err: np.ndarray, names: Iterable[str]) -> dict[str, float]:
  return {n: _rmse(err[..., i]) for i, n in enumerate(names)}


def _summary(err: np.ndarray, names: tuple[str, ...], num_upper: int) -> dict[str, Any]:
  return {
    "upper_body_rmse": _rmse(err[..., :num_upper]),
    "gait_error": _per_channel(err[..., num_upper:], names[num_upper:]),
  }


def _features(
  p: LoadedPredictor, history: np.ndarray, command: np.ndarray
) -> np.ndarray:
  h = (history - p.normalization("history_mean")) / p.normalization("history_std")
  c = (command - p.normalization("command_mean")) / p.normalization("command_std")
  return np.concatenate([h.reshape(len(h), -1), c], axis=1).astype(np.float64)


@dataclass(frozen=True, eq=False)
class _Ridge:
  """Normalised target ~ (x - x_mean) @ w + y_mean, x the normalised features."""

  w: np.ndarray
  x_mean: np.ndarray
  y_mean: np.ndarray


def _fit_ridge(p: LoadedPredictor, ds: PredictorDataset, alpha: float) -> _Ridge:
  """Closed-form ridge on centred features (bias unpenalised), accumulated in chunks."""
  n = ds.num_windows
  if n == 0:
    raise ValueError(f"{ds.source}: no training windows for the ridge baseline")
  t_mean, t_std = p.normalization("target_mean"), p.normalization("target_std")
  x_sum = y_sum = xx = xy = 0.0
  for i in range(0, n, _CHUNK):
    x = _features(p, ds.history[i : i + _CHUNK], ds.command[i : i + _CHUNK])
    y = ((ds.target[i : i + _CHUNK] - t_mean) / t_std).reshape(len(x), -1)
    y = y.astype(np.float64)
    x_sum, y_sum = x_sum + x.sum(0), y_sum + y.sum(0)
    xx, xy = xx + x.T @ x, xy + x.T @ y
  x_mean, y_mean = x_sum / n, y_sum / n
  xx = xx - n * np.outer(x_mean, x_mean)
  xy = xy - n * np.outer(x_mean, y_mean)
  return _Ridge(np.linalg.solve(xx + alpha * np.eye(len(xx)), xy), x_mean, y_mean)


def _ridge_predict(
  p: LoadedPredictor, ds: PredictorDataset, ridge: _Ridge
) -> np.ndarray:
  """Raw targets (N, horizon, D) predicted by the ridge baseline."""
  t_mean, t_std = p.normalization("target_mean"), p.normalization("target_std")
  out = []
  for i in range(0, ds.num_windows, _CHUNK):
    x = _features(p, ds.history[i : i + _CHUNK], ds.command[i : i + _CHUNK])
    out.append((x - ridge.x_mean) @ ridge.w + ridge.y_mean)
  y = np.concatenate(out) if out else np.zeros((0, ridge.w.shape[1]))
  return y.reshape(ds.num_windows, ds.horizon, -1) * t_std + t_mean
