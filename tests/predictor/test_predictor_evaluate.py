from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from mjlab_psm.constants import GAIT_NAMES
from mjlab_psm.predictor import (
  evaluate_predictor,
  format_table,
  load_dataset,
  load_predictor,
  split_by_clip,
)


@pytest.fixture(scope="module")
def predictor(runs):
  return load_predictor(runs["plain"].predictor_path)


@pytest.fixture(scope="module")
def split(dataset):
  return split_by_clip(dataset, ["clip_02"])


@pytest.fixture(scope="module")
def results(predictor, dataset, split):
  return evaluate_predictor(predictor, dataset, clips=["clip_02"], train_data=split[0])


def test_result_layout_is_json_able(results, dataset):
  json.dumps(results, allow_nan=False)
  assert results["windows"] == 600 and results["clips"] == ["clip_02"]
  assert list(results["upper_body_rmse"]["per_joint"]) == list(
    dataset.target_names[:17]
  )
  assert list(results["gait_error"]) == list(GAIT_NAMES)
  assert set(results["baselines"]) == {"mean_pose", "linear"}


def test_predictor_rmse_matches_direct_computation(results, predictor, split):
  val = split[1]
  pred = predictor(torch.from_numpy(val.history), torch.from_numpy(val.command)).numpy()
  err = pred - val.target
  assert results["upper_body_rmse"]["predictor"] == pytest.approx(
    np.sqrt(np.mean(err[..., :17] ** 2)), rel=1e-4
  )
  assert results["gait_error"]["duty_cycle"] == pytest.approx(
    np.sqrt(np.mean(err[..., -1] ** 2)), rel=1e-4
  )
  mirrored = predictor(
    torch.from_numpy(val.mirrors["history"].apply(val.history)),
    torch.from_numpy(val.mirrors["command"].apply(val.command)),
  ).numpy()
  gap = mirrored - val.mirrors["target"].apply(pred)
  expected = np.linalg.norm(gap.reshape(len(gap), -1), axis=1).mean()
  assert results["symmetry_error"] == pytest.approx(expected, rel=1e-4)


def test_mean_pose_baseline_uses_training_mean(results, split):
  val = split[1]
  mean = val.stats["target"].mean
  expected = np.sqrt(np.mean((val.target[..., :17] - mean[:17]) ** 2))
  assert results["baselines"]["mean_pose"]["upper_body_rmse"] == pytest.approx(
    expected, rel=1e-5
  )


def test_ridge_baseline_beats_mean_pose(results):
  base = results["baselines"]
  assert base["linear"]["upper_body_rmse"] < 0.5 * base["mean_pose"]["upper_body_rmse"]


def test_linear_baseline_needs_training_data(predictor, split):
  assert evaluate_predictor(predictor, split[1])["baselines"]["linear"] is None


def test_refuses_dataset_with_other_joints(predictor, arrays):
  names = arrays["target_names"].copy()
  names[0] = "torso_yaw_joint"
  with pytest.raises(ValueError, match="torso_yaw_joint"):
    evaluate_predictor(predictor, load_dataset({**arrays, "target_names": names}))


def test_format_table(results):
  table = format_table(results)
  assert "upper-body RMSE (rad)" in table and "left_elbow_joint" in table
  assert "duty_cycle (fraction)" in table and "step_length (m)" in table
  assert f"{results['symmetry_error']:.4f}" in table


def test_eval_cli_asks_for_training_data_it_cannot_find(
  shared_clips_dir, tmp_path, capsys
):
  from mjlab_psm.cli import main

  (tmp_path / "walk1_subject2.csv").symlink_to(shared_clips_dir / "walk1_subject2.csv")
  with pytest.raises(SystemExit) as ex:
    main(["predictor", "eval", "--clips", str(tmp_path)])
  assert ex.value.code == 1
  err = capsys.readouterr().err
  assert "lacks the predictor's training clips" in err and "--train-data" in err


def test_predictor_cli_names_a_missing_data_path(tmp_path, capsys):
  from mjlab_psm.cli import main

  missing = tmp_path / "train8.npz"
  for argv in (
    ["predictor", "train", "--data", str(missing), "--out", str(tmp_path / "out")],
    ["predictor", "eval", "--clips", str(missing)],
  ):
    with pytest.raises(SystemExit) as ex:
      main(argv)
    assert ex.value.code == 1
    assert f"{missing}: no such windows file" in capsys.readouterr().err
  assert not (tmp_path / "out").exists()
