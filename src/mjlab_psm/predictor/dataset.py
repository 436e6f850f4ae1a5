"""Loader and checks for the predictor's window dataset (.npz).

The .npz is produced by another module; this file is the single place that
knows its layout, so a malformed file fails here with a clear message instead
of as a shape error deep inside training. Files from before sources and
masks existed load as one unnamed source that measured every channel.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from mjlab_psm.constants import GAIT_NAMES, STD_FLOOR

VELOCITY_DIM = 3
"""Trailing history channels (root vx, vy, wz) that bypass the GRU."""

UNNAMED_SOURCE = "unnamed"
"""The source of clips in a file that names none."""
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
  stats = {g: _window_stats(getattr(train_ds, g)) for g in _GROUPS}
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
  first = parts[0]
  if first.upper_highpass_s is not None:
    if any(ds.highpass_centre is None for ds in parts):
      raise ValueError("swing-only targets without upper_highpass_centre: rebuild them")
    parts = _common_centre(parts)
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
  stats = {g: _window_stats(getattr(merged, g)) for g in _GROUPS}
  stats["target"] = _window_stats(merged.target, merged.window_mask())
  return replace(merged, stats=stats)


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

  clip_sources = ()
  if "clip_sources" in a:
    clip_sources = tuple(str(n) for n in np.asarray(a["clip_sources"]).reshape(-1))
    if len(clip_sources) != len(clip_names):
      fail(f"clip_sources has {len(clip_sources)} entries for {len(clip_names)} clips")
  target_mask = None
  if "target_mask" in a:
    target_mask = np.asarray(a["target_mask"], dtype=bool)
    if target_mask.shape != (len(clip_names), dims["target"]):
      fail(
        f"target_mask must be ({len(clip_names)}, {dims['target']}), got {target_mask.shape}"
      )
    if target_mask.all():
      target_mask = None
  licences, evaluation_only = {}, ()
  if "source_names" in a:
    names_s = [str(n) for n in np.asarray(a["source_names"]).reshape(-1)]
    lic = np.asarray(a.get("source_licences", [""] * len(names_s))).reshape(-1)
    ok = np.asarray(a.get("source_trainable", [True] * len(names_s))).reshape(-1)
    if len(lic) != len(names_s) or len(ok) != len(names_s):
      fail("source_names, source_licences and source_trainable differ in length")
    licences = {n: str(x) for n, x in zip(names_s, lic, strict=True)}
    evaluation_only = tuple(n for n, t in zip(names_s, ok, strict=True) if not t)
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
    clip_sources=clip_sources,
    target_mask=target_mask,
    highpass_centre=(
      np.asarray(a["upper_highpass_centre"], dtype=np.float64)
      if "upper_highpass_centre" in a
      else None
    ),
    source_licences=licences,
    evaluation_only=evaluation_only,
  )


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
