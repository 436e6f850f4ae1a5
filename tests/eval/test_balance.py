"""`mjlab-psm reward-balance`: the clips' gait priced in a task's reward (Warp CPU)."""

import json
from pathlib import Path

import numpy as np
import pytest

from mjlab_psm.constants import CONTROL_FPS, LAFAN1_PREDICTOR, bundled_predictor_path
from mjlab_psm.eval.balance import ACTION_TERMS, replay_rates
from mjlab_psm.eval.schedules import clip_schedules
from mjlab_psm.motion import load_clips
from mjlab_psm.motion.resample import resample

REPO_POLICIES = Path(__file__).resolve().parents[2] / "results" / "policies"


@pytest.fixture(scope="module")
def windows(shared_clips_dir):
  clips = load_clips(shared_clips_dir, names=("walk1_subject2",))
  schedules = clip_schedules(clips, window_s=3.0, max_windows=2)
  return schedules, {c.name: resample(c, CONTROL_FPS) for c in clips}


def test_replay_pays_the_clip_its_steps(windows):
  """One env per window: the clip's own steps earn the step rewards, its
  arms the upper-body style, and an action term has no value on a replay."""
  schedules, clips = windows
  rates = replay_rates(
    "G1-Velocity-PSM", schedules, clips, reward_weights={"style_arm_swing": 1.0}
  )
  assert rates.rates.shape == (2, len(rates.terms))
  by_term = dict(zip(rates.terms, rates.rates.mean(0), strict=True))
  assert by_term["style_upper_body"] > 0.3
  assert by_term["style_arm_swing"] > 0.2  # weighted on request
  assert by_term["style_stride"] > 0.3 and by_term["style_step_period"] > 0.3
  assert all(by_term[t] == 0 for t in ACTION_TERMS if t in by_term)
  assert not rates.fell.any()
  # Another predictor (the LAFAN1 network alone) asks for other arms.
  lafan1 = replay_rates(
    "G1-Velocity-PSM",
    schedules,
    clips,
    predictor=bundled_predictor_path(LAFAN1_PREDICTOR),
  )
  upper = rates.terms.index("style_upper_body")
  assert lafan1.terms == rates.terms
  assert abs(lafan1.rates[:, upper] - rates.rates[:, upper]).max() > 1e-3
  # The swing's target is the clips' swing, not the predictor's: the default
  # weight (0.5) pays half what weight 1.0 does.
  swing = rates.terms.index("style_arm_swing")
  assert np.allclose(lafan1.rates[:, swing], 0.5 * rates.rates[:, swing])


def test_the_new_default_prefers_the_clips_gait_to_the_shuffle(
  shared_clips_dir, run_psm, tmp_path
):
  """The PSM policy trained on the old default (850 iterations) shuffles: the
  new default, with the predictor that policy was trained on, pays the
  clip's gait more than it, chiefly through the step rewards; the JSON has
  every group and term."""
  out = tmp_path / "balance.json"
  predictor = bundled_predictor_path(LAFAN1_PREDICTOR)
  run_psm(
    "reward-balance",
    "--predictor",
    str(predictor),
    "--clips",
    str(shared_clips_dir),
    "--clip-names",
    "walk1_subject2",
    "--policy",
    f"{REPO_POLICIES}/psm_prev.pt",
    "--duration-s",
    "4",
    "--max-windows",
    "2",
    "--out",
    str(out),
  )
  result = json.loads(out.read_text())
  assert result["predictor"] == str(predictor)
  assert set(result["groups"]) >= {"all", "walk1_subject2"}
  group = result["groups"]["all"]
  assert group["difference"] == pytest.approx(
    group["clip_total"] - group["policy_total"]
  )
  assert group["difference"] > 0.3
  clip, policy = group["clip_rates"], group["policy_rates"]
  assert clip["style_stride"] > policy["style_stride"] + 0.3
  assert clip["style_step_period"] > policy["style_step_period"] + 0.3
  assert np.isfinite([v for t, v in policy.items() if v is not None]).all()
  assert len(result["windows"]) == 2 and not any(
    w["policy_fell"] for w in result["windows"]
  )


@pytest.mark.parametrize(
  ("args", "message"),
  [
    (("--task", "No-Such-Task"), "unknown task"),
    (("--task", "G1-Tracking"), "tracks a clip"),
    (("--clip-names", "walk9_subject9"), "no clip or source named"),
    (("--kinds", "sideways"), "--kinds"),
    (("--policy", "missing.pt"), "no such file"),
    (("--predictor", "missing.pt"), "no such file"),
    (("--reward-weight", "style_arm_swig", "1.0"), "no reward term"),
    (
      ("--task", "G1-Velocity-Vanilla", "--predictor", str(bundled_predictor_path())),
      "has no PSM style terms",
    ),
    (
      ("--policy", f"{REPO_POLICIES}/tracking_walk1_subject2.pt"),
      "takes",
    ),
  ],
)
def test_bad_input_is_refused_in_one_line(shared_clips_dir, run_psm, args, message):
  out = run_psm(
    "reward-balance",
    "--clips",
    str(shared_clips_dir),
    "--duration-s",
    "2",
    "--max-windows",
    "1",
    *args,
    ok=False,
  )
  assert out.returncode != 0
  assert message in out.stderr, out.stderr[-2000:]
  assert "Traceback" not in out.stderr
