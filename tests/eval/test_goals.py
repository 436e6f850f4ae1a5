"""`eval.goals` and `mjlab-psm goals` on the committed harness results: they
reproduce the verdicts of results/README.md's status table."""

import json
from pathlib import Path

import pytest

from mjlab_psm.cli import main
from mjlab_psm.eval.goals import first_human_gait, tracking_goal, velocity_goals
from mjlab_psm.eval.results import EvalResults

RESULTS = Path(__file__).parents[2] / "results"


def _load(path: Path):
  return EvalResults.from_json(json.loads(path.read_text())).policies


@pytest.fixture(scope="module")
def metrics():
  return _load(RESULTS / "metrics.json")


@pytest.fixture(scope="module")
def falls():
  return _load(RESULTS / "robustness" / "metrics.json")


def _goals(metrics, falls, psm, vanilla):
  verdicts = velocity_goals(
    metrics[psm], metrics[vanilla], falls[psm].fall_rate, falls[vanilla].fall_rate
  )
  return {v.key: v for v in verdicts}


def test_psm_at_1500_misses_cadence_by_a_hair_and_falls_by_a_third_point(
  metrics, falls
):
  goals = _goals(metrics, falls, "psm_it1500", "vanilla_1500")
  assert goals["step_frequency"].passed is False
  assert goals["step_frequency"].short_by == "0.003"
  assert goals["step_length"].passed is True
  assert goals["shoulder_swing"].passed is False
  assert goals["falls"].passed is False and goals["falls"].short_by == "0.3 points"
  assert "1.45x" in goals["gait_dtw"].figure


def test_iterations_to_human_gait_is_the_first_passing_column(metrics, falls):
  order = [("psm", "vanilla"), ("psm_it1330", "vanilla"), ("psm_escape", "vanilla")]
  columns = {p: list(_goals(metrics, falls, p, v).values()) for p, v in order}
  assert first_human_gait(columns) == "psm_escape"
  assert first_human_gait({k: columns[k] for k in ("psm", "psm_it1330")}) is None
  assert columns["psm_it1330"][-1].passed is True  # falls within Vanilla's std


def test_tracking_falls_are_short_of_three_times_vanillas(falls):
  verdict = tracking_goal(falls["tracking"].fall_rate, falls["vanilla"].fall_rate)
  assert verdict.passed is False
  assert "2.49x" in verdict.figure


def test_the_command_prints_the_table_and_writes_json(tmp_path, capsys):
  out = tmp_path / "goals.json"
  main(
    [
      "goals",
      "--metrics",
      str(RESULTS / "metrics.json"),
      "--pair",
      "psm:vanilla",
      "psm_escape:vanilla",
      "--tracking",
      "tracking",
      "--out",
      str(out),
    ]
  )
  printed = capsys.readouterr().out
  assert printed.startswith("| goal | psm | psm_escape |")
  assert "iterations to human gait: psm_escape" in printed
  saved = json.loads(out.read_text())
  assert saved["first_human_gait"] == "psm_escape"
  assert saved["tracking"]["key"] == "tracking_falls"


def test_an_unknown_policy_is_named_with_those_there(capsys):
  with pytest.raises(SystemExit) as done:
    main(["goals", "--metrics", str(RESULTS / "metrics.json"), "--pair", "psm:nope"])
  assert done.value.code == 1
  err = capsys.readouterr().err
  assert "no policy ['nope']" in err and "vanilla_1500" in err
