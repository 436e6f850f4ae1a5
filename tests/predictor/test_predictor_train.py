from __future__ import annotations

import dataclasses

import pytest
import torch

from mjlab_psm.predictor import PredictorConfig, TrainConfig, load_predictor, train
from mjlab_psm.predictor.dataset import split_by_clip
from mjlab_psm.predictor.train import Trainer, model_config_for
from mjlab_psm.predictor.trainer import checkpoint_path


def _weights(result) -> dict[str, torch.Tensor]:
  state = torch.load(result.checkpoint_path, weights_only=True)
  return state["model"], state["optimizer"]


def _assert_equal_states(a, b) -> None:
  assert a.keys() == b.keys()
  for k in a:
    assert torch.equal(a[k], b[k]), k


def test_lambda_sym_ramp():
  cfg = TrainConfig()
  assert cfg.lambda_sym(0) == 0.0
  assert cfg.lambda_sym(1250) == pytest.approx(0.05)
  assert cfg.lambda_sym(10_000) == pytest.approx(0.1)
  assert dataclasses.replace(cfg, lambda_sym_max=0.0).lambda_sym(10_000) == 0.0


def test_same_seed_same_weights(dataset, tmp_path, short_cfg):
  a = train(dataset, tmp_path / "a", short_cfg(), progress=False)
  b = train(dataset, tmp_path / "b", short_cfg(), progress=False)
  c = train(dataset, tmp_path / "c", short_cfg(seed=1), progress=False)
  _assert_equal_states(_weights(a)[0], _weights(b)[0])
  wa, wc = _weights(a)[0], _weights(c)[0]
  assert any(not torch.equal(wa[k], wc[k]) for k in wa)


def test_resume_matches_uninterrupted_run(dataset, tmp_path, short_cfg):
  straight = train(dataset, tmp_path / "straight", short_cfg(), progress=False)
  half = train(dataset, tmp_path / "half", short_cfg(updates=10), progress=False)
  assert half.checkpoint_path.name == "step_0000010.pt"
  resumed = train(
    dataset,
    tmp_path / "resumed",
    short_cfg(),
    resume=half.checkpoint_path,
    progress=False,
  )
  assert resumed.step == straight.step == 20
  (w1, o1), (w2, o2) = _weights(straight), _weights(resumed)
  _assert_equal_states(w1, w2)
  for s1, s2 in zip(o1["state"].values(), o2["state"].values(), strict=True):
    _assert_equal_states(s1, s2)


def test_resume_refuses_another_split(dataset, tmp_path, short_cfg):
  half = train(dataset, tmp_path / "half", short_cfg(updates=5), progress=False)
  with pytest.raises(ValueError, match="leak"):
    train(
      dataset,
      tmp_path / "other",
      short_cfg(val_clips=("clip_00",)),
      resume=half.checkpoint_path,
      progress=False,
    )


def test_model_config_must_fit_data(dataset, tmp_path, short_cfg):
  with pytest.raises(ValueError, match="horizon"):
    train(
      dataset,
      tmp_path,
      short_cfg(),
      model_cfg=PredictorConfig(horizon=5),
      progress=False,
    )


def test_run_writes_artifacts_and_holds_out_a_clip(runs):
  result = runs["plain"]
  out = result.out_dir
  assert (
    result.predictor_path == out / "predictor.pt" and result.predictor_path.is_file()
  )
  assert (out / "predictor.md").is_file()
  assert sorted(p.name for p in (out / "checkpoints").iterdir()) == [
    "step_0000100.pt",
    "step_0000200.pt",
  ]
  assert any(
    p.name.startswith("events.out.tfevents") for p in (out / "tensorboard").iterdir()
  )
  data = load_predictor(result.predictor_path).metadata["training"]["data"]
  assert data["val_clips"] == ["clip_02"] and "clip_02" not in data["train_clips"]
  assert result.metrics["clips"] == ["clip_02"]


def test_training_beats_mean_pose(runs):
  metrics = runs["plain"].metrics
  rmse = metrics["upper_body_rmse"]["predictor"]
  assert rmse < 0.5 * metrics["baselines"]["mean_pose"]["upper_body_rmse"]


def test_symmetry_loss_reduces_symmetry_error(runs):
  plain = runs["plain"].metrics["symmetry_error"]
  sym = runs["sym"].metrics["symmetry_error"]
  assert sym < 0.6 * plain, (sym, plain)
  # ... without giving up accuracy on the held-out clip.
  assert (
    runs["sym"].metrics["upper_body_rmse"]["predictor"]
    < 2 * (runs["plain"].metrics["upper_body_rmse"]["predictor"])
  )


