"""The posture head: fitted on sources whose arm posture follows their legs'
(`predictor/posture.py`), carried by both file formats, absent from old files."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from mjlab_psm.predictor import (
  MotionPredictor,
  PredictorConfig,
  export_predictor,
  load_dataset,
  load_predictor,
  predictor_metadata,
)
from mjlab_psm.predictor.evaluate import predict_windows
from mjlab_psm.predictor.loading import eager_model
from mjlab_psm.predictor.posture import fit_posture
from mjlab_psm.testing import make_synthetic_dataset

NU = 17
LEG = 2
"""The history channel whose level sets a source's posture here."""


@pytest.fixture(scope="module")
def sources():
  """Three sources of unequal size; each clip's legs sit at their own level,
  and its arms at a posture that is a linear function of that level."""
  arrays = make_synthetic_dataset(num_clips=6, seconds_per_clip=6.0, seed=5)
  clip, hist, target = arrays["clip_index"], arrays["history"], arrays["target"]
  rng = np.random.default_rng(0)
  gain = rng.normal(0.0, 0.3, NU)
  for c in range(6):
    rows = clip == c
    level = 0.4 * (c - 2.5)
    hist[rows, :, LEG] += level
    target[rows, :, :NU] += gain * level
  arrays["clip_sources"] = np.array(["a", "a", "a", "a", "b", "c"])
  return load_dataset(arrays), gain


CFG = PredictorConfig(gru_hidden=8, mlp_hidden=(16,))


def _model(ds) -> MotionPredictor:
  torch.manual_seed(0)
  return MotionPredictor(CFG, ds.normalization()).eval()


def _posture_error(model: MotionPredictor, ds) -> float:
  """RMSE of the forecast's window-mean upper body to the target's."""
  with torch.no_grad():
    pred = model(torch.as_tensor(ds.history), torch.as_tensor(ds.command)).numpy()
  err = pred[..., :NU].mean(1) - ds.target[..., :NU].mean(1)
  return float(np.sqrt(np.mean(err**2)))


def test_the_head_forecasts_each_sources_posture(sources):
  ds, _ = sources
  model = _model(ds)
  before = _posture_error(model, ds)
  summary = fit_posture(model, ds, ridge=1e-3, source_balance=1.0)
  assert _posture_error(model, ds) < 0.5 * before
  assert summary["sources"] == {s: {"windows": n} for s, n in _counts(ds).items()}
  assert not model.posture_weight[:, NU:].any()
  # A large ridge leaves the balanced mean pose: sources weigh alike.
  fit_posture(model, ds, ridge=1e6, source_balance=1.0)
  with torch.no_grad():
    out = model(torch.as_tensor(ds.history), torch.as_tensor(ds.command)).numpy()
  shift = out[..., :NU].mean((0, 1)) - model.target_mean.numpy()[:NU]
  src = ds.window_sources
  balanced = np.mean(
    [ds.target[src == s][..., :NU].mean((0, 1)) for s in ("a", "b", "c")], axis=0
  )
  expected = balanced - model.target_mean.numpy()[:NU]
  np.testing.assert_allclose(shift, expected, atol=0.05)


def test_the_head_travels_in_both_formats_and_old_files_load(sources, tmp_path):
  ds, _ = sources
  model = _model(ds)
  meta = predictor_metadata(ds, CFG)
  old = export_predictor(model, tmp_path / "old.pt", meta, "state_dict")
  saved = torch.load(old, weights_only=True)
  for key in ("posture_weight", "posture_bias"):
    del saved["state_dict"][key]  # as a file from before the head existed
  torch.save(saved, old)
  plain = predict_windows(load_predictor(old), ds.history, ds.command, 512)
  fit_posture(model, ds)
  outputs = []
  for fmt in ("torchscript", "state_dict"):
    path = export_predictor(model, tmp_path / f"{fmt}.pt", meta, fmt)
    loaded = load_predictor(path)
    outputs.append(predict_windows(loaded, ds.history, ds.command, 512))
    again = eager_model(loaded)
    assert torch.equal(again.posture_weight, model.posture_weight)
  np.testing.assert_allclose(outputs[0], outputs[1], atol=1e-5)
  assert np.abs(outputs[0] - plain).max() > 1e-3


def test_swing_only_windows_are_refused(sources):
  ds, _ = sources
  from dataclasses import replace

  with pytest.raises(ValueError, match="swing-only"):
    fit_posture(_model(ds), replace(ds, upper_highpass_s=1.0))
  with pytest.raises(ValueError, match="positive"):
    fit_posture(_model(ds), ds, ridge=0.0)


def _counts(ds) -> dict[str, int]:
  src = ds.window_sources
  return {s: int((src == s).sum()) for s in sorted(set(src))}
