"""Load an exported predictor and refuse files that do not fit the caller.

A predictor trained on other joints, another history length or another control
rate would silently produce nonsense rewards, so every mismatch is an error
that names the file and the difference.
"""

from __future__ import annotations

import json
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import Tensor

from mjlab_psm.predictor.dataset import MirrorTable
from mjlab_psm.predictor.export import FORMAT_VERSION, METADATA_FILE

REQUIRED_METADATA = (
  "format_version",
  "code_version",
  "robot",
  "feature_version",
  "fps",
  "history_len",
  "horizon",
  "history_names",
  "command_names",
  "target_names",
  "normalization",
  "mirror",
)


class PredictorFileError(ValueError):
  """An exported predictor file is unreadable or does not match expectations."""


@dataclass(frozen=True, eq=False)
class LoadedPredictor:
  """A predictor module (scripted, or eager during training) plus its metadata."""

  module: torch.nn.Module
  metadata: dict[str, Any]
  device: torch.device
  path: Path | None = None

  @property
  def history_names(self) -> tuple[str, ...]:
    return tuple(self.metadata["history_names"])

  @property
  def command_names(self) -> tuple[str, ...]:
    return tuple(self.metadata["command_names"])

  @property
  def target_names(self) -> tuple[str, ...]:
    return tuple(self.metadata["target_names"])

  @property
  def history_len(self) -> int:
    return int(self.metadata["history_len"])

  @property
  def horizon(self) -> int:
    return int(self.metadata["horizon"])

  @property
  def fps(self) -> float:
    return float(self.metadata["fps"])

  @property
  def calibration(self) -> dict[str, Any] | None:
    """Shrinkage toward the training mean the module applies (None: none)."""
    return self.metadata.get("calibration")

  def normalization(self, name: str) -> np.ndarray:
    """A stat such as "target_mean", as float32."""
    return np.asarray(self.metadata["normalization"][name], dtype=np.float32)

  def mirror(self, group: str) -> MirrorTable:
    """Mirror table of "history", "command" or "target"."""
    table = self.metadata["mirror"][group]
    return MirrorTable(
      np.asarray(table["perm"], dtype=np.int64),
      np.asarray(table["sign"], dtype=np.float32),
    )

  def __call__(self, history: Tensor, command: Tensor) -> Tensor:
    """Raw history (B, T, C) and command (B, C') -> raw targets (B, horizon, D)."""
    with torch.no_grad():
      return self.module(history.to(self.device), command.to(self.device))


def load_predictor(
  path: str | Path,
  *,
  expected_history_names: Sequence[str] | None = None,
  expected_target_names: Sequence[str] | None = None,
  expected_command_names: Sequence[str] | None = None,
  history_len: int | None = None,
  horizon: int | None = None,
  fps: float | None = None,
  device: str | torch.device = "cpu",
) -> LoadedPredictor:
  """Load an exported predictor; raise `PredictorFileError` on any mismatch."""
  path = Path(path)

  def fail(msg: str) -> PredictorFileError:
    return PredictorFileError(f"{path}: {msg}")

  if not path.is_file():
    raise fail("no such file")
  extra = {METADATA_FILE: ""}
  try:
    with warnings.catch_warnings():
      warnings.simplefilter("ignore", DeprecationWarning)
      module = torch.jit.load(str(path), map_location="cpu", _extra_files=extra)
  except Exception as e:  # torch raises RuntimeError, ValueError, zip errors...
    raise fail(f"not a readable TorchScript file (corrupt or truncated?): {e}") from e
  if not extra[METADATA_FILE]:
    raise fail(f"no {METADATA_FILE} inside; was it written by export_predictor?")
  try:
    meta = json.loads(extra[METADATA_FILE])
  except (json.JSONDecodeError, UnicodeDecodeError) as e:
    raise fail(f"{METADATA_FILE} is not valid JSON: {e}") from e
  if not isinstance(meta, dict):
    raise fail(f"{METADATA_FILE} must hold a JSON object")
  missing = [k for k in REQUIRED_METADATA if k not in meta]
  if missing:
    raise fail(f"metadata lacks {missing}")
  if meta["format_version"] != FORMAT_VERSION:
    raise fail(
      f"format_version {meta['format_version']} is not the supported {FORMAT_VERSION}"
    )

  for label, expected, key in (
    ("history", expected_history_names, "history_names"),
    ("target", expected_target_names, "target_names"),
    ("command", expected_command_names, "command_names"),
  ):
    if expected is not None:
      _check_names(label, list(expected), list(meta[key]), fail)
  for key, expected in (("history_len", history_len), ("horizon", horizon)):
    if expected is not None and int(meta[key]) != int(expected):
      raise fail(f"{key} is {meta[key]}, expected {expected}")
  if fps is not None and not np.isclose(float(meta["fps"]), float(fps)):
    raise fail(f"fps is {meta['fps']}, expected {fps}")

  device = torch.device(device)
  loaded = LoadedPredictor(module.to(device).eval(), meta, device, path)
  _smoke_test(loaded, fail)
  return loaded


def _check_names(label: str, expected: list[str], found: list[str], fail: Any) -> None:
  if expected == found:
    return
  missing = [n for n in expected if n not in found]
  extra = [n for n in found if n not in expected]
  if missing or extra:
    raise fail(f"{label} joints differ: missing {missing}, unexpected {extra}")
  raise fail(f"{label} joints are in another order: file has {found}")


def _smoke_test(p: LoadedPredictor, fail: Any) -> None:
  """One forward pass, so inconsistent metadata fails at load, not in training."""
  history = torch.zeros(1, p.history_len, len(p.history_names))
  command = torch.zeros(1, len(p.command_names))
  try:
    out = p(history, command)
  except Exception as e:  # the scripted graph raises torch.jit.Error
    raise fail(f"module does not accept inputs shaped by its metadata: {e}") from e
  expected = (1, p.horizon, len(p.target_names))
  if tuple(out.shape) != expected:
    raise fail(f"module returns {tuple(out.shape)}, metadata implies {expected}")
