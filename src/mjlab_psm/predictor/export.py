"""Export a trained predictor as one self-describing file.

The default format is TorchScript: scripted, in eval mode and without
gradients, but deliberately not `torch.jit.freeze`d: freezing inlines the
weights as graph constants, which `.to(device)` cannot move, and consumers load
the file on CPU and GPU alike. The metadata travels inside the file
(`_extra_files`) so the RL side can check joint order, rates and history length
before using it.

The "state_dict" format does without TorchScript, for a torch that drops it: a
`torch.save` archive of the weights and the same metadata, which
`load_predictor` rebuilds into a `MotionPredictor` from the metadata's
`model_config` (it needs this package to load, TorchScript does not).
"""

from __future__ import annotations

import copy
import json
from collections.abc import Mapping
from dataclasses import asdict
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, get_args

import torch

from mjlab_psm import __version__
from mjlab_psm.constants import PredictorFormat
from mjlab_psm.notices import torchscript_notices_hidden
from mjlab_psm.predictor.dataset import PredictorDataset
from mjlab_psm.predictor.model import MotionPredictor, PredictorConfig

FORMAT_VERSION = 1
METADATA_FILE = "metadata.json"
STATE_DICT_FORMAT = "mjlab-psm predictor state dict"
"""The "format" entry of a state-dict file: it tells it from other torch.save files."""


def predictor_metadata(
  ds: PredictorDataset,
  model_cfg: PredictorConfig,
  *,
  training: Mapping[str, Any] | None = None,
  calibration: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
  """Everything a consumer needs to feed the predictor and read its output.

  `calibration` (from `calibration.calibration_summary`) records the shrinkage
  the module's `output_scale` applies; None means the scale is all ones.
  """
  meta: dict[str, Any] = {
    "format_version": FORMAT_VERSION,
    "code_version": __version__,
    "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
    "robot": ds.robot,
    "feature_version": ds.feature_version,
    "fps": ds.fps,
    "history_len": ds.history_len,
    "horizon": ds.horizon,
    "history_names": list(ds.history_names),
    "command_names": list(ds.command_names),
    "target_names": list(ds.target_names),
    "normalization": {k: v.tolist() for k, v in ds.normalization().items()},
    "mirror": {g: t.to_json() for g, t in ds.mirrors.items()},
    "model_config": asdict(model_cfg),
    "upper_highpass_s": ds.upper_highpass_s,
  }
  if training is not None:
    meta["training"] = dict(training)
  if calibration is not None:
    meta["calibration"] = dict(calibration)
  return meta


def export_predictor(
  model: MotionPredictor,
  path: str | Path,
  metadata: Mapping[str, Any],
  file_format: PredictorFormat = "torchscript",
) -> Path:
  """Write `model` with `metadata` to `path` (atomically): scripted, or as a
  state dict that loads without TorchScript."""
  if file_format not in get_args(PredictorFormat):
    raise ValueError(f"unknown predictor file format {file_format!r}")
  path = Path(path)
  module = copy.deepcopy(model).cpu().eval().requires_grad_(False)
  payload = json.dumps(metadata, indent=1, sort_keys=True, allow_nan=False)
  tmp = path.with_name(path.name + ".tmp")
  path.parent.mkdir(parents=True, exist_ok=True)
  if file_format == "state_dict":
    state = module.state_dict()
    saved = {"format": STATE_DICT_FORMAT, METADATA_FILE: payload, "state_dict": state}
    torch.save(saved, tmp)
  else:
    # TorchScript is the default format by choice; torch flags it as deprecated.
    with torchscript_notices_hidden():
      scripted = torch.jit.script(module)
      _check_same(module, scripted)
      torch.jit.save(scripted, str(tmp), _extra_files={METADATA_FILE: payload})
  tmp.replace(path)
  return path


def _check_same(eager: MotionPredictor, scripted: torch.nn.Module) -> None:
  """Refuse to write a file whose scripted graph disagrees with the eager model."""
  gen = torch.Generator().manual_seed(0)
  history = torch.randn(3, eager.history_len, eager.history_dim, generator=gen)
  command = torch.randn(3, eager.command_dim, generator=gen)
  with torch.no_grad():
    a, b = eager(history, command), scripted(history, command)
  if not torch.allclose(a, b, atol=1e-5, rtol=1e-5):
    raise RuntimeError("scripted predictor disagrees with the eager model")
