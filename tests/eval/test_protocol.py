"""The protocol's bookkeeping on hand-made rollouts (no simulator).

Every trajectory replays one clip segment, so rollout features equal the
reference exactly; tracking is perfect except for a scripted 0.4 s error
after each disturbance; one disturbed trajectory falls, one envelope cell
always falls after its push, and the robots of another fall before theirs.
"""

import json

import numpy as np
import pytest

from mjlab_psm.eval.env import CommandLimits
from mjlab_psm.eval.measure import measure
from mjlab_psm.eval.metrics import StyleSigmas
from mjlab_psm.eval.naturalness import NATURALNESS
from mjlab_psm.eval.protocol import ProtocolCfg, plan
from mjlab_psm.eval.rollout import Rollouts
from mjlab_psm.eval.schedules import Schedule, scripted_schedules
from mjlab_psm.features.layout import FeatureLayout
from mjlab_psm.features.offline import clip_features
from mjlab_psm.motion import RobotKinematics, load_clip, resample, walking_segments
from mjlab_psm.motion.walking import WalkingFilterCfg
from mjlab_psm.robots import G1

CFG = ProtocolCfg(duration_s=4.0, seeds=2, envelope="small")
LIMITS = CommandLimits((-1.5, 2.0), (-1.0, 1.0), (-0.7, 0.7))


@pytest.fixture(scope="module")
def measured(shared_clips_dir):
  clip = resample(load_clip(shared_clips_dir / "walk1_subject2.csv"), 50.0)
  seg = walking_segments(clip, WalkingFilterCfg())[0].segment(0, 250)
  kin = RobotKinematics(G1).forward(seg)
  feats = clip_features(seg, kin, FeatureLayout.from_robot(G1))
  schedules = [
    Schedule(
      "clip_w0",
      "turn",
      np.tile([0.5, 0.0, 0.3], (200, 1)),
      feats.target.numpy()[50:],
      reference_joint_pos=seg.joint_pos[50:],
      reference_contact=feats.contact.numpy()[50:],
      clip="walk1",
    ),
    scripted_schedules(4.0)[0],
  ]
  trials = plan(schedules, CFG, LIMITS)
  n, t = len(trials), 250
  command = np.stack([tr.spec.twist for tr in trials])
  twist = command.copy()
  fall_step = np.full(n, -1)
  for i, tr in enumerate(trials):
    for e in tr.spec.disturbances:
      twist[i, e.step(50) : e.step(50) + 20, 0] += 0.5
    if tr.group == "disturbed" and tr.scenario == "scripted/forward" and tr.replica:
      fall_step[i] = 120
    if tr.group == "envelope" and tr.cell == (1, 1):
      fall_step[i] = 200
    if tr.group == "envelope" and tr.cell == (1, 0):
      fall_step[i] = 60  # in the warm-up, before the push at step 100

  def tile(x):
    return np.broadcast_to(x[None], (n, *x.shape)).astype(np.float32)

  r = Rollouts(
    command=command,
    twist=twist,
    joint_pos=tile(seg.joint_pos),
    root_pos=tile(seg.root_pos),
    root_quat=tile(seg.root_quat),
    foot_pos=tile(kin.foot_pos_w),
    foot_quat=tile(kin.foot_quat_w),
    length=np.full(n, t),
    fall_step=fall_step,
  )
  return trials, measure(trials, r, CFG, StyleSigmas.from_style())


def test_plan(measured):
  trials, _ = measured
  groups = [t.group for t in trials]
  assert groups.count("nominal") == groups.count("disturbed") == 4
  assert groups.count("envelope") == 8
  nominal = trials[0].spec
  assert nominal.twist.shape == (250, 3) and not nominal.disturbances
  # The warm-up ramps from standing; the clip's command is clamped (0.3 < 0.7).
  np.testing.assert_allclose(nominal.twist[0], 0.0)
  np.testing.assert_allclose(nominal.twist[50:], np.tile([0.5, 0, 0.3], (200, 1)))
  assert [e.kind for e in trials[1].spec.disturbances] == ["push_forward"]


