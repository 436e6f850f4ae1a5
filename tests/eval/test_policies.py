"""Policy specs, loading .pt / .onnx / zero, and the observation-size check."""

from pathlib import Path

import pytest
import torch

from mjlab_psm.eval.env import EvalEnv, EvalError
from mjlab_psm.eval.policies import PolicySpec, load_policy, trained_tasks


def test_parse(ref_policy_dir, stock_task):
  pt = ref_policy_dir / "model_1300.pt"
  assert PolicySpec.parse(f"a={pt}") == PolicySpec("a", "G1-Velocity-Vanilla", pt)
  assert PolicySpec.parse(f"a={stock_task}:{pt}").task == stock_task
  assert PolicySpec.parse("z=zero") == PolicySpec("z", "G1-Velocity-Vanilla", None)
  with pytest.raises(EvalError, match="NAME="):
    PolicySpec.parse(str(pt))
  with pytest.raises(EvalError, match="unknown task 'Nope'"):
    PolicySpec.parse(f"a=Nope:{pt}")
  with pytest.raises(FileNotFoundError, match="no such file"):
    PolicySpec.parse(f"a={pt.with_name('missing.pt')}")
  with pytest.raises(EvalError, match="neither"):
    PolicySpec.parse(f"a={ref_policy_dir / 'README.md'}")


def test_trained_tasks_are_found_from_the_run_files(ref_policy_dir, stock_task):
  assert trained_tasks(ref_policy_dir / "model_1300.pt") == [stock_task]
  assert stock_task in trained_tasks(ref_policy_dir / "policy.onnx")


def test_onnx_and_checkpoint_act_alike(stock_env, ref_policy_dir, stock_task):
  pt = load_policy(
    PolicySpec("pt", stock_task, ref_policy_dir / "model_1300.pt"), stock_env
  )
  onnx = load_policy(
    PolicySpec("ox", stock_task, ref_policy_dir / "policy.onnx"), stock_env
  )
  zero = load_policy(PolicySpec("z", stock_task, None), stock_env)
  stock_env.vec.reset()
  obs = stock_env.vec.get_observations()
  with torch.inference_mode():
    a = pt(obs)
  assert a.shape == (2, 29) and a.abs().max() > 0.01
  torch.testing.assert_close(onnx(obs), a, atol=1e-4, rtol=1e-4)
  assert not zero(obs).any()


def test_stochastic_actions_scatter_at_the_checkpoints_std(
  stock_env, ref_policy_dir, stock_task
):
  """Sampled actions differ call to call around the deterministic ones, by
  the checkpoint's std; an ONNX export or zero actions, with none, are refused."""
  path = ref_policy_dir / "model_1300.pt"
  mean = load_policy(PolicySpec("pt", stock_task, path), stock_env)
  sample = load_policy(PolicySpec("pt", stock_task, path), stock_env, stochastic=True)
  std = torch.load(path, map_location="cpu")["actor_state_dict"][
    "distribution.std_param"
  ]
  stock_env.vec.reset()
  obs = stock_env.vec.get_observations()
  with torch.inference_mode():
    a, b = sample(obs), sample(obs)
    noise = torch.stack([sample(obs) - mean(obs) for _ in range(200)])
  assert not torch.equal(a, b)
  torch.testing.assert_close(noise.std((0, 1)), std, rtol=0.15, atol=0.0)
  for what in (ref_policy_dir / "policy.onnx", None):
    with pytest.raises(EvalError, match="only a checkpoint has action noise"):
      load_policy(PolicySpec("x", stock_task, what), stock_env, stochastic=True)


def test_an_observation_mismatch_names_the_expected_task(ref_policy_dir, stock_task):
  env = EvalEnv("G1-Velocity-Vanilla", num_envs=1, device="cpu")
  try:
    spec = PolicySpec.parse(f"ref={ref_policy_dir / 'model_1300.pt'}")
    with pytest.raises(EvalError) as err:
      load_policy(spec, env)
  finally:
    env.close()
  msg = str(err.value)
  print(msg)
  assert "takes 99 observations" in msg and "gives its actor 101" in msg
  assert "foot_contact 2" in msg and f"trained on {stock_task}" in msg


def test_a_vanilla_checkpoint_given_as_psm_is_flagged(capsys):
  """Same actor inputs, so it runs; the narrower critic earns a warning."""
  vanilla = Path(__file__).resolve().parents[2] / "results" / "policies" / "vanilla.pt"
  for task, warned in (("G1-Velocity-PSM", True), ("G1-Velocity-Vanilla", False)):
    env = EvalEnv(task, num_envs=1, device="cpu")
    try:
      load_policy(PolicySpec.parse(f"v={task}:{vanilla}"), env)
    finally:
      env.close()
    err = capsys.readouterr().err
    assert ("its critic takes" in err) == warned, (task, err)
