"""Load an exported predictor and refuse files that do not fit the caller.

A predictor trained on other joints, another history length or another control
rate would silently produce nonsense rewards, so every mismatch is an error
that names the file and the difference.
"""

from __future__ import annotations

import json
import zipfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import Tensor

from mjlab_psm.constants import PredictorFormat
from mjlab_psm.notices import torchscript_notices_hidden
from mjlab_psm.predictor.dataset import MirrorTable
from mjlab_psm.predictor.export import (
  FORMAT_VERSION,
  METADATA_FILE,
  STATE_DICT_FORMAT,
)
from mjlab_psm.predictor.model import (
  MotionPredictor,
  PredictorConfig,
  with_default_buffers,
)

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
  """A predictor module (scripted, or eager from a state-dict file or during
  training) plus its metadata."""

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
  """Load an exported predictor (TorchScript or state dict, told apart by the
  file's contents); raise `PredictorFileError` on any mismatch."""
  path = Path(path)

  def fail(msg: str) -> PredictorFileError:
    return PredictorFileError(f"{path}: {msg}")

  if not path.is_file():
    raise fail("no such file")
  module: torch.nn.Module | None = None
  state: dict[str, Tensor] = {}
  if file_format(path) == "torchscript":
    module, payload = _read_torchscript(path, fail)
  else:
    state, payload = _read_state_dict(path, fail)
  if not payload:
    raise fail(f"no {METADATA_FILE} inside; was it written by export_predictor?")
  try:
    meta = json.loads(payload)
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

  if module is None:
    module = _rebuild(meta, state, fail)
  device = torch.device(device)
  loaded = LoadedPredictor(module.to(device).eval(), meta, device, path)
  _smoke_test(loaded, fail)
  return loaded


def file_format(path: str | Path) -> PredictorFormat:
  """The format of an exported predictor file, from its entries: both formats
  are torch's zip archives, and only TorchScript's holds code."""
  path = Path(path)
  try:
    with zipfile.ZipFile(path) as archive:
      names = archive.namelist()
  except (zipfile.BadZipFile, OSError) as e:
    raise PredictorFileError(
      f"{path}: not a readable predictor file, neither TorchScript nor a state "
      f"dict (corrupt or truncated?): {e}"
    ) from e
  entries = {name.partition("/")[2].partition("/")[0] for name in names}
  if "code" in entries:
    return "torchscript"
  if "data.pkl" in entries:
    return "state_dict"
  raise PredictorFileError(
    f"{path}: a zip archive but not a predictor file: neither TorchScript nor a "
    "torch.save state dict (export_predictor writes either)"
  )


Fail = Callable[[str], PredictorFileError]


def _read_torchscript(path: Path, fail: Fail) -> tuple[torch.nn.Module, str]:
  """The scripted module and its metadata JSON."""
  extra = {METADATA_FILE: ""}
  try:
    with torchscript_notices_hidden():
      module = torch.jit.load(str(path), map_location="cpu", _extra_files=extra)
  except Exception as e:  # torch raises RuntimeError, ValueError, zip errors...
    raise fail(f"not a readable TorchScript file (corrupt or truncated?): {e}") from e
  return module, extra[METADATA_FILE]


def _read_state_dict(path: Path, fail: Fail) -> tuple[dict[str, Tensor], str]:
  """The weights and metadata JSON of a state-dict file (tensors, strings
  and dicts only: loaded with `weights_only`)."""
  try:
    saved = torch.load(path, map_location="cpu", weights_only=True)
  except Exception as e:  # torch raises RuntimeError, pickle and zip errors...
    raise fail(f"not a readable state-dict file (corrupt or truncated?): {e}") from e
  if not isinstance(saved, dict) or saved.get("format") != STATE_DICT_FORMAT:
    raise fail(
      "a torch.save file but not an exported predictor: export_predictor writes "
      f"TorchScript or a state dict marked {STATE_DICT_FORMAT!r}"
    )
  return saved.get("state_dict", {}), saved.get(METADATA_FILE, "")


def _rebuild(
  meta: dict[str, Any], state: dict[str, Tensor], fail: Fail
) -> MotionPredictor:
  """The eager `MotionPredictor` a state-dict file describes."""
  cfg = meta.get("model_config")
  if not isinstance(cfg, dict):
    raise fail("metadata lacks the model_config a state-dict file is rebuilt from")
  fields = dict(cfg)
  if "mlp_hidden" in fields:  # a tuple, which JSON keeps as a list
    fields["mlp_hidden"] = tuple(fields["mlp_hidden"])
  try:
    model = MotionPredictor(PredictorConfig(**fields))
    model.load_state_dict(with_default_buffers(model, state))
  except (TypeError, ValueError, RuntimeError) as e:
    raise fail(f"its weights do not fit its model_config: {e}") from e
  return model.requires_grad_(False)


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


def eager_model(p: LoadedPredictor) -> MotionPredictor:
  """An eager copy of a loaded predictor's network (TorchScript or not), with
  its buffers, to change and export again."""
  cfg = dict(p.metadata["model_config"])
  if "mlp_hidden" in cfg:
    cfg["mlp_hidden"] = tuple(cfg["mlp_hidden"])
  model = MotionPredictor(PredictorConfig(**cfg))
  state = {k: v.detach().cpu() for k, v in p.module.state_dict().items()}
  model.load_state_dict(with_default_buffers(model, state))
  return model
