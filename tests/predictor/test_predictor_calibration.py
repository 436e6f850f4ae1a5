from __future__ import annotations

import warnings

import numpy as np
import pytest
import torch

from mjlab_psm.predictor import (
  MotionPredictor,
  PredictorConfig,
  export_predictor,
  load_predictor,
  predictor_metadata,
  split_by_clip,
  train,
)
from mjlab_psm.predictor.calibration import fit_calibration, shrinkage_factors


def test_factors_are_the_clipped_closed_form():
  rng = np.random.default_rng(0)
  mean = rng.normal(size=4)
  pred = mean + rng.normal(size=(500, 3, 4))
  noise = 0.1 * rng.normal(size=pred.shape)
  target = mean + np.array([0.3, 1.7, -0.5, 0.8]) * (pred - mean) + noise
  a = shrinkage_factors(pred, target, mean)
  d, e = (pred - mean).reshape(-1, 4), (target - mean).reshape(-1, 4)
  closed = (d * e).sum(0) / (d * d).sum(0)
  np.testing.assert_allclose(a, np.clip(closed, 0, 1))
  np.testing.assert_allclose(a, [0.3, 1.0, 0.0, 0.8], atol=0.02)


def test_factors_are_shared_by_mirror_pairs():
  rng = np.random.default_rng(1)
  mean = np.zeros(3)
  pred = rng.normal(size=(400, 3))
  target = np.array([0.2, 0.6, 0.5]) * pred
  perm = np.array([1, 0, 2])  # channels 0 and 1 mirror each other
  a = shrinkage_factors(pred, target, mean, perm)
  pooled = (pred[:, :2] * target[:, :2]).sum() / (pred[:, :2] ** 2).sum()
  np.testing.assert_allclose(a, [pooled, pooled, 0.5])


def test_constant_forecast_keeps_factor_one():
  mean = np.array([1.0, 2.0])
  pred = np.broadcast_to(mean, (10, 2))
  assert shrinkage_factors(pred, pred + 1.0, mean).tolist() == [1.0, 1.0]


def _model(dataset) -> MotionPredictor:
  torch.manual_seed(0)
  return MotionPredictor(PredictorConfig(), dataset.normalization())


def test_output_scale_shrinks_toward_target_mean(dataset, tmp_path):
  model = _model(dataset)
  history = torch.from_numpy(dataset.history[:8])
  command = torch.from_numpy(dataset.command[:8])
  with torch.no_grad():
    raw = model(history, command)
    model.set_output_scale(torch.ones(model.target_dim))
    torch.testing.assert_close(model(history, command), raw)
    scale = torch.linspace(0.0, 1.0, model.target_dim)
    model.set_output_scale(scale)
    expected = model.target_mean + scale * (raw - model.target_mean)
    torch.testing.assert_close(model(history, command), expected)
  path = export_predictor(
    model, tmp_path / "p.pt", predictor_metadata(dataset, PredictorConfig())
  )
  with warnings.catch_warnings():  # plain torch.jit.load, as consumers call it
    warnings.simplefilter("ignore", DeprecationWarning)
    scripted = torch.jit.load(str(path))
  torch.testing.assert_close(scripted(history, command), expected)
  torch.testing.assert_close(scripted.output_scale, scale)


def test_output_scale_shape_is_checked(dataset):
  with pytest.raises(ValueError, match="output_scale"):
    _model(dataset).set_output_scale(torch.ones(3))


def test_training_calibrates_on_the_held_out_clip(runs, dataset):
  result = runs["plain"]
  loaded = load_predictor(result.predictor_path)
  cal = loaded.calibration
  assert cal["clips"] == ["clip_02"] and cal["toward"] == "target_mean"
  scale = np.array(cal["output_scale"], dtype=np.float32)
  assert scale.shape == (len(dataset.target_names),)
  np.testing.assert_allclose(loaded.module.output_scale.numpy(), scale)
  assert ((scale >= 0) & (scale <= 1)).all() and (scale < 1).any()
  # Least squares on these clips, with a = 1 allowed: never worse there.
  before = cal["uncalibrated_metrics"]["upper_body_rmse"]["predictor"]
  assert result.metrics["upper_body_rmse"]["predictor"] <= before + 1e-9
  # Refitting the uncalibrated network on the held-out clip gives the same factors.
  with torch.no_grad():
    loaded.module.output_scale.fill_(1.0)
  val = split_by_clip(dataset, ["clip_02"])[1]
  np.testing.assert_allclose(fit_calibration(loaded, val), scale, atol=1e-5)
  card = result.model_card_path.read_text()
  assert "fitted by least squares on clip_02" in card
  assert "centred history False" in card


def test_calibration_off_leaves_the_network_output(dataset, tmp_path, short_cfg):
  result = train(dataset, tmp_path, short_cfg(calibrate=False), progress=False)
  loaded = load_predictor(result.predictor_path)
  assert loaded.calibration is None
  assert torch.equal(loaded.module.output_scale, torch.ones(len(dataset.target_names)))
  assert "none: the forecast is the network's output" in (
    result.model_card_path.read_text()
  )


def test_resume_accepts_checkpoint_without_output_scale(dataset, tmp_path, short_cfg):
  half = train(dataset, tmp_path / "half", short_cfg(updates=10), progress=False)
  state = torch.load(half.checkpoint_path, weights_only=True)
  del state["model"]["output_scale"]
  old = tmp_path / "old.pt"
  torch.save(state, old)
  resumed = train(
    dataset, tmp_path / "resumed", short_cfg(), resume=old, progress=False
  )
  assert resumed.step == 20