def test_measure(measured):
  m = measured[1].to_json()
  json.dumps(m, allow_nan=False)
  assert m["upper_body_dtw"]["mean"] == pytest.approx(0.0, abs=1e-9)
  assert m["upper_body_dtw"]["n"] == 2 and m["gait_dtw"]["n"] == 2
  assert m["velocity_rmse"] == {"mean": 0.0, "std": 0.0, "n": 4}
  assert m["nominal_fall_rate"]["mean"] == 0.0
  rate = m["fall_rate"]
  # Replicas at 0 and 50 %: the sample std is 25 sqrt(2).
  assert (rate["mean"], rate["n"], rate["count"]) == (25.0, 4, 1)
  assert rate["std"] == pytest.approx(25.0 * np.sqrt(2))
  assert rate["ci95"][0] < 25.0 < rate["ci95"][1]
  assert m["t_vel"]["mean"] == pytest.approx(0.4) and m["t_vel"]["n"] == 3
  assert (m["recovered"], m["censored"], m["fell"]) == (3, 0, 1)
  assert set(m["per_scenario"]) == {"clip/turn", "scripted/forward"}
  assert m["per_scenario"]["scripted/forward"]["upper_body_dtw"]["mean"] is None
  # Per clip: the clip's window only (the scripted fall is not the clip's).
  assert list(m["per_clip"]) == ["walk1"]
  walk1 = m["per_clip"]["walk1"]
  assert walk1["trajectories"] == 2 and walk1["fall_rate"]["mean"] == 0.0
  assert walk1["upper_body_dtw"] == m["per_scenario"]["clip/turn"]["upper_body_dtw"]
  push = m["per_disturbance"]["push_forward"]
  assert push["fall_rate"]["mean"] == 25.0 and push["disturbances"] == 4
  assert push["post_disturbance_velocity_error"]["mean"] == pytest.approx(0.2)
  # The replay walks as its clip does: both sides of the naturalness agree.
  mine, clip = m["naturalness"], m["clip_naturalness"]
  assert list(mine) == list(clip) == list(NATURALNESS)
  for key in NATURALNESS:
    assert mine[key]["n"] == clip[key]["n"] == 2, key
    assert mine[key]["mean"] == pytest.approx(clip[key]["mean"], abs=1e-6), key
  # A human walk (setting off): about a stride a second, steps of decimetres,
  # arms swinging with the opposite leg.
  assert 0.6 < mine["step_frequency"]["mean"] < 1.3
  assert 0.1 < mine["step_length"]["mean"] < 0.8
  assert 0.0 < mine["double_support"]["mean"] < 0.5
  for side in ("left", "right"):
    assert mine[f"shoulder_swing_{side}"]["mean"] > 0.1
    assert mine[f"arm_leg_phase_{side}"]["mean"] < 60.0
  # Scripted trajectories are measured too, with no clip beside them.
  rows = [x for x in m["trajectories"] if x["group"] == "nominal"]
  scripted = [x for x in rows if x["scenario"] == "scripted/forward"]
  assert all("naturalness" in x and "clip_naturalness" not in x for x in scripted)
  env = m["envelope"]
  assert env["directions_deg"] == [0.0, 90.0] and env["impulses_ns"] == [30.0, 120.0]
  # A fall before the push says nothing of it: cell (90 deg, 30 N s) has no trial.
  assert env["survival"] == [[100.0, 100.0], [None, 0.0]]
  assert env["fell_before_push"] == 2


def test_report_marks_empty_cells_and_single_values(measured, tmp_path):
  """An envelope cell without trials prints n/a (and plots as blank), and a
  figure from one value gets no ± (its std is undefined, not 0)."""
  from dataclasses import asdict, replace

  from mjlab_psm.eval.report import markdown, write_report
  from mjlab_psm.eval.results import EvalResults, Stat

  single = measured[1].named("G1-Velocity-Vanilla", None, "p.pt")
  single.recovery = replace(single.recovery, t_vel=Stat(0.4, None, 1))
  metrics = EvalResults({**asdict(CFG), "device": "cpu", "seed": 0}, {"p": single})
  md = markdown(metrics, [])
  assert "| 30 | 100 | n/a |" in md and "| 120 | 100 | 0 |" in md
  assert "2 trajectories fell before their push (left out)." in md
  row = next(line for line in md.splitlines() if line.startswith("| p |"))
  assert "| 0.40 |" in row
  # Naturalness: the policy's row, then the source clips' on its windows.
  natural = md.split("## Gait naturalness")[1].split("##")[0]
  policy = next(x for x in natural.splitlines() if x.startswith("| p | 2 |"))
  clip = next(x for x in natural.splitlines() if x.startswith("| source clips |"))
  assert policy.count("|") == clip.count("|") == 10 and "n/a" not in policy + clip
  names = {p.name for p in write_report(metrics, tmp_path)}
  assert {"push_envelope.png", "naturalness.png", "report.md", "metrics.json"} <= names
  assert "![naturalness.png](naturalness.png)" in (tmp_path / "report.md").read_text()
  assert (
    json.loads((tmp_path / "metrics.json").read_text())["policies"]["p"]["envelope"][
      "survival"
    ][1][0]
    is None
  )


