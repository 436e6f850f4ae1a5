"""Loader and checks for the predictor's window dataset (.npz).

The .npz is produced by another module; this file is the single place that
knows its layout, so a malformed file fails here with a clear message instead
of as a shape error deep inside training.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from mjlab_psm.constants import GAIT_NAMES, STD_FLOOR

VELOCITY_DIM = 3
"""Trailing history channels (root vx, vy, wz) that bypass the GRU."""

_GROUPS = ("history", "command", "target")
_REQUIRED = (
  "history",
  "command",
  "target",
  "clip_index",
  "clip_names",
  "fps",
  "history_len",
  "horizon",
  "feature_version",
  "robot",
) + tuple(
  f"{g}_{suffix}"
  for g in _GROUPS
  for suffix in ("names", "mirror_perm", "mirror_sign", "mean", "std")
)


@dataclass(frozen=True, eq=False)
class MirrorTable:
  """Left-right mirror of a channel vector: `out[..., i] = sign[i] * x[..., perm[i]]`.

  Works on numpy arrays and torch tensors alike (for torch, pass tensors).
  """

  perm: np.ndarray
  sign: np.ndarray

  def apply(self, x: Any) -> Any:
    return x[..., self.perm] * self.sign

  def to_json(self) -> dict[str, list]:
    return {"perm": self.perm.tolist(), "sign": self.sign.tolist()}


@dataclass(frozen=True, eq=False)
class Stats:
  mean: np.ndarray
  std: np.ndarray


@dataclass(frozen=True, eq=False)
class PredictorDataset:
  """All windows of a dataset plus the metadata the predictor must carry."""

  history: np.ndarray
  """(N, history_len, 17) float32, raw units."""
  command: np.ndarray
  """(N, 18) float32."""
  target: np.ndarray
  """(N, horizon, 25) float32: upper-body joints, then `GAIT_NAMES`."""
  clip_index: np.ndarray
  clip_names: tuple[str, ...]
  history_names: tuple[str, ...]
  command_names: tuple[str, ...]
  target_names: tuple[str, ...]
  mirrors: dict[str, MirrorTable]
  """Keyed by "history", "command", "target"."""
  stats: dict[str, Stats]
  fps: float
  history_len: int
  horizon: int
  feature_version: str
  robot: str
  source: str
  """Where the data came from, for error messages and the model card."""
  upper_highpass_s: float | None = None
  """Set when the upper-body targets are swing only: mean pose + (angle - its
  centred moving average over this many seconds); None: raw angles."""

  @property
  def num_windows(self) -> int:
    return int(self.history.shape[0])

  @property
  def minutes(self) -> float:
    """Data duration, counting one window per control step (stride-1 windows)."""
    return self.num_windows / self.fps / 60.0

  @property
  def num_upper(self) -> int:
    return len(self.target_names) - len(GAIT_NAMES)

  @property
  def present_clips(self) -> tuple[str, ...]:
    """Names of clips that own at least one window, sorted."""
    used = np.unique(self.clip_index)
    return tuple(sorted(self.clip_names[i] for i in used))

  def normalization(self) -> dict[str, np.ndarray]:
    """Stats keyed like the model's buffers (`history_mean`, ...)."""
    out = {}
    for g in _GROUPS:
      out[f"{g}_mean"] = self.stats[g].mean
      out[f"{g}_std"] = self.stats[g].std
    return out

  def select_clips(self, names: Iterable[str]) -> PredictorDataset:
    """The windows of the named clips (metadata and statistics unchanged)."""
    names = list(names)
    unknown = sorted(set(names) - set(self.clip_names))
    if unknown:
      raise ValueError(f"{self.source}: unknown clips {unknown}")
    ids = [self.clip_names.index(n) for n in names]
    keep = np.isin(self.clip_index, ids)
    return replace(
      self,
      history=self.history[keep],
      command=self.command[keep],
      target=self.target[keep],
      clip_index=self.clip_index[keep],
    )


def default_val_clips(clip_names: Iterable[str]) -> tuple[str, ...]:
  """Hold out the last clip in sorted order; none if there is only one clip."""
  names = sorted(set(clip_names))
  return (names[-1],) if len(names) > 1 else ()


def split_by_clip(
  ds: PredictorDataset, val_clips: Iterable[str]
) -> tuple[PredictorDataset, PredictorDataset | None]:
  """(train, val) with every clip wholly on one side, so windows never leak.

  Both sides carry the statistics of the training windows alone: the file's
  cover every clip in it, and the held-out clips must not reach the model's
  normalisation (nor the mean pose it is compared with).
  """
  val = tuple(val_clips)
  unknown = sorted(set(val) - set(ds.clip_names))
  if unknown:
    raise ValueError(
      f"{ds.source}: no validation clip named {unknown}; clips: {list(ds.present_clips)}"
    )
  train = tuple(n for n in ds.present_clips if n not in val)
  if not train:
    raise ValueError(f"{ds.source}: no training clips left after holding out {val}")
  train_ds = ds.select_clips(train)
  stats = {g: _window_stats(getattr(train_ds, g)) for g in _GROUPS}
  train_ds = replace(train_ds, stats=stats)
  return train_ds, (replace(ds.select_clips(val), stats=stats) if val else None)


