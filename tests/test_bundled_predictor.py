"""The predictor shipped in the package: what its card promises, checked on the
real held-out clips."""

import json
from pathlib import Path

import pytest
import torch

from mjlab_psm.constants import (
  BUNDLED_PREDICTOR,
  LAFAN1_PREDICTOR,
  bundled_predictor_path,
)
from mjlab_psm.predictor import load_predictor
from mjlab_psm.style.provenance import RECORD, predictor_record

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
  """On LAFAN1's held-out subject the bundled predictor beats the baselines and
  is no worse than the LAFAN1-only network it replaced."""
  results = {}
  for name in (BUNDLED_PREDICTOR, LAFAN1_PREDICTOR):
    out = tmp_path / f"{name}.json"
    args = ("predictor", "eval", "--clips", str(shared_clips_dir), "--json", str(out))
    path = bundled_predictor_path(name)
    run_psm(*args, "--clip-names", *HELD_OUT, "--predictor", str(path))
    results[name] = json.loads(out.read_text())
  bundled = results[BUNDLED_PREDICTOR]
  rmse, base = bundled["upper_body_rmse"]["predictor"], bundled["baselines"]
  before = results[LAFAN1_PREDICTOR]["upper_body_rmse"]["predictor"]
  print(
    f"held-out upper-body RMSE {rmse:.4f} (LAFAN1-only {before:.4f}), mean pose "
    f"{base['mean_pose']['upper_body_rmse']:.4f}, linear "
    f"{base['linear']['upper_body_rmse']:.4f}"
  )
  assert sorted(bundled["clips"]) == sorted(HELD_OUT)
  assert rmse < base["mean_pose"]["upper_body_rmse"]
  assert rmse < base["linear"]["upper_body_rmse"]
  assert rmse <= before


@pytest.mark.slow
def test_bundled_predictor_beats_the_baselines_on_a_source_none_fitted_on(
  shared_clips_dir, run_psm, tmp_path
):
  """humanoid-gym's ACCAD walks (evaluation only: no licence), beside the
  LAFAN1 clips in `../shared/data` (docs/data.md): the forecast's posture and
  its swing both beat their baselines on a retargeting no one here fitted on."""
  clips = shared_clips_dir.parent / "humanoid_gym_g1_walk"
  if not clips.is_dir():
    pytest.skip(f"missing data: no humanoid-gym clips in {clips} (docs/data.md)")
  posture = load_predictor(bundled_predictor_path()).metadata.get("posture")
  assert posture and "humanoid_gym" not in posture["sources"]
  assert not set(HELD_OUT) & set(posture["clips"])
  out = tmp_path / "eval.json"
  run_psm(
    *("predictor", "eval", "--clips", str(clips), "--json", str(out)),
    *("--train-data", str(shared_clips_dir)),
  )
  results = json.loads(out.read_text())
  rmse, base = results["upper_body_rmse"]["predictor"], results["baselines"]
  assert rmse < base["mean_pose"]["upper_body_rmse"]
  assert rmse < base["linear"]["upper_body_rmse"]
  swing = results["swing_error"]
  assert swing["predictor"]["upper_body"] < swing["zero_swing"]["upper_body"]


def test_published_psm_policies_name_a_packaged_predictor():
  """Every PSM checkpoint in results/policies records the predictor it was
  trained on (`style.provenance`), a file the package ships."""
  root = Path(__file__).parents[1] / "results" / "policies"
  checkpoints = sorted(root.rglob("psm*.pt"))
  assert len(checkpoints) >= 4
  for checkpoint in checkpoints:
    infos = torch.load(checkpoint, map_location="cpu", weights_only=False)["infos"]
    record = infos[RECORD]
    path = bundled_predictor_path(record["file"])
    assert record == predictor_record(str(path)), checkpoint
