"""`mjlab train ...` from the installed package writes checkpoints and ONNX policies."""

import json
import os
import shutil
import subprocess

import onnx
import pytest

from mjlab_psm.constants import BUNDLED_PREDICTOR

pytestmark = pytest.mark.slow


def _train(task: str, cwd) -> dict:
  exe = shutil.which("mjlab")
  assert exe, "the `mjlab` console script of mjlab-psm is not installed"
  env = {**os.environ, "CUDA_VISIBLE_DEVICES": "", "MJLAB_WARP_QUIET": "1"}
  cmd = [exe, "train", task, "--env.scene.num-envs", "4", "--agent.max-iterations", "2"]
  out = subprocess.run(
    cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=900
  )
  assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
  (run,) = [p for p in (cwd / "logs" / "rsl_rl").glob("*/*") if p.is_dir()]
  # `mjlab train` says what it wrote, as `mjlab-psm train` does.
  written = run.relative_to(cwd)
  assert f"wrote {written}/" in out.stdout
  assert f"replay it: mjlab play {task} --checkpoint-file {written}/" in out.stdout
  checkpoints = sorted(run.glob("model_*.pt"))
  onnx_files = sorted(run.glob("*.onnx"))
  assert checkpoints and onnx_files, f"nothing written in {run}"
  model = onnx.load(str(onnx_files[0]))
  return {
    "checkpoint": checkpoints[-1],
    "inputs": [(i.name, str(i.type)) for i in model.graph.input],
    "outputs": [(o.name, str(o.type)) for o in model.graph.output],
    "metadata": {p.key: p.value for p in model.metadata_props},
  }


@pytest.fixture(scope="module")
def exports(tmp_path_factory):
  return {
    task: _train(task, tmp_path_factory.mktemp(task))
    for task in ("G1-Velocity-Vanilla", "G1-Velocity-PSM")
  }


def test_psm_and_vanilla_export_the_same_interface(exports):
  vanilla, psm = exports["G1-Velocity-Vanilla"], exports["G1-Velocity-PSM"]
  assert psm["inputs"] == vanilla["inputs"]
  assert psm["outputs"] == vanilla["outputs"]
  assert set(psm["metadata"]) == set(vanilla["metadata"])
  for key in ("observation_names", "joint_names", "action_scale", "command_names"):
    assert psm["metadata"][key] == vanilla["metadata"][key], key
  assert "psm" not in json.dumps(psm["metadata"]["command_names"])


def test_training_resumes_from_a_carried_checkpoint(exports, run_psm, tmp_path):
  """The documented continuation: `mjlab-psm train --resume-from model_N.pt`,
  here on a given predictor file (a run keeps the predictor it started with)."""
  from mjlab_psm.constants import bundled_predictor_path

  ckpt = exports["G1-Velocity-PSM"]["checkpoint"]
  predictor = tmp_path / "predictor_v1.pt"
  shutil.copy(bundled_predictor_path(), predictor)
  train = ("train", "--num-envs", "4", "--iterations", "2")
  out = run_psm(
    *train, "--resume-from", str(ckpt), "--predictor", str(predictor), cwd=tmp_path
  )
  assert "Loading model checkpoint" in out.stdout
  runs = [p for p in (tmp_path / "logs" / "rsl_rl" / "g1_velocity_psm").iterdir()]
  new = [p for p in runs if not p.name.startswith("resumed_")]
  assert len(new) == 1
  done = int(ckpt.stem.split("_")[1])
  saved = sorted(p.name for p in new[0].glob("model_*.pt"))
  assert any(int(n[6:-3]) > done for n in saved), (ckpt, saved)
  (env_yaml,) = new[0].rglob("env.yaml")
  assert f"predictor_path: {predictor}" in env_yaml.read_text()
  # The copy is the same predictor: same record but for the file's name.
  record = _predictor_record(sorted(new[0].glob("model_*.pt"))[-1])
  assert record == {**_predictor_record(ckpt), "file": predictor.name}


def _predictor_record(checkpoint) -> dict:
  import torch

  return torch.load(checkpoint, map_location="cpu", weights_only=False)["infos"][
    "psm_predictor"
  ]


def test_a_run_continues_only_on_the_predictor_it_started_with(
  exports, run_psm, tmp_path
):
  """Checkpoints record their predictor (`style.provenance`): another file is
  refused before any env is built, and a checkpoint that records none
  continues only on a predictor named with --predictor."""
  import hashlib

  import torch

  from mjlab_psm.constants import LAFAN1_PREDICTOR, bundled_predictor_path

  ckpt = exports["G1-Velocity-PSM"]["checkpoint"]
  record = _predictor_record(ckpt)
  sha = hashlib.sha256(bundled_predictor_path().read_bytes()).hexdigest()
  assert record == {"file": BUNDLED_PREDICTOR, "sha256": sha}
  train = ("train", "--num-envs", "2", "--iterations", "1")
  other = bundled_predictor_path(LAFAN1_PREDICTOR)
  resume = ("--resume-from", str(ckpt), "--predictor", str(other))
  out = run_psm(*train, *resume, cwd=tmp_path, ok=False)
  assert out.returncode == 1, out.stderr[-2000:]
  assert (
    f"was trained on predictor {BUNDLED_PREDICTOR} (sha256 {sha[:12]}, "
    f"packaged as {bundled_predictor_path()}), this run loads {LAFAN1_PREDICTOR}"
  ) in out.stderr
  assert not (tmp_path / "logs").exists()
  state = torch.load(ckpt, map_location="cpu", weights_only=False)
  del state["infos"]["psm_predictor"]
  torch.save(state, unrecorded := tmp_path / ckpt.name)
  out = run_psm(*train, "--resume-from", str(unrecorded), cwd=tmp_path, ok=False)
  assert out.returncode == 1, out.stderr[-2000:]
  assert "does not record its predictor" in out.stderr
  assert f"assets/{LAFAN1_PREDICTOR}" in out.stderr