def _window_stats(windows: np.ndarray) -> Stats:
  """Per-channel mean and std over all windows and steps, as `data build` does."""
  flat = windows.reshape(-1, windows.shape[-1]).astype(np.float64)
  std = np.maximum(flat.std(0, ddof=1), STD_FLOOR)
  return Stats(flat.mean(0).astype(np.float32), std.astype(np.float32))


def load_dataset(
  source: str | Path | Mapping[str, Any] | PredictorDataset,
) -> PredictorDataset:
  """Load and check a predictor dataset from an .npz path or a dict of arrays."""
  if isinstance(source, PredictorDataset):
    return source
  if isinstance(source, Mapping):
    return _from_arrays(source, "<in-memory dataset>")
  path = Path(source)
  if path.is_dir():
    raise ValueError(f"{path} is a directory; expected the predictor dataset .npz")
  try:
    with np.load(path, allow_pickle=False) as npz:
      arrays = {k: npz[k] for k in npz.files}
  except (OSError, ValueError, EOFError) as e:
    raise ValueError(f"{path}: not a readable .npz file ({e})") from e
  return _from_arrays(arrays, str(path))


def _from_arrays(a: Mapping[str, Any], source: str) -> PredictorDataset:
  missing = [k for k in _REQUIRED if k not in a]
  if missing:
    raise ValueError(f"{source}: missing keys {missing}")

  def fail(msg: str) -> NoReturn:
    raise ValueError(f"{source}: {msg}")

  history = np.asarray(a["history"], dtype=np.float32)
  command = np.asarray(a["command"], dtype=np.float32)
  target = np.asarray(a["target"], dtype=np.float32)
  clip_index = np.asarray(a["clip_index"], dtype=np.int64)
  clip_names = tuple(str(n) for n in np.asarray(a["clip_names"]).reshape(-1))
  history_len = int(np.asarray(a["history_len"]))
  horizon = int(np.asarray(a["horizon"]))
  n = history.shape[0] if history.ndim == 3 else -1
  if history.ndim != 3 or history.shape[1] != history_len:
    fail(f"history must be (N, {history_len}, C), got {history.shape}")
  if command.ndim != 2 or command.shape[0] != n:
    fail(f"command must be ({n}, C), got {command.shape}")
  if target.ndim != 3 or target.shape[:2] != (n, horizon):
    fail(f"target must be ({n}, {horizon}, C), got {target.shape}")
  if clip_index.shape != (n,):
    fail(f"clip_index must be ({n},), got {clip_index.shape}")
  if n and (clip_index.min() < 0 or clip_index.max() >= len(clip_names)):
    fail(f"clip_index out of range for {len(clip_names)} clips")
  if history.shape[2] <= VELOCITY_DIM:
    fail(f"history needs more than {VELOCITY_DIM} channels, got {history.shape[2]}")

  dims = {
    "history": history.shape[2],
    "command": command.shape[1],
    "target": target.shape[2],
  }
  names, mirrors, stats = {}, {}, {}
  for g in _GROUPS:
    names[g] = tuple(str(s) for s in np.asarray(a[f"{g}_names"]).reshape(-1))
    if len(names[g]) != dims[g]:
      fail(f"{g}_names has {len(names[g])} entries for {dims[g]} channels")
    mirrors[g] = _mirror(a, g, dims[g], fail)
    mean = np.asarray(a[f"{g}_mean"], dtype=np.float32).reshape(-1)
    std = np.asarray(a[f"{g}_std"], dtype=np.float32).reshape(-1)
    if mean.shape != (dims[g],) or std.shape != (dims[g],):
      fail(f"{g}_mean/std must have {dims[g]} entries")
    stats[g] = Stats(mean, np.maximum(std, STD_FLOOR))
  if names["target"][-len(GAIT_NAMES) :] != GAIT_NAMES:
    fail(f"target_names must end with {list(GAIT_NAMES)}")
  for key, arr in (("history", history), ("command", command), ("target", target)):
    if not np.isfinite(arr).all():
      fail(f"{key} contains non-finite values")

  return PredictorDataset(
    history=history,
    command=command,
    target=target,
    clip_index=clip_index,
    clip_names=clip_names,
    history_names=names["history"],
    command_names=names["command"],
    target_names=names["target"],
    mirrors=mirrors,
    stats=stats,
    fps=float(np.asarray(a["fps"])),
    history_len=history_len,
    horizon=horizon,
    feature_version=str(np.asarray(a["feature_version"])),
    robot=str(np.asarray(a["robot"])),
    source=source,
    upper_highpass_s=(
      float(np.asarray(a["upper_highpass_s"])) if "upper_highpass_s" in a else None
    ),
  )


def _mirror(
  a: Mapping[str, Any], group: str, dim: int, fail: Callable[[str], NoReturn]
) -> MirrorTable:
  perm = np.asarray(a[f"{group}_mirror_perm"], dtype=np.int64).reshape(-1)
  sign = np.asarray(a[f"{group}_mirror_sign"], dtype=np.float32).reshape(-1)
  if perm.shape != (dim,) or sign.shape != (dim,):
    fail(f"{group} mirror tables must have {dim} entries")
  if (
    sorted(perm.tolist()) != list(range(dim))
    or not (perm[perm] == np.arange(dim)).all()
  ):
    fail(f"{group}_mirror_perm is not an involutive permutation")
  if not np.isin(sign, (-1.0, 1.0)).all() or not (sign[perm] == sign).all():
    fail(f"{group}_mirror_sign must be +-1 and equal on mirror pairs")
  return MirrorTable(perm, sign)
