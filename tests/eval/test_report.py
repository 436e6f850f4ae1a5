"""End to end through the CLI: the reference policy and the zero policy, small batch.

One held-out clip window of 3 s, its pushed twin (one forward push) and a 2 x 2
push envelope, one replica: about a minute on two CPU cores.
"""

import json

import pytest

from mjlab_psm.cli import main

KEYS = ("upper_body_dtw", "gait_dtw", "velocity_rmse", "fall_rate", "t_vel")


@pytest.fixture(scope="session")
def report(tmp_path_factory, shared_clips_dir, ref_policy_dir, stock_task):
  out = tmp_path_factory.mktemp("eval")
  main(
    [
      "eval",
      "--policy",
      f"ref={stock_task}:{ref_policy_dir / 'model_1300.pt'}",
      "--policy",
      f"zero={stock_task}:zero",
      "--clips",
      str(shared_clips_dir),
      "--clip-names",
      "walk1_subject2",
      "--out",
      str(out),
      "--max-windows",
      "1",
      "--duration-s",
      "3",
      "--seeds",
      "1",
      "--envelope",
      "small",
      "--no-scripted",
      "--num-envs",
      "6",
    ]
  )
  return out, json.loads((out / "metrics.json").read_text())


def test_report_is_written(report):
  out, metrics = report
  assert set(metrics["policies"]) == {"ref", "zero"}
  for entry in metrics["policies"].values():
    for key in KEYS:
      assert set(entry[key]) >= {"mean", "std"}
    assert entry["per_scenario"] and entry["envelope"]["survival"]
  ref = metrics["policies"]["ref"]
  assert ref["upper_body_dtw"]["mean"] > 0 and ref["gait_dtw"]["mean"] > 0
  assert 0 < ref["velocity_rmse"]["mean"] < 0.5
  assert list(ref["per_disturbance"]) == ["push_forward"]
  md = (out / "report.md").read_text()
  assert "| ref | Mjlab-Velocity-Flat-Unitree-G1 |" in md and "| zero |" in md
  # The same policies repeat digit for digit only on the same packages.
  from importlib.metadata import version

  versions = metrics["protocol"]["versions"]
  assert versions["mujoco"] == version("mujoco") and versions["torch"]
  assert f"mujoco-warp {version('mujoco-warp')}" in md
  # Naturalness: the reference policy walks its one window, zero actions fall.
  assert ref["naturalness"]["step_frequency"]["n"] == 1
  assert ref["naturalness"]["step_frequency"]["mean"] > 0.3
  assert ref["clip_naturalness"]["step_length"]["mean"] > 0.1
  assert metrics["policies"]["zero"]["naturalness"]["step_length"]["n"] == 0
  natural = md.split("## Gait naturalness")[1].split("##")[0]
  assert "| ref | 1 |" in natural and "| zero | 0 | n/a |" in natural
  # The policies ran different windows to the end: a source row for each.
  assert "| source clips (ref) | 1 |" in natural
  assert "| source clips (zero) | 0 | n/a |" in natural
  for name in ("style_velocity", "disturbances", "push_envelope", "naturalness"):
    png = (out / f"{name}.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000


def test_doing_nothing_falls_far_more_often(report):
  _, metrics = report
  ref, zero = metrics["policies"]["ref"], metrics["policies"]["zero"]
  print(
    f"fall rate: ref {ref['fall_rate']['mean']}%, zero {zero['fall_rate']['mean']}%"
  )
  assert ref["fall_rate"]["mean"] == 0.0 and zero["fall_rate"]["mean"] == 100.0
  # The envelope: the reference policy withstands 30 N s; zero actions nothing.
  assert [row[0] for row in ref["envelope"]["survival"]] == [100.0, 100.0]
  assert not any(map(any, zero["envelope"]["survival"]))


def test_bad_input_is_reported_not_raised(
  tmp_path, capsys, ref_policy_dir, shared_clips_dir
):
  pt = ref_policy_dir / "model_1300.pt"
  clips = str(shared_clips_dir)
  cases = [
    (["--policy", f"a={pt}", "--clips", str(tmp_path / "none")], "no such file or dir"),
    (["--policy", f"a={tmp_path / 'x.pt'}", "--clips", str(tmp_path)], "no such file"),
    (["--policy", f"a=Nope:{pt}", "--clips", clips], "unknown task 'Nope'"),
    # An empty report would replace the metrics in --out.
    (["--clips", str(tmp_path)], "no --policy given"),
    (["--policy", f"a={pt}", "--clips", str(tmp_path), "--seeds", "0"], ">= 1"),
  ]
  for args, message in cases:
    with pytest.raises(SystemExit) as ex:
      main(["eval", *args, "--out", str(tmp_path / "out")])
    assert ex.value.code == 1
    assert message in capsys.readouterr().err
  assert not (tmp_path / "out").exists()
  (tmp_path / "file").write_text("")
  with pytest.raises(SystemExit):
    main(
      [
        "eval",
        "--policy",
        f"a={pt}",
        "--clips",
        clips,
        "--out",
        str(tmp_path / "file"),
      ]
    )
  assert "is not a directory" in capsys.readouterr().err


def test_figures_when_every_policy_fell(report, tmp_path):
  """Early checkpoints fall everywhere: no DTW to plot must not break the report."""
  from mjlab_psm.eval.figures import write_figures
  from mjlab_psm.eval.results import PolicyResult

  _, metrics = report
  only_fallen = {"zero": PolicyResult.from_json(metrics["policies"]["zero"])}
  paths = write_figures(only_fallen, tmp_path)
  assert paths and all(p.exists() and p.stat().st_size > 0 for p in paths)


def test_whiskers_stay_non_negative():
  """Every plotted figure is non-negative: a wide std must not draw a negative
  recovery time or fall rate."""
  import matplotlib.pyplot as plt

  from mjlab_psm.eval.figures import _bars
  from mjlab_psm.eval.results import Stat

  fig, ax = plt.subplots()
  policies = {"a": {"x": Stat(0.2, 0.5, 2)}, "b": {"x": Stat(1.0, 0.1, 2)}}
  _bars(ax, ["x"], policies, lambda e, g: e[g])
  lows = [seg[:, 1].min() for c in ax.collections for seg in c.get_segments()]
  plt.close(fig)
  assert len(lows) == 2 and min(lows) == pytest.approx(0.0)
  assert max(lows) == pytest.approx(0.9)


def test_a_bad_policy_is_refused_before_any_rollout(ref_policy_dir, monkeypatch):
  """The stock policy (99 inputs) given as Vanilla (101): refused before the
  zero policy listed first runs a single rollout."""
  from mjlab_psm.eval import run as rep
  from mjlab_psm.eval.env import EvalError
  from mjlab_psm.eval.protocol import ProtocolCfg
  from mjlab_psm.eval.schedules import scripted_schedules

  calls = []
  real = rep.run_rollouts
  monkeypatch.setattr(
    rep, "run_rollouts", lambda *a, **k: calls.append(1) or real(*a, **k)
  )
  pt = ref_policy_dir / "model_1300.pt"
  cfg = ProtocolCfg(duration_s=2.0, seeds=1, envelope="none")
  with pytest.raises(EvalError, match="takes 99 observations"):
    rep.evaluate(
      ["zero=zero", f"stock=G1-Velocity-Vanilla:{pt}"],
      scripted_schedules(2.0)[:1],
      cfg,
      progress=False,
    )
  assert calls == []
