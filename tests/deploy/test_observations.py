"""sim2sim's observation vector is mjlab's for the same state.

A G1-Velocity-Vanilla env on Warp's CPU backend walks under its exported
policy; at every step its state (qpos, qvel), last action, command and encoder
bias are copied into the plain-MuJoCo plant, and the vector sim2sim builds
from MjData alone is compared with the actor observation mjlab's manager built.
The foot contact flags mjlab observes are those of the last physics substep's
contact pass (`mjlab_psm.deploy.plant`): the state before that substep is
recorded too, as the env's simulator is about to step, and the plant's flags
are taken from it.
"""

from pathlib import Path

import mujoco
import numpy as np
import pytest
import torch

from mjlab_psm.deploy.contract import PolicyContract
from mjlab_psm.deploy.observations import Inputs, ObservationBuilder
from mjlab_psm.deploy.plant import Plant

REPO = Path(__file__).resolve().parents[2]
TASK = "G1-Velocity-Vanilla"
VANILLA = REPO / "results" / "policies" / "vanilla.onnx"
TOLERANCE = 1e-5


@pytest.fixture(scope="module")
def walking_env():
  from mjlab_psm.eval.env import EvalEnv

  env = EvalEnv(TASK, 1, "cpu", seed=3)
  yield env
  env.close()


def _put(plant: Plant, qpos: np.ndarray, qvel: np.ndarray) -> None:
  plant.data.qpos[:] = qpos
  plant.data.qvel[:] = qvel
  mujoco.mj_forward(plant.model, plant.data)


def test_observation_equals_mjlabs_for_the_same_state(walking_env, monkeypatch):
  from mjlab_psm.eval.policies import PolicySpec, load_policy

  env = walking_env
  contract = PolicyContract.load(VANILLA)
  plant = Plant(contract, TASK)
  builder = ObservationBuilder(plant, contract)
  policy = load_policy(PolicySpec.parse(f"v={TASK}:{VANILLA}"), env)
  bias = env.robot.data.encoder_bias[0].cpu().numpy().astype(np.float64)
  assert np.abs(bias).max() > 1e-4  # the env's startup randomisation is on
  sim = env.env.sim
  before: dict[str, np.ndarray] = {}
  substep = sim.step

  def recording_substep() -> None:
    before["qpos"] = sim.data.qpos[0].cpu().numpy().copy()
    before["qvel"] = sim.data.qvel[0].cpu().numpy().copy()
    substep()

  monkeypatch.setattr(sim, "step", recording_substep)
  env.vec.reset()
  env.set_command(torch.tensor([[0.6, 0.0, 0.2]]))
  obs = env.vec.get_observations()
  worst, contacts = 0.0, set()
  for _ in range(80):
    with torch.inference_mode():
      action = policy(obs)
    obs, *_ = env.vec.step(action)
    _put(plant, before["qpos"], before["qvel"])
    flags = plant.touching()
    _put(plant, sim.data.qpos[0].cpu().numpy(), sim.data.qvel[0].cpu().numpy())
    plant.foot_contact = flags
    inputs = Inputs(
      env.command[0].cpu().numpy().astype(np.float64),
      env.env.action_manager.action[0].cpu().numpy().astype(np.float64),
      bias,
    )
    mine = builder(inputs)
    theirs = obs["actor"][0].cpu().numpy()
    assert mine.shape == theirs.shape == (contract.obs_dim,)
    worst = max(worst, float(np.abs(mine - theirs).max()))
    contacts.add(tuple(flags))
  assert worst < TOLERANCE, f"largest difference {worst:.2e}"
  assert len(contacts) > 1  # the feet lifted and landed: contact flags were compared
