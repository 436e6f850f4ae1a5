"""The predictor's window dataset in memory: its arrays, sources and statistics,
split by clip and joined across sources (`dataset_file` reads it from .npz)."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from mjlab_psm.constants import GAIT_NAMES, STD_FLOOR

VELOCITY_DIM = 3
"""Trailing history channels (root vx, vy, wz) that bypass the GRU."""

UNNAMED_SOURCE = "unnamed"
"""The source of clips in a file that names none."""
GROUPS = ("history", "command", "target")
"""The three arrays of a window: model input, command cues, forecast target."""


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
  highpass_centre: np.ndarray | None = None
  """The mean pose swing-only targets are centred on: the mean raw upper-body
  angle over the windows built (None for raw targets and older files)."""
  clip_sources: tuple[str, ...] = ()
  """Each clip's source (`UNNAMED_SOURCE` for all where the file names none)."""
  target_mask: np.ndarray | None = None
  """(clips, target channels) bool: what each clip's source measured; None:
  everything. Unmeasured channels hold the channel's mean."""
  source_licences: Mapping[str, str] = field(default_factory=dict)
  """Licence of each source, where its `source.json` states one."""
  evaluation_only: tuple[str, ...] = ()
  """Sources never to train on (`source.json`: "train": false)."""

  def __post_init__(self) -> None:
    if not self.clip_sources:
      object.__setattr__(self, "clip_sources", (UNNAMED_SOURCE,) * len(self.clip_names))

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

  def clip_sources_of(self, names: Iterable[str]) -> tuple[str, ...]:
    """The source of each named clip."""
    return tuple(self.clip_sources[self.clip_names.index(n)] for n in names)

  @property
  def window_sources(self) -> np.ndarray:
    """(N,) the source of each window."""
    return np.asarray(self.clip_sources, dtype=object)[self.clip_index]

  @property
  def present_sources(self) -> tuple[str, ...]:
    """Names of the sources that own at least one window, sorted."""
    return tuple(sorted({self.clip_sources[i] for i in np.unique(self.clip_index)}))

  def window_mask(self) -> np.ndarray | None:
    """(N, target channels) bool: the measured target channels of each window."""
    return None if self.target_mask is None else self.target_mask[self.clip_index]

  def normalization(self) -> dict[str, np.ndarray]:
    """Stats keyed like the model's buffers (`history_mean`, ...)."""
    out = {}
    for g in GROUPS:
      out[f"{g}_mean"] = self.stats[g].mean
      out[f"{g}_std"] = self.stats[g].std
    return out

  def select_clips(self, names: Iterable[str]) -> PredictorDataset:
    """The windows of the named clips (metadata and statistics unchanged)."""
    names = list(names)
    unknown = sorted(set(names) - set(self.clip_names))
    if unknown:
      raise ValueError(f"{self.source}: unknown clips {unknown}")
    return self.select_windows(
      np.isin(self.clip_index, [self.clip_names.index(n) for n in names])
    )

  def select_sources(self, names: Iterable[str]) -> PredictorDataset:
    """The windows of the named sources (metadata and statistics unchanged)."""
    names = list(names)
    unknown = sorted(set(names) - set(self.clip_sources))
    if unknown:
      raise ValueError(f"{self.source}: unknown sources {unknown}")
    return self.select_windows(np.isin(self.window_sources, names))

  def select_windows(self, keep: np.ndarray) -> PredictorDataset:
    return replace(
      self,
      history=self.history[keep],
      command=self.command[keep],
      target=self.target[keep],
      clip_index=self.clip_index[keep],
    )


def default_val_clips(
  clip_names: Iterable[str], clip_sources: Iterable[str] | None = None
) -> tuple[str, ...]:
  """Hold out the last clip in sorted order of each source that has several
  (`clip_sources`, one per name; None: all clips of one source)."""
  names = list(clip_names)
  sources = list(clip_sources) if clip_sources is not None else [""] * len(names)
  by_source: dict[str, set[str]] = {}
  for name, src in zip(names, sources, strict=True):
    by_source.setdefault(src, set()).add(name)
  return tuple(sorted(max(group) for group in by_source.values() if len(group) > 1))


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
  stats = {g: _window_stats(getattr(train_ds, g)) for g in GROUPS}
  mask = train_ds.window_mask()
  if mask is not None:
    stats["target"] = _window_stats(train_ds.target, mask)
  train_ds = replace(train_ds, stats=stats)
  return train_ds, (replace(ds.select_clips(val), stats=stats) if val else None)


