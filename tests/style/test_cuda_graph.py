"""`StyleStateCfg.cuda_graph` on the CPU: off by default, refused with a clear
reason when asked for, and the graphed writers' contract checked on their
eager code.

CUDA graphs need a GPU, which the tests never see (conftest hides it); the
graphed update is checked against the eager one on the device by
`benchmarks/psm_cuda_graph_check.py`.
"""

from functools import partial

import pytest
import torch
from torch.utils._python_dispatch import TorchDispatchMode
from torch.utils._pytree import tree_flatten

from mjlab_psm.features.touchdowns import MIN_SWING
from mjlab_psm.style.cuda_graph import GraphedStep


def _with(**fields):
  def edit(cfg):
    for name, value in fields.items():
      setattr(cfg.commands["psm"], name, value)

  return edit


def test_cuda_graph_on_the_cpu_is_refused(make_env):
  with pytest.raises(ValueError, match="needs a CUDA device, not cpu"):
    make_env("G1-Velocity-PSM", edit=_with(cuda_graph=True))


def test_cuda_graphs_are_off_by_default_on_the_cpu(make_env):
  """The default (None) replays graphs on CUDA only: on the CPU the state and
  r_up run their eager writers."""
  env = make_env("G1-Velocity-PSM", num_envs=2)
  state = env.command_manager.get_term("psm")
  r_up = env.reward_manager.get_term_cfg("style_upper_body").func
  assert state.cfg.cuda_graph is None and state.graphed is False
  assert not isinstance(state._write_all, GraphedStep)
  assert not isinstance(r_up._write, GraphedStep)


def test_graphed_step_refuses_cpu_tensors():
  x = torch.zeros(3)
  with pytest.raises(ValueError, match="CUDA tensors only"):
    GraphedStep(lambda: x.add_(1), state=(x,))


def _same(a: torch.Tensor, b: torch.Tensor) -> bool:
  """Equal, NaN where NaN."""
  return bool(((a == b) | (a.isnan() & b.isnan())).all())


def test_graphed_writers_name_every_tensor_they_write(make_env):
  """`GraphedStep` restores only the tensors it is told a step writes after
  its warm-up runs (three real steps): a tensor written but not named would
  be advanced four times on the first GPU step. Each writer runs eagerly
  here, after a perturbation that makes every output it has move (a new
  twist command, a contact window the roll changes, moved feet, NaN for the
  counters);
  each tensor of the state or the r_up term it changes must be named."""
  env = make_env(
    "G1-Velocity-PSM", num_envs=2, edit=lambda cfg: cfg.curriculum.pop("style")
  )
  action = torch.zeros(env.num_envs, env.action_manager.total_action_dim)
  for _ in range(30):  # 25 steps of history: forecasts and rewards are live
    env.step(action)
  state = env.command_manager.get_term("psm")
  r_up = env.reward_manager.get_term_cfg("style_upper_body").func
  target = state.buffers.forecast[:, state.cfg.forecast_step]
  nan = float("nan")

  def perturb_update():
    b, held = state.buffers, state.buffers.step_state
    env.command_manager.get_command("twist")[:, 0] += 0.2
    b.contacts[:, 0::2], b.contacts[:, 1::2] = True, False
    b.history[1, -1, 0] = nan  # counted, and env 1's forecast invalid
    b.prev_foot_pos[1] += 0.01  # the write sets it to this pose's feet
    # Env 0 stands still: its feet, airborne long enough before, touch down.
    b.contacts[0, -1] = False
    held.air[0], held.count[0] = float(MIN_SWING), 1.0
    held.stride[0] = held.period[0] = 9.0

  def perturb_gait():
    target[0, state.layout.num_upper] = nan

  def perturb_r_up():
    target[0, 0] = nan

  writers = {
    "update": (
      perturb_update,
      partial(state._write_update, None),
      state.buffers.tensors(),
    ),
    "gait": (perturb_gait, state._write_gait_rewards, state.match.tensors()),
    "r_up": (perturb_r_up, r_up._write_reward, r_up._writes()),
  }
  owners = {
    "StyleState": state,
    "StyleState.buffers": state.buffers,
    "StyleState.buffers.step_state": state.buffers.step_state._asdict(),
    "StyleState.match": state.match,
    "style_upper_body": r_up,
  }
  tensors = {
    f"{owner}.{name}": t
    for owner, obj in owners.items()
    for name, t in (obj if isinstance(obj, dict) else vars(obj)).items()
    if isinstance(t, torch.Tensor)
  }
  for writer, (perturb, write, named) in writers.items():
    env.step(action)  # a new pose
    assert state.buffers.forecast_valid[0]  # (env 1's history keeps the update's NaN)
    perturb()
    before = {k: t.clone() for k, t in tensors.items()}
    write()
    changed = {k for k, t in tensors.items() if not _same(before[k], t)}
    named_ids = {id(t) for t in named}
    assert {k for k in changed if id(tensors[k]) not in named_ids} == set(), writer
    unchanged = [
      k for k, t in tensors.items() if id(t) in named_ids and k not in changed
    ]
    assert not unchanged, f"{writer}: perturbation left {unchanged} as they were"


class _ReadStorages(TorchDispatchMode):
  """Storages an op reads that no earlier op under this mode produced: what a
  CUDA graph of the code would read from outside itself."""

  def __init__(self):
    super().__init__()
    self.made: set[int] = set()
    self.read: set[int] = set()

  def __torch_dispatch__(self, func, types, args=(), kwargs=None):
    # `torch.tensor(...)` in the code lifts a constant it made itself.
    seen = self.made if func is torch.ops.aten.lift_fresh.default else self.read
    for x in tree_flatten((args, kwargs or {}))[0]:
      if isinstance(x, torch.Tensor) and _address(x) not in self.made:
        seen.add(_address(x))
    out = func(*args, **(kwargs or {}))
    self.made.update(
      _address(y) for y in tree_flatten(out)[0] if isinstance(y, torch.Tensor)
    )
    return out


def _address(x: torch.Tensor) -> int:
  return x.untyped_storage().data_ptr()


def test_graphed_writers_read_tensors_that_stay_in_place(make_env):
  """A replay reads the addresses its recording read: what each writer reads
  from outside itself must be the same storages step after step, resets
  between them included (time-outs every 35 steps here)."""

  def short(cfg):
    cfg.curriculum.pop("style")
    cfg.episode_length_s = 0.7

  env = make_env("G1-Velocity-PSM", num_envs=2, edit=short)
  state = env.command_manager.get_term("psm")
  r_up = env.reward_manager.get_term_cfg("style_upper_body").func
  writers = {
    "update": partial(state._write_update, None),
    "gait": state._write_gait_rewards,
    "r_up": r_up._write_reward,
  }
  action = torch.zeros(env.num_envs, env.action_manager.total_action_dim)
  reads, resets = [], 0
  for step in range(80):
    _, _, terminated, truncated, _ = env.step(action)
    resets += int(terminated.sum() + truncated.sum())
    if step in (30, 79):
      read = {}
      for name, write in writers.items():
        with _ReadStorages() as mode:
          write()
        read[name] = mode.read
      reads.append(read)
  assert resets > 0, "no reset between the two looks"
  for name in writers:
    assert reads[0][name], name
    assert reads[0][name] == reads[1][name], name