def test_predictor_flag_is_refused_without_style_terms(run_psm, tmp_path):
  from mjlab_psm.constants import bundled_predictor_path

  predictor = tmp_path / "p.pt"
  shutil.copy(bundled_predictor_path(), predictor)
  train = ("train", "--task", "G1-Velocity-Vanilla", "--predictor", str(predictor))
  out = run_psm(*train, cwd=tmp_path, ok=False)
  assert out.returncode != 0 and "has no PSM style terms" in out.stderr
  train = ("train", "--predictor", str(tmp_path / "missing.pt"))
  out = run_psm(*train, cwd=tmp_path, ok=False)
  assert out.returncode != 0 and "no such file" in out.stderr


def test_a_bad_predictor_is_refused_before_the_env_is_built(run_psm, tmp_path):
  predictor = tmp_path / "p.pt"
  predictor.write_bytes(b"")
  out = run_psm("train", "--predictor", str(predictor), cwd=tmp_path, ok=False)
  assert out.returncode == 1
  assert out.stderr == (
    f"error: {predictor}: not a readable predictor file, neither TorchScript nor "
    "a state dict (corrupt or truncated?): File is not a zip file\n"
  )
  assert "Training with" not in out.stdout and not (tmp_path / "logs").exists()


def test_train_says_what_it_wrote_and_how_to_replay_it(run_psm, tmp_path):
  train = ("train", "--num-envs", "2", "--iterations", "1")
  lines = run_psm(*train, cwd=tmp_path).stdout.splitlines()
  (run,) = (tmp_path / "logs" / "rsl_rl" / "g1_velocity_psm").iterdir()
  written = {
    "checkpoint": run / "model_0.pt",
    "ONNX policy": run / f"{run.name}.onnx",
  }
  start = lines.index(f"wrote {run.relative_to(tmp_path)}/")
  report = dict(line.strip().split("  ", 1) for line in lines[start + 1 : start + 4])
  for what, path in written.items():
    assert path.is_file() and report[what].strip() == str(path.relative_to(tmp_path))
  assert report["TensorBoard"].strip().startswith("tensorboard --logdir logs/rsl_rl/")
  assert any(run.glob("events.out.tfevents.*"))
  checkpoint = written["checkpoint"].relative_to(tmp_path)
  assert lines[start + 4] == (
    f"replay it: mjlab play G1-Velocity-PSM --checkpoint-file {checkpoint}"
  )


def test_psm_forks_from_a_vanilla_checkpoint(exports, run_psm, tmp_path):
  """`--fork-from`: PSM continues a Vanilla run; the widened critic keeps its values."""
  import torch
  from rsl_rl.modules.normalization import EmpiricalNormalization

  from mjlab_psm.tasks.fork import widen_critic

  ckpt = exports["G1-Velocity-Vanilla"]["checkpoint"]
  state = torch.load(ckpt, map_location="cpu", weights_only=False)
  wide = widen_critic(state, 25)
  old, new = state["critic_state_dict"], wide["critic_state_dict"]
  assert new["mlp.0.weight"].shape[1] == old["mlp.0.weight"].shape[1] + 25
  # Same first-layer pre-activations whatever the 25 new inputs hold.
  x = torch.randn(64, old["mlp.0.weight"].shape[1])
  extra = 10 * torch.randn(64, 25)

  def first_layer(sd, inputs):
    norm = EmpiricalNormalization(inputs.shape[1])
    norm.load_state_dict({k[15:]: v for k, v in sd.items() if k.startswith("obs_norm")})
    norm.eval()
    return norm(inputs) @ sd["mlp.0.weight"].T + sd["mlp.0.bias"]

  torch.testing.assert_close(
    first_layer(new, torch.cat([x, extra], 1)), first_layer(old, x)
  )
  with pytest.raises(ValueError, match="positive"):
    widen_critic(state, 0)
  # The published checkpoints are slim (no Adam moments): they fork too.
  from mjlab_psm.tasks.export import slim_checkpoint

  slim = torch.load(slim_checkpoint(ckpt, tmp_path / "slim.pt"), weights_only=False)
  wide_slim = widen_critic(slim, 25)
  assert wide_slim["optimizer_state_dict"]["state"] == {}
  torch.testing.assert_close(
    wide_slim["critic_state_dict"]["mlp.0.weight"], new["mlp.0.weight"]
  )

  train = ("train", "--num-envs", "4", "--iterations", "2", "--fork-from", str(ckpt))
  out = run_psm(*train, cwd=tmp_path)
  assert "Loading model checkpoint" in out.stdout
  # The fork starts the PSM run's predictor record.
  runs = (tmp_path / "logs" / "rsl_rl" / "g1_velocity_psm").iterdir()
  (run,) = [p for p in runs if not p.name.startswith("forked_")]
  record = _predictor_record(sorted(run.glob("model_*.pt"))[-1])
  assert record["file"] == BUNDLED_PREDICTOR
  out = run_psm(*train, "--task", "G1-Velocity-Vanilla", cwd=tmp_path, ok=False)
  assert out.returncode != 0 and "has no style target" in out.stderr
  # Resuming (not forking) Vanilla as PSM: the narrower critic is named, with the fix.
  train = ("train", "--num-envs", "2", "--iterations", "1", "--resume-from", str(ckpt))
  out = run_psm(*train, cwd=tmp_path, ok=False)
  assert out.returncode == 1, out.stderr[-2000:]
  assert "do not fit" in out.stderr and "--fork-from" in out.stderr