def test_single_clip_trains_without_held_out_data(dataset, tmp_path, short_cfg):
  one = dataset.select_clips(["clip_00"])
  result = train(one, tmp_path, short_cfg(updates=5), progress=False)
  assert result.val_clips == ()
  training = load_predictor(result.predictor_path).metadata["training"]
  assert training["metrics_split"] == "train"
  assert result.metrics["clips"] == ["clip_00"]
  assert "validation clips (split by clip, never trained on): none" in (
    result.model_card_path.read_text()
  )


def _val_losses(dataset, result, cfg) -> dict[int, float]:
  """Validation loss of every checkpoint of a run, recomputed from its weights."""
  train_ds, val_ds = split_by_clip(dataset, result.val_clips)
  trainer = Trainer(train_ds, cfg, model_config_for(dataset, None))
  losses = {}
  for path in sorted((result.out_dir / "checkpoints").iterdir()):
    trainer.load_state_dict(torch.load(path, weights_only=True))
    losses[trainer.step] = trainer.validation_loss(val_ds)
  return losses


def test_exports_the_validation_best_weights(dataset, tmp_path, short_cfg):
  # lr 0.03 overshoots, so the best update is rarely the last one.
  cfg = short_cfg(updates=60, select_every=10, checkpoint_every=10, lr=0.03)
  result = train(dataset, tmp_path / "best", cfg, progress=False)
  losses = _val_losses(dataset, result, cfg)
  assert result.selected_step == min(losses, key=losses.get)
  best = torch.load(result.checkpoint_path, weights_only=True)["best"]
  assert best["loss"] == pytest.approx(losses[result.selected_step], rel=1e-5)
  exported = torch.jit.load(str(result.predictor_path)).state_dict()
  _assert_equal_states(
    {k: exported[k] for k in best["model"]},
    torch.load(
      checkpoint_path(result.out_dir, result.selected_step), weights_only=True
    )["model"],
  )
  card = result.model_card_path.read_text()
  assert f"exported weights: update {result.selected_step}, the lowest" in card

  last = train(
    dataset,
    tmp_path / "last",
    dataclasses.replace(cfg, keep_best=False),
    progress=False,
  )
  assert last.selected_step == 60
  exported = torch.jit.load(str(last.predictor_path)).state_dict()
  final = torch.load(last.checkpoint_path, weights_only=True)["model"]
  _assert_equal_states({k: exported[k] for k in final}, final)


def test_resume_keeps_the_best_so_far(dataset, tmp_path, short_cfg):
  # Which update validates best depends on the CPU's float rounding, so the
  # checkpoint is given a best no later update can beat (loss 0): a resume
  # that forgot it would export update 60's weights.
  cfg = short_cfg(updates=60, select_every=10, lr=0.03)
  half = train(
    dataset, tmp_path / "half", dataclasses.replace(cfg, updates=50), progress=False
  )
  state = torch.load(half.checkpoint_path, weights_only=True)
  planted = {**state["best"], "loss": 0.0}
  assert planted["step"] <= 50
  torch.save({**state, "best": planted}, tmp_path / "planted.pt")
  resumed = train(
    dataset, tmp_path / "resumed", cfg, resume=tmp_path / "planted.pt", progress=False
  )
  assert resumed.step == 60
  assert resumed.selected_step == planted["step"]
  best = torch.load(resumed.checkpoint_path, weights_only=True)["best"]
  assert best["loss"] == 0.0
  _assert_equal_states(best["model"], planted["model"])
  exported = torch.jit.load(str(resumed.predictor_path)).state_dict()
  _assert_equal_states({k: exported[k] for k in planted["model"]}, planted["model"])


def test_mirror_augmentation_makes_the_model_symmetric(
  dataset, runs, tmp_path, short_cfg
):
  """Mirrored windows alone (no symmetry loss) cut the symmetry error too."""
  cfg = short_cfg(  # runs["plain"]'s schedule, with mirrored windows
    updates=200,
    eval_every=100,
    checkpoint_every=100,
    lambda_sym_max=0.0,
    calibrate=True,
    mirror_augment=True,
  )
  mirrored = train(dataset, tmp_path, cfg, progress=False)
  plain = runs["plain"].metrics["symmetry_error"]
  assert mirrored.metrics["symmetry_error"] < 0.6 * plain
