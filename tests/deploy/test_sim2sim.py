"""`mjlab-psm sim2sim`: exported policies walk in plain MuJoCo, and files that
do not describe the robot's policy are refused in one line.

The walking test runs the CLI itself (one process, both policies on one
compiled model): 10 s of a 0.5 m/s forward command after eval's 1 s warm-up,
nominal only, and reads its metrics.json. The refusals run it on copies of
results/policies/vanilla.onnx whose metadata was edited with the `onnx`
package: every per-joint field permuted together (a self-consistent file whose
joint order is not the model's, so not the order the network reads and
writes), the metadata stripped, an unknown joint.
"""

import json
from pathlib import Path

import numpy as np
import onnx
import pytest

from mjlab_psm.cli import main

REPO = Path(__file__).resolve().parents[2]
VANILLA = REPO / "results" / "policies" / "vanilla.onnx"
TRACKING = REPO / "results" / "policies" / "tracking_walk1_subject2.onnx"
FORWARD = 0.5
"""The forward command (m/s)."""
RMSE_BOUND = 0.25
"""Planar velocity RMSE (m/s) each policy must stay under: half the command.
Both walk; a policy fed observations in the wrong order or units falls or
drifts far past it."""
PER_JOINT = ("joint_names", "joint_stiffness", "joint_damping", "default_joint_pos")


def _sim2sim(*args: str) -> None:
  main(["sim2sim", *args])


def test_reference_and_vanilla_walk_forward_without_falling(ref_policy_dir, tmp_path):
  out = tmp_path / "out"
  _sim2sim(
    "--policy",
    f"reference={ref_policy_dir / 'policy.onnx'}",
    "--policy",
    f"vanilla={VANILLA}",
    "--command",
    str(FORWARD),
    "0",
    "0",
    "--duration-s",
    "10",
    "--no-pushes",
    "--out",
    str(out),
  )
  policies = json.loads((out / "metrics.json").read_text())["policies"]
  assert set(policies) == {"reference", "vanilla"}
  for name, entry in policies.items():
    assert entry["falls"] == {"nominal": [0, 1]}, name
    assert entry["nominal_fall_rate"] == 0.0, name
    assert 0.0 < entry["velocity_rmse"] < RMSE_BOUND, (name, entry["velocity_rmse"])
  assert (out / "report.md").read_text().count("MuJoCo (sim2sim)") >= 2


def _edited(tmp_path: Path, name: str, edit) -> Path:
  model = onnx.load(str(VANILLA))
  meta = {p.key: p.value for p in model.metadata_props}
  edit(meta)
  del model.metadata_props[:]
  for key, value in meta.items():
    model.metadata_props.add(key=key, value=value)
  path = tmp_path / f"{name}.onnx"
  onnx.save(model, str(path))
  return path


def _shuffle(meta: dict) -> None:
  order = np.random.default_rng(0).permutation(len(meta["joint_names"].split(",")))
  for key in (*PER_JOINT, "action_scale"):
    values = meta[key].split(",")
    meta[key] = ",".join(values[i] for i in order)


def _rename(meta: dict) -> None:
  meta["joint_names"] = meta["joint_names"].replace("left_knee_joint", "left_knee")


REFUSED = {
  "joints shuffled": (
    _shuffle,
    "joint_names lists the joints out of the model's order",
  ),
  "no metadata": (lambda meta: meta.clear(), "its metadata lacks joint_names"),
  "an unknown joint": (_rename, "the robot model has no joints ['left_knee']"),
}


@pytest.mark.parametrize("case", list(REFUSED))
def test_a_file_that_does_not_describe_the_robot_is_refused(case, tmp_path, capsys):
  edit, message = REFUSED[case]
  path = _edited(tmp_path, case.replace(" ", "_"), edit)
  out = tmp_path / "out"
  with pytest.raises(SystemExit) as exit_info:
    _sim2sim("--policy", str(path), "--out", str(out))
  assert exit_info.value.code == 1
  err = capsys.readouterr().err
  assert err.startswith(f"error: --policy {path}: ") and message in err, err
  assert err.count("\n") == 1
  assert not out.exists()


def test_a_tracking_policy_is_refused_saying_why(tmp_path, capsys):
  out = tmp_path / "out"
  with pytest.raises(SystemExit):
    _sim2sim("--policy", str(TRACKING), "--out", str(out))
  err = capsys.readouterr().err
  assert "a tracking policy" in err and "reference pose" in err, err
  assert err.count("\n") == 1
  assert not out.exists()
