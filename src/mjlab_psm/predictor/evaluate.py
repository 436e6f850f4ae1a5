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
from mjlab_psm.predictor.dataset import PredictorDataset
from mjlab_psm.predictor.dataset_file import load_dataset
from mjlab_psm.predictor.loading import LoadedPredictor, load_predictor
from mjlab_psm.predictor.posture_free import arm_swing, clip_centred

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
  """Errors of `predictor` on all windows of `clips` (default: all) of `data`,
  over all of them and per source (`sources`, each with the same keys).

  - upper_body_rmse: RMSE (rad) over windows, horizon steps and joints, plus
    per joint. Joints a window's source did not measure count nowhere (a
    per-joint figure is None where no window measured the joint).
  - gait_error: RMSE per gait descriptor, in the descriptor's unit.
  - baselines.mean_pose: always predict the training target mean (from the
    predictor's normalisation stats). baselines.linear: ridge regression
    (alpha `ridge_alpha` on normalised features) from flattened normalised
    history + command to flattened targets, fitted on `train_data`; None
    without `train_data`.
  - swing_error: the same RMSE with each clip's mean removed from target and
    forecast alike (`posture_free`), of the predictor, of the zero-swing
    baseline (the clip's mean pose) and of the linear baseline.
  - arm_swing: shoulder swing (rad) and arm-leg phase (deg) of the clip and of
    the one-step-ahead forecasts (`posture_free.arm_swing`).
  - symmetry_error: mean over windows of the L2 norm, over the full
    (horizon x 25) output in raw units, of f(mirror(x)) - mirror(f(x)).
  """
  if not isinstance(predictor, LoadedPredictor):
    predictor = load_predictor(predictor)
  ds = load_dataset(data)
  if clips is not None:
    ds = ds.select_clips(clips)
  _check_compatible(predictor, ds)

  pred = predict_windows(predictor, ds.history, ds.command, batch_size)
  linear = None
  if train_data is not None:
    ridge = _fit_ridge(predictor, load_dataset(train_data), ridge_alpha)
    linear = _ridge_predict(predictor, ds, ridge)
  m_hist = predictor.mirror("history")
  m_cmd = predictor.mirror("command")
  m_tgt = predictor.mirror("target")
  pred_of_mirror = predict_windows(
    predictor, m_hist.apply(ds.history), m_cmd.apply(ds.command), batch_size
  )
  sym = np.linalg.norm(
    (pred_of_mirror - m_tgt.apply(pred)).reshape(len(pred), -1), axis=1
  )
  forecasts = _Forecasts(pred, linear, predictor.normalization("target_mean"), sym)
  result = _figures(ds, forecasts, np.ones(ds.num_windows, dtype=bool))
  sources = ds.window_sources
  result["sources"] = {
    name: _figures(ds, forecasts, sources == name) for name in ds.present_sources
  }
  return result


@dataclass(frozen=True, eq=False)
class _Forecasts:
  predictor: np.ndarray
  linear: np.ndarray | None
  mean_pose: np.ndarray
  symmetry: np.ndarray


def _figures(ds: PredictorDataset, f: _Forecasts, rows: np.ndarray) -> dict[str, Any]:
  """`evaluate_predictor`'s figures on the windows `rows` of `ds`."""
  part = ds.select_windows(rows)
  names, nu = ds.target_names, ds.num_upper
  target = part.target.astype(np.float64)
  mask = part.window_mask()
  keep = np.ones((part.num_windows, len(names)), bool) if mask is None else mask
  pred = f.predictor[rows]
  linear = None if f.linear is None else f.linear[rows]
  mean_pose = np.broadcast_to(f.mean_pose, target.shape)
  centred = clip_centred(target, part.clip_index)

  def swing(forecast: np.ndarray | None) -> dict[str, Any] | None:
    if forecast is None:
      return None
    err = clip_centred(forecast, part.clip_index) - centred
    return {
      "upper_body": _rmse(err[..., :nu], keep[:, :nu]),
      "per_joint": _per_channel(err, keep, names[:nu]),
    }

  zero = swing(target - centred)
  arm = arm_swing(
    part, {"predictor": pred, **({} if linear is None else {"linear": linear})}
  )
  sym = f.symmetry[rows]
  return {
    "windows": part.num_windows,
    "clips": list(part.present_clips),
    "unmeasured_joints": [n for i, n in enumerate(names[:nu]) if not keep[:, i].any()],
    "upper_body_rmse": {
      "predictor": _rmse((pred - target)[..., :nu], keep[:, :nu]),
      "per_joint": _per_channel(pred - target, keep, names[:nu]),
    },
    "gait_error": _per_channel(pred - target, keep, names[nu:], start=nu),
    "baselines": {
      "mean_pose": _summary(mean_pose - target, keep, names, nu),
      "linear": None if linear is None else _summary(linear - target, keep, names, nu),
    },
    "swing_error": {
      "predictor": swing(pred),
      "zero_swing": zero,
      "linear": swing(linear),
    },
    "arm_swing": arm,
    "symmetry_error": float(sym.mean()) if len(sym) else float("nan"),
  }


