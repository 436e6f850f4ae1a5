"""Rank safety of the PSM state (multi-GPU training runs one env per rank).

Each rank builds its own env on its own device; nothing of PSM's may live at
module level or on a device other than the env's. On CPU we check that every
tensor of the state and of its predictor sits on the env's device, and that two
envs in one process share no state.
"""

import torch


def _tensors(state):
  """Every tensor of the state: its own, its buffers' and its match buffers'."""
  own = {k: v for k, v in vars(state).items() if isinstance(v, torch.Tensor)}
  return own | state.buffers.named_tensors() | state.match.named_tensors()


def test_state_and_predictor_live_on_the_env_device(make_env):
  env = make_env("G1-Velocity-PSM", num_envs=2)
  state = env.command_manager.get_term("psm")
  device = torch.device(env.device)
  tensors = _tensors(state)
  assert {"history", "contacts", "forecast", "cues"} <= set(tensors)
  for name, t in tensors.items():
    assert t.device == device, name
  for name, t in list(state.predictor.named_buffers()) + list(
    state.predictor.named_parameters()
  ):
    assert t.device == device, name


def test_two_envs_share_no_state(make_env):
  a = make_env("G1-Velocity-PSM", num_envs=2)
  b = make_env("G1-Velocity-PSM", num_envs=2)
  sa, sb = a.command_manager.get_term("psm"), b.command_manager.get_term("psm")
  assert sa.predictor is not sb.predictor
  for name, t in _tensors(sa).items():
    assert t.data_ptr() != _tensors(sb)[name].data_ptr(), name
  before = sb.buffers.history.clone()
  for _ in range(3):
    a.step(torch.zeros(2, a.action_manager.total_action_dim))
  assert torch.equal(sb.buffers.history, before)