ENTRY = [
  "task",
  "clip",
  "policy",
  "upper_body_dtw",
  "gait_dtw",
  "velocity_rmse",
  "yaw_rate_rmse",
  "steering_rmse",
  "fall_rate",
  "nominal_fall_rate",
  "t_vel",
  "post_disturbance_velocity_error",
  "disturbances",
  "recovered",
  "censored",
  "fell",
  "naturalness",
  "clip_naturalness",
  "per_scenario",
  "per_clip",
  "per_disturbance",
  "envelope",
  "trajectories",
]
"""metrics.json's keys of a policy, in order (`eval/report.py`)."""
ROW = ["group", "name", "scenario", "clip", "replica", "fell", "fall_time_s"]
"""The keys every trajectory row has; measured figures follow where measured."""


def test_metrics_json_keeps_its_format(measured):
  """The results' dataclasses write metrics.json key for key, and read back
  to the same bytes."""
  from mjlab_psm.eval.results import EvalResults

  entry = measured[1].named("G1-Velocity-Vanilla", None, "p.pt").to_json()
  assert list(entry) == ENTRY
  assert list(entry["fall_rate"]) == ["mean", "std", "n", "count", "ci95"]
  assert list(entry["t_vel"]) == ["mean", "std", "n"]
  group = ["trajectories", "upper_body_dtw", "gait_dtw", "velocity_rmse"]
  assert list(entry["per_clip"]["walk1"]) == [*group, "nominal_fall_rate", "fall_rate"]
  push = entry["per_disturbance"]["push_forward"]
  assert list(push) == [
    "fall_rate",
    *ENTRY[ENTRY.index("t_vel") : ENTRY.index("fell") + 1],
  ]
  envelope = ["directions_deg", "impulses_ns", "survival", "trials_per_cell"]
  assert list(entry["envelope"]) == [*envelope, "fell_before_push"]
  rows = {tuple(r) for r in entry["trajectories"]}
  measured_keys = ["velocity_rmse", "yaw_rate_rmse", "steering_rmse"]
  assert rows == {
    (
      *ROW,
      *measured_keys,
      "upper_body_dtw",
      "gait_dtw",
      "naturalness",
      "clip_naturalness",
    ),
    (*ROW, *measured_keys, "naturalness"),  # a scripted schedule: no clip
    tuple(ROW),  # disturbed and envelope rollouts
  }
  results = {"protocol": {"seeds": 2}, "policies": {"p": entry}}
  text = json.dumps(results, indent=1, allow_nan=False)
  again = EvalResults.from_json(json.loads(text)).to_json()
  assert json.dumps(again, indent=1, allow_nan=False) == text


@pytest.mark.parametrize("folder", ["results", "results/seen_subject"])
def test_the_committed_report_is_regenerated_from_its_metrics(folder):
  """The report code reads an older metrics.json (no naturalness, no package
  versions) and writes its report.md again, byte for byte."""
  from pathlib import Path

  from mjlab_psm.eval.report import markdown, read_results

  root = Path(__file__).resolve().parents[2] / folder
  text = (root / "metrics.json").read_text()
  results = read_results(root / "metrics.json")
  assert json.dumps(results.to_json(), indent=1, allow_nan=False) == text
  md = (root / "report.md").read_text()
  figures = [
    line[2:].split("]")[0] for line in md.splitlines() if line.startswith("![")
  ]
  assert markdown(results, figures) == md
