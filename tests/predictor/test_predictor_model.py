from __future__ import annotations

import numpy as np
import pytest
import torch

from mjlab_psm.predictor import MotionPredictor, PredictorConfig
from mjlab_psm.predictor.losses import NormalizedMirror


def _model(dataset) -> MotionPredictor:
  torch.manual_seed(0)
  return MotionPredictor(PredictorConfig(), dataset.normalization())


def _batch(dataset, n: int = 6) -> tuple[torch.Tensor, torch.Tensor]:
  return torch.from_numpy(dataset.history[:n]), torch.from_numpy(dataset.command[:n])


def test_shapes(dataset):
  model = _model(dataset)
  history, command = _batch(dataset, 5)
  assert model(history, command).shape == (5, 10, 25)
  assert model.forward_normalized(history, command).shape == (5, 10, 25)


def test_rejects_wrong_input_shapes(dataset):
  model = _model(dataset)
  history, command = _batch(dataset)
  with pytest.raises(ValueError, match="history"):
    model(history[:, :-1], command)
  with pytest.raises(ValueError, match="channels"):
    model(history[..., :-1], command)
  with pytest.raises(ValueError, match="command"):
    model(history, command[:, :-1])


def test_output_is_denormalised(dataset):
  model = _model(dataset)
  last = model.head[-1]
  with torch.no_grad():
    last.weight.zero_()
    last.bias.zero_()
  history, command = _batch(dataset)
  mean = torch.from_numpy(dataset.stats["target"].mean)
  std = torch.from_numpy(dataset.stats["target"].std)
  torch.testing.assert_close(model(history, command), mean.expand(6, 10, 25))
  with torch.no_grad():
    last.bias.fill_(1.0)
  torch.testing.assert_close(model(history, command), (mean + std).expand(6, 10, 25))


def test_forward_normalises_raw_inputs(dataset):
  model = _model(dataset)
  history, command = _batch(dataset)
  h, c = model.normalize_inputs(history, command)
  assert h.abs().mean() < 3.0  # raw foot z (~ -0.7) would not be centred otherwise
  expected = model.forward_normalized(h, c) * model.target_std + model.target_mean
  torch.testing.assert_close(model(history, command), expected)


def test_stats_are_buffers_in_state_dict(dataset):
  state = _model(dataset).state_dict()
  for name in ("history_mean", "history_std", "command_mean", "target_std"):
    assert name in state
  np.testing.assert_array_equal(
    state["target_mean"].numpy(), dataset.stats["target"].mean
  )


def test_normalized_mirror_matches_raw_mirror(dataset):
  stats, table = dataset.stats["history"], dataset.mirrors["history"]
  mirror = NormalizedMirror(table, stats, "cpu")
  raw = dataset.history[:8]
  z = torch.from_numpy((raw - stats.mean) / stats.std)
  expected = (table.apply(raw) - stats.mean) / stats.std
  np.testing.assert_allclose(mirror(z).numpy(), expected, atol=1e-5)
  torch.testing.assert_close(mirror(mirror(z)), z, atol=1e-5, rtol=0)
  # The data's means are not mirror-symmetric, so a bare permutation would be wrong.
  assert mirror.shift.abs().max() > 0.1


def test_centered_history_ignores_static_posture(dataset):
  """With center_history, a constant offset of the joints and feet over the
  window (a subject's static posture) does not change the forecast."""
  torch.manual_seed(0)
  cfg = PredictorConfig(center_history=True)
  model = MotionPredictor(cfg, dataset.normalization()).eval()
  history, command = _batch(dataset)
  shifted = history.clone()
  shifted[..., : cfg.gru_input_dim] += torch.linspace(0.05, 0.2, cfg.gru_input_dim)
  with torch.no_grad():
    torch.testing.assert_close(model(shifted, command), model(history, command))
    plain = MotionPredictor(PredictorConfig(), dataset.normalization()).eval()
    assert not torch.allclose(plain(shifted, command), plain(history, command))