def format_table(results: Mapping[str, Any]) -> str:
  """Human-readable summary of `evaluate_predictor`'s result, then one block
  per source where there are several."""
  lines = _table(results)
  sources = results.get("sources", {})
  if len(sources) > 1:
    for name, part in sources.items():
      lines += ["", f"== source {name}", *_table(part)]
  return "\n".join(lines)


def _table(results: Mapping[str, Any]) -> list[str]:
  ub = results["upper_body_rmse"]
  base = results["baselines"]
  linear = base["linear"]
  lines = [
    f"windows: {results['windows']}  clips: {', '.join(results['clips'])}",
  ]
  if results.get("unmeasured_joints"):
    lines.append(f"unmeasured (left out): {', '.join(results['unmeasured_joints'])}")
  lines += [
    "",
    f"{'upper-body RMSE (rad)':<28}{'predictor':>11}{'mean pose':>11}{'linear':>11}",
    f"{'all joints':<28}{_fmt(ub['predictor']):>11}"
    f"{_fmt(base['mean_pose']['upper_body_rmse']):>11}"
    f"{_fmt(linear and linear['upper_body_rmse']):>11}",
  ]
  lines += [f"  {name:<26}{_fmt(err):>11}" for name, err in ub["per_joint"].items()]
  swing = results.get("swing_error")
  if swing:
    sp, zero, lin = swing["predictor"], swing["zero_swing"], swing["linear"]
    lines += [
      "",
      f"{'swing error (rad)':<28}{'predictor':>11}{'zero swing':>11}{'linear':>11}",
      f"{'all joints':<28}{_fmt(sp['upper_body']):>11}{_fmt(zero['upper_body']):>11}"
      f"{_fmt(lin and lin['upper_body']):>11}",
    ]
    lines += [
      f"  {name:<26}{_fmt(err):>11}{_fmt(zero['per_joint'][name]):>11}"
      f"{_fmt(lin and lin['per_joint'][name]):>11}"
      for name, err in sp["per_joint"].items()
    ]
  lines += [
    "",
    f"{'gait descriptor RMSE':<28}{'predictor':>11}{'mean pose':>11}{'linear':>11}",
  ]
  for name, err in results["gait_error"].items():
    label = f"{name} ({GAIT_UNITS.get(name, '?')})"
    lines.append(
      f"  {label:<26}{_fmt(err):>11}{_fmt(base['mean_pose']['gait_error'][name]):>11}"
      f"{_fmt(linear and linear['gait_error'][name]):>11}"
    )
  arm = results.get("arm_swing")
  if arm:
    lines += ["", f"{'arm swing':<28}{'clip':>11}{'predictor':>11}{'linear':>11}"]
    for key, values in arm.items():
      unit = "deg" if "phase" in key else "rad"
      lines.append(
        f"  {key + f' ({unit})':<26}{_fmt(values['clip']):>11}"
        f"{_fmt(values['predictor']):>11}{_fmt(values.get('linear')):>11}"
      )
  lines += ["", f"symmetry error (mean L2, raw units): {results['symmetry_error']:.4f}"]
  return lines


def _fmt(x: float | None) -> str:
  return "-" if x is None or not np.isfinite(x) else f"{x:.4f}"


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


def _rmse(err: np.ndarray, keep: np.ndarray) -> float | None:
  """RMSE of (N, K, C) errors over the channels `keep` (N, C) marks measured;
  None where it marks none (NaN for no windows at all)."""
  if not err.size:
    return float("nan")
  weight = np.broadcast_to(keep[:, None, :], err.shape)
  count = weight.sum()
  return float(np.sqrt(np.sum(np.square(err) * weight) / count)) if count else None


def _per_channel(
  err: np.ndarray, keep: np.ndarray, names: Iterable[str], start: int = 0
) -> dict[str, float | None]:
  return {
    n: _rmse(err[..., start + i : start + i + 1], keep[:, start + i : start + i + 1])
    for i, n in enumerate(names)
  }


def _summary(
  err: np.ndarray, keep: np.ndarray, names: tuple[str, ...], num_upper: int
) -> dict[str, Any]:
  return {
    "upper_body_rmse": _rmse(err[..., :num_upper], keep[:, :num_upper]),
    "gait_error": _per_channel(err, keep, names[num_upper:], start=num_upper),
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