def _window_stats(windows: np.ndarray, mask: np.ndarray | None = None) -> Stats:
  """Per-channel mean and std over all windows and steps, as `data build` does;
  with a (N, channels) `mask`, over the measured windows of each channel."""
  if mask is None:
    flat = windows.reshape(-1, windows.shape[-1]).astype(np.float64)
    std = np.maximum(flat.std(0, ddof=1), STD_FLOOR)
    return Stats(flat.mean(0).astype(np.float32), std.astype(np.float32))
  keep = np.broadcast_to(mask[:, None, :], windows.shape).reshape(-1, mask.shape[-1])
  flat = windows.reshape(keep.shape).astype(np.float64)
  count = keep.sum(0)
  mean = (flat * keep).sum(0) / np.maximum(count, 1)
  var = ((flat - mean) ** 2 * keep).sum(0) / np.maximum(count - 1, 1)
  std = np.maximum(np.sqrt(var), STD_FLOOR)
  return Stats(mean.astype(np.float32), std.astype(np.float32))


def concat_datasets(parts: Iterable[PredictorDataset]) -> PredictorDataset:
  """One dataset of several with the same channels, rates and targets (clip
  names distinct); statistics of all their windows, and swing-only targets
  moved onto the mean pose of all their windows: what `data build` gives for
  the union of their clips."""
  parts = list(parts)
  if parts[0].upper_highpass_s is not None:
    if any(ds.highpass_centre is None for ds in parts):
      raise ValueError("swing-only targets without upper_highpass_centre: rebuild them")
    parts = _common_centre(parts)
  first = parts[0]  # after the centring: the merged dataset keeps its centre
  for ds in parts[1:]:
    if (
      ds.history_names,
      ds.command_names,
      ds.target_names,
      ds.fps,
      ds.history_len,
      ds.horizon,
      ds.feature_version,
      ds.robot,
      ds.upper_highpass_s,
    ) != (
      first.history_names,
      first.command_names,
      first.target_names,
      first.fps,
      first.history_len,
      first.horizon,
      first.feature_version,
      first.robot,
      first.upper_highpass_s,
    ):
      raise ValueError(
        f"{ds.source}: channels, rates or targets differ from {first.source}'s"
      )
  names = [n for ds in parts for n in ds.clip_names]
  if len(set(names)) != len(names):
    raise ValueError(f"clip names repeat across {[ds.source for ds in parts]}")
  offsets = np.cumsum([0] + [len(ds.clip_names) for ds in parts[:-1]])
  width = len(first.target_names)
  masks = [
    ds.target_mask
    if ds.target_mask is not None
    else np.ones((len(ds.clip_names), width), bool)
    for ds in parts
  ]
  merged = replace(
    first,
    history=np.concatenate([ds.history for ds in parts]),
    command=np.concatenate([ds.command for ds in parts]),
    target=np.concatenate([ds.target for ds in parts]),
    clip_index=np.concatenate(
      [ds.clip_index + o for ds, o in zip(parts, offsets, strict=True)]
    ),
    clip_names=tuple(names),
    clip_sources=tuple(s for ds in parts for s in ds.clip_sources),
    target_mask=None if np.concatenate(masks).all() else np.concatenate(masks),
    source_licences={k: v for ds in parts for k, v in ds.source_licences.items()},
    evaluation_only=tuple(sorted({s for ds in parts for s in ds.evaluation_only})),
    source=" + ".join(ds.source for ds in parts),
  )
  stats = {g: _window_stats(getattr(merged, g)) for g in GROUPS}
  stats["target"] = _window_stats(merged.target, merged.window_mask())
  return replace(merged, stats=stats)


def _common_centre(parts: list[PredictorDataset]) -> list[PredictorDataset]:
  """`parts` with their swing-only targets on one centre: each part's centre
  weighted by its measured windows, channel by channel."""
  nu = parts[0].num_upper
  counts = []
  for ds in parts:
    mask = ds.window_mask()
    counts.append(np.full(nu, ds.num_windows) if mask is None else mask[:, :nu].sum(0))
  total = np.maximum(np.sum(counts, axis=0), 1)
  centre = (
    sum(c * ds.highpass_centre for c, ds in zip(counts, parts, strict=True)) / total
  )
  out = []
  for ds in parts:
    target = ds.target.astype(np.float64)
    target[..., :nu] += centre - ds.highpass_centre
    out.append(replace(ds, target=target.astype(np.float32), highpass_centre=centre))
  return out
