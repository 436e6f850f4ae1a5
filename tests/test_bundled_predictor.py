"""The predictor shipped in the package: what its card promises, checked on the
real held-out clips."""

import json

import pytest
import torch

from mjlab_psm.constants import bundled_predictor_path
from mjlab_psm.predictor import load_predictor

HELD_OUT = ("walk1_subject2", "walk3_subject2")


def test_bundled_predictor_is_small_and_matches_the_robot():
  path = bundled_predictor_path()
  assert path.stat().st_size <= 1_000_000
  meta = load_predictor(path).metadata  # checks it against the G1 spec
  data = meta["training"]["data"]
  assert not set(HELD_OUT) & set(data["train_clips"] + data["val_clips"])
  assert path.with_suffix(".md").is_file()


def test_bundled_predictor_loads_with_plain_torch(fresh_jit_load, tmp_path):
  """No project code in the child process: `torch.jit.load` alone runs it and
  gives what the project's loader gives."""
  path = bundled_predictor_path()
  loaded = load_predictor(path)
  history, command = torch.zeros(4, 25, 17), torch.zeros(4, 18)
  out, meta = fresh_jit_load(path, history, command, tmp_path)
  assert tuple(out.shape) == (4, 10, 25) and bool(torch.isfinite(out).all())
  with torch.no_grad():
    torch.testing.assert_close(out, loaded.module(history, command), atol=1e-6, rtol=0)
  assert json.loads(meta)["target_names"] == list(loaded.metadata["target_names"])


@pytest.mark.slow
def test_bundled_predictor_beats_both_baselines_on_held_out_clips(
  shared_clips_dir, run_psm, tmp_path
):
  out = tmp_path / "eval.json"
  args = ("predictor", "eval", "--clips", str(shared_clips_dir), "--json", str(out))
  run_psm(*args, "--clip-names", *HELD_OUT)
  results = json.loads(out.read_text())
  rmse = results["upper_body_rmse"]["predictor"]
  base = results["baselines"]
  print(
    f"held-out upper-body RMSE {rmse:.4f}, mean pose "
    f"{base['mean_pose']['upper_body_rmse']:.4f}, linear "
    f"{base['linear']['upper_body_rmse']:.4f}"
  )
  assert sorted(results["clips"]) == sorted(HELD_OUT)
  assert rmse < base["mean_pose"]["upper_body_rmse"]
  assert rmse < base["linear"]["upper_body_rmse"]


@pytest.mark.slow
def test_multi_source_predictor_beats_the_baselines_on_a_source_none_fitted_on(
  shared_clips_dir, run_psm, tmp_path
):
  """humanoid-gym's ACCAD walks (evaluation only: no licence), beside the
  LAFAN1 clips in `../shared/data` (docs/data.md): the forecast's posture and
  its swing both beat their baselines on a retargeting no one here fitted on."""
  clips = shared_clips_dir.parent / "humanoid_gym_g1_walk"
  if not clips.is_dir():
    pytest.skip(f"missing data: no humanoid-gym clips in {clips} (docs/data.md)")
  path = bundled_predictor_path().with_name("predictor_g1_sources.pt")
  posture = load_predictor(path).metadata.get("posture")
  assert posture and "humanoid_gym" not in posture["sources"]
  assert not set(HELD_OUT) & set(posture["clips"])
  out = tmp_path / "eval.json"
  run_psm(
    *("predictor", "eval", "--clips", str(clips), "--json", str(out)),
    *("--predictor", str(path)),
    *("--train-data", str(shared_clips_dir)),
  )
  results = json.loads(out.read_text())
  rmse, base = results["upper_body_rmse"]["predictor"], results["baselines"]
  assert rmse < base["mean_pose"]["upper_body_rmse"]
  assert rmse < base["linear"]["upper_body_rmse"]
  swing = results["swing_error"]
  assert swing["predictor"]["upper_body"] < swing["zero_swing"]["upper_body"]
