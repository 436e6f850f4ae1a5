"""Reading the predictor's window dataset (.npz), with its checks.

The .npz is produced by `features.dataset`; this file is the single place that
knows its layout, so a malformed file fails here with a clear message instead
of as a shape error deep inside training. Files from before sources and
masks existed load as one unnamed source that measured every channel.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from mjlab_psm.constants import GAIT_NAMES, STD_FLOOR
from mjlab_psm.predictor.dataset import (
  GROUPS,
  VELOCITY_DIM,
  MirrorTable,
  PredictorDataset,
  Stats,
)

REQUIRED = (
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
  for g in GROUPS
  for suffix in ("names", "mirror_perm", "mirror_sign", "mean", "std")
)
"""Keys every dataset file holds."""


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
  missing = [k for k in REQUIRED if k not in a]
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
  for g in GROUPS:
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