def test_export_writes_the_runners_onnx(exports, run_psm, tmp_path):
  """`mjlab-psm export`: a checkpoint alone becomes the policy the runner wrote."""
  import numpy as np
  import onnxruntime as ort

  ckpt = exports["G1-Velocity-PSM"]["checkpoint"]
  out = tmp_path / "psm.onnx"
  slim = tmp_path / "slim.pt"
  run_psm(
    "export",
    "--checkpoint",
    str(ckpt),
    "--out",
    str(out),
    "--slim-checkpoint",
    str(slim),
  )
  ours = onnx.load(str(out))
  meta = {p.key: p.value for p in ours.metadata_props}
  for key in ("observation_names", "joint_names", "action_scale", "command_names"):
    assert meta[key] == exports["G1-Velocity-PSM"]["metadata"][key], key
  (runners,) = ckpt.parent.glob("*.onnx")
  x = np.random.default_rng(0).normal(
    size=(1, ours.graph.input[0].type.tensor_type.shape.dim[1].dim_value)
  )
  x = x.astype(np.float32)
  outputs = [
    ort.InferenceSession(str(f), providers=["CPUExecutionProvider"]).run(
      None, {"obs": x}
    )[0]
    for f in (out, runners)
  ]
  np.testing.assert_allclose(outputs[0], outputs[1], atol=1e-6)

  # The slim checkpoint is a third of the size and still resumes.
  assert slim.stat().st_size < 0.5 * ckpt.stat().st_size
  train = ("train", "--num-envs", "4", "--iterations", "1")
  run = run_psm(*train, "--resume-from", str(slim), cwd=tmp_path)
  assert "Loading model checkpoint" in run.stdout


def test_sigterm_saves_the_newest_iteration(tmp_path):
  """`timeout` ends a device chunk with SIGTERM: the run saves the iteration it
  had reached (not only the last periodic checkpoint), step counter included."""
  import signal
  import time

  import torch

  exe = shutil.which("mjlab-psm")
  assert exe, "the `mjlab-psm` console script is not installed"
  env = {**os.environ, "CUDA_VISIBLE_DEVICES": "", "MJLAB_WARP_QUIET": "1"}
  env["PYTHONUNBUFFERED"] = "1"  # see iteration 4 when it is printed
  cmd = [exe, "train", "--task", "G1-Velocity-Vanilla", "--num-envs", "4"]
  cmd += ["--iterations", "1000", "--save-interval", "1000", "--device", "cpu"]
  log = tmp_path / "stdout.log"
  with open(log, "w") as out:
    proc = subprocess.Popen(cmd, cwd=tmp_path, env=env, stdout=out, stderr=out)
    deadline = time.monotonic() + 600
    while "Learning iteration 4/" not in log.read_text():
      assert proc.poll() is None and time.monotonic() < deadline, log.read_text()[
        -3000:
      ]
      time.sleep(0.5)
    proc.send_signal(signal.SIGTERM)
    try:
      code = proc.wait(timeout=300)
    except subprocess.TimeoutExpired:
      proc.kill()
      pytest.fail("no exit 300 s after SIGTERM:\n" + log.read_text()[-3000:])
    assert code == 128 + signal.SIGTERM, log.read_text()[-3000:]
  saved = sorted(tmp_path.glob("logs/rsl_rl/*/*/model_*.pt"), key=os.path.getmtime)
  assert [p.name for p in saved[:1]] == ["model_0.pt"]  # the periodic save
  last = torch.load(saved[-1], map_location="cpu", weights_only=False)
  assert saved[-1].name == f"model_{last['iter']}.pt" and last["iter"] >= 3
  steps = last["infos"]["env_state"]["common_step_counter"]
  assert steps >= 24 * (last["iter"] + 1)  # the curriculum's clock comes along
  assert "stopped by SIGTERM" in log.read_text()
