"""Several sources: masked joints, source-balanced sampling, joint weights,
evaluation-only sources, and the per-source, posture-free figures."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
import torch

from mjlab_psm.predictor import evaluate_predictor, load_dataset, load_predictor, train
from mjlab_psm.predictor.arm_swing import swing_amplitude
from mjlab_psm.predictor.losses import LossWeights, PredictorLoss
from mjlab_psm.predictor.posture_free import clip_centred, segments
from mjlab_psm.predictor.trainer import Trainer
from mjlab_psm.testing import make_synthetic_dataset

NU = 17
WRISTS = [i for i in range(NU) if i in (7, 8, 9, 14, 15, 16)]
"""The wrist channels of the upper-body targets (left 7-9, right 14-16)."""


@pytest.fixture(scope="module")
def two_sources():
  """Four synthetic clips: clip_00-02 of source `full`, clip_03 of `wristless`
  (its wrists unmeasured, their targets a placeholder far off), evaluation only."""
  arrays = make_synthetic_dataset(num_clips=4, seconds_per_clip=8.0, seed=3)
  mask = np.ones((4, 25), dtype=bool)
  mask[3, WRISTS] = False
  target = arrays["target"].copy()
  rows = arrays["clip_index"] == 3
  target[np.ix_(rows, np.arange(10), WRISTS)] = 5.0
  arrays["target"] = target
  arrays["target_mask"] = mask
  arrays["clip_sources"] = np.array(["full"] * 3 + ["wristless"])
  arrays["source_names"] = np.array(["full", "wristless"])
  arrays["source_licences"] = np.array(["MIT", "none"])
  arrays["source_trainable"] = np.array([True, False])
  return load_dataset(arrays)


def test_masked_channels_carry_no_loss(two_sources, short_cfg):
  """The loss of a window is the same whatever its unmeasured targets hold,
  and a joint weight of 0 drops a joint as a mask does."""
  ds = two_sources
  trainer = Trainer(ds, short_cfg(), _model_cfg(ds))
  rows = torch.as_tensor(np.flatnonzero(ds.clip_index == 3)[:64])
  h, c, y = trainer.history[rows], trainer.command[rows], trainer.target[rows]
  mask = trainer.mask[rows]
  moved = y.clone()
  moved[..., WRISTS] += 3.0
  loss = trainer.loss(trainer.model, h, c, y, 0.0, mask)
  again = trainer.loss(trainer.model, h, c, moved, 0.0, mask)
  assert torch.allclose(loss["upper"], again["upper"])
  unmasked = trainer.loss(trainer.model, h, c, moved, 0.0, None)
  assert unmasked["upper"] > loss["upper"] + 0.1
  weights = LossWeights(1.0, 0.0, 0.0, 0.0, {"wrist": 0.0})
  weighted = PredictorLoss(ds, weights, torch.device("cpu"))
  by_weight = weighted(trainer.model, h, c, moved, 0.0, None)
  assert torch.allclose(by_weight["upper"], loss["upper"], rtol=1e-5)


def test_source_balance_draws_sources_alike(two_sources, short_cfg):
  full = two_sources.select_sources(["full"])
  # Two sources of 1 : 2 windows: the three `full` clips relabelled.
  ds = replace(full, clip_sources=("a", "b", "b", "x"))
  for balance, share_a in ((0.0, 1 / 3), (0.5, 1 / (1 + np.sqrt(2))), (1.0, 1 / 2)):
    trainer = Trainer(ds, short_cfg(source_balance=balance), _model_cfg(ds))
    idx = trainer.sample(20000).numpy()
    assert np.mean(ds.window_sources[idx] == "a") == pytest.approx(share_a, abs=0.015)


def test_evaluation_only_sources_are_never_trained_on(two_sources, tmp_path, short_cfg):
  result = train(two_sources, tmp_path, short_cfg(), progress=False)
  meta = load_predictor(result.predictor_path).metadata["training"]["data"]
  assert meta["left_out_sources"] == ["wristless"]
  assert "clip_03" not in meta["train_clips"] + meta["val_clips"]
  assert meta["sources"]["full"]["licence"] == "MIT"
  card = result.model_card_path.read_text()
  assert "left out (evaluation-only sources): wristless" in card
  assert "licence: MIT" in card


@pytest.fixture(scope="module")
def evaluated(two_sources, runs):
  predictor = load_predictor(runs["plain"].predictor_path)
  train_part = two_sources.select_clips(["clip_00", "clip_01"])
  return predictor, evaluate_predictor(predictor, two_sources, train_data=train_part)


def test_per_source_figures_leave_unmeasured_joints_out(two_sources, evaluated):
  predictor, results = evaluated
  json.dumps(results, allow_nan=False)
  assert set(results["sources"]) == {"full", "wristless"}
  wristless = results["sources"]["wristless"]
  assert (
    wristless["windows"] + results["sources"]["full"]["windows"] == results["windows"]
  )
  names = two_sources.target_names
  assert wristless["unmeasured_joints"] == [names[i] for i in WRISTS]
  assert all(
    wristless["upper_body_rmse"]["per_joint"][names[i]] is None for i in WRISTS
  )
  # RMSE over the measured joints only: the placeholders (5 rad) count nowhere.
  part = two_sources.select_sources(["wristless"])
  pred = predictor(
    torch.from_numpy(part.history), torch.from_numpy(part.command)
  ).numpy()
  keep = [i for i in range(NU) if i not in WRISTS]
  want = np.sqrt(np.mean((pred - part.target)[..., keep] ** 2))
  assert wristless["upper_body_rmse"]["predictor"] == pytest.approx(want, rel=1e-4)
  assert wristless["upper_body_rmse"]["predictor"] < 1.0


def test_swing_error_removes_each_clips_posture(two_sources, evaluated):
  predictor, results = evaluated
  full = two_sources.select_sources(["full"])
  pred = predictor(
    torch.from_numpy(full.history), torch.from_numpy(full.command)
  ).numpy()
  target = full.target.astype(np.float64)
  err = clip_centred(pred, full.clip_index) - clip_centred(target, full.clip_index)
  swing = results["sources"]["full"]["swing_error"]
  assert swing["predictor"]["upper_body"] == pytest.approx(
    np.sqrt(np.mean(err[..., :NU] ** 2)), rel=1e-6
  )
  zero = np.sqrt(np.mean(clip_centred(target, full.clip_index)[..., :NU] ** 2))
  assert swing["zero_swing"]["upper_body"] == pytest.approx(zero, rel=1e-6)
  assert swing["linear"]["upper_body"] > 0
  # A constant posture offset per clip changes the RMSE, not the swing error.
  shifted = target + np.where(full.clip_index[:, None, None] == 1, 0.7, -0.3)
  again = clip_centred(shifted, full.clip_index) - clip_centred(target, full.clip_index)
  assert np.abs(again).max() < 1e-9


def test_arm_swing_of_the_clip(two_sources, evaluated):
  _, results = evaluated
  full = two_sources.select_sources(["full"])
  shoulder = two_sources.target_names.index("left_shoulder_pitch_joint")
  per_seg = []
  for seg in segments(full):
    assert seg.stop - seg.start == 400  # one segment per synthetic clip
    per_seg.append(swing_amplitude(full.target[seg, 0, shoulder][:-1]))
  arm = results["sources"]["full"]["arm_swing"]["shoulder_swing_left"]
  assert arm["clip"] == pytest.approx(np.mean(per_seg), rel=1e-6)
  assert arm["predictor"] > 0 and arm["linear"] > 0
  phase = results["sources"]["full"]["arm_swing"]["arm_leg_phase_left"]
  assert 0 <= phase["clip"] <= 180 and 0 <= phase["predictor"] <= 180


def _model_cfg(ds):
  from mjlab_psm.predictor.train import model_config_for

  return model_config_for(ds, None)
