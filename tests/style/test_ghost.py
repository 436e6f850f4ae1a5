"""The style ghost: off by default, PSM configs only, posed at StyleState's target."""

import mujoco
import numpy as np
import pytest
import torch
from mjlab.tasks.registry import load_env_cfg
from mjlab.viewer.native.visualizer import MujocoNativeDebugVisualizer

from mjlab_psm.constants import HISTORY_LEN
from mjlab_psm.mjlab_cli import GHOST_FLAG, style_ghost_args
from mjlab_psm.style.ghost import GHOST, add_style_ghost, with_style_ghost


def test_off_by_default_and_only_for_tasks_with_psm_terms():
  assert GHOST not in load_env_cfg("G1-Velocity-PSM", play=True).commands
  cfg = with_style_ghost(load_env_cfg)("G1-Velocity-PSM", play=True)
  assert cfg.commands[GHOST].state_name == "psm"
  with pytest.raises(ValueError, match="StyleStateCfg"):
    add_style_ghost(load_env_cfg("G1-Velocity-Vanilla", play=True))


def test_play_flag_adds_the_ghost_to_psm_tasks_only():
  import mjlab.scripts.play as play

  load = play.load_env_cfg
  with pytest.raises(SystemExit, match="style-ghost: task 'G1-Velocity-Vanilla'"):
    style_ghost_args(play, ["G1-Velocity-Vanilla", GHOST_FLAG])
  assert play.load_env_cfg is load  # left as it was
  try:
    args = style_ghost_args(play, ["G1-Velocity-PSM", GHOST_FLAG, "--agent", "zero"])
    assert args == ["G1-Velocity-PSM", "--agent", "zero"]
    assert GHOST in play.load_env_cfg("G1-Velocity-PSM", play=True).commands
  finally:
    play.load_env_cfg = load


@pytest.fixture(scope="module")
def env(make_env):
  return make_env("G1-Velocity-PSM", num_envs=2, play=True, edit=add_style_ghost)


def test_ghost_joints_are_the_style_target_at_each_step(env):
  ghost = env.command_manager.get_term(GHOST)
  state = env.command_manager.get_term("psm")
  robot = env.scene["robot"]
  upper = ghost.state.reads.upper_joint_ids
  lower = sorted(set(range(robot.num_joints)) - set(upper))
  model = env.sim.mj_model
  scene = mujoco.MjvScene(model, maxgeom=1000)
  color = np.array(env.cfg.commands[GHOST].color[:3], dtype=np.float32)
  actions = torch.zeros(env.num_envs, env.action_manager.total_action_dim)
  env.reset()
  seen = set()
  for step in range(HISTORY_LEN + 5):
    env.step(actions)
    joints = ghost.command
    valid = state.buffers.forecast_valid.clone()
    seen |= set(valid.tolist())
    target = state.command[:, : state.layout.num_upper]
    own = robot.data.joint_pos
    expected = torch.where(valid[:, None], target, own[:, upper])
    assert torch.equal(joints[:, upper], expected), f"step {step}"
    assert torch.equal(joints[:, lower], own[:, lower]), f"step {step}"
    qpos = ghost.qpos(0)
    q_adr = robot.indexing.joint_q_adr.cpu().numpy()
    np.testing.assert_array_equal(qpos[q_adr], joints[0].cpu().numpy())
    beside = qpos[:2] - robot.data.root_link_pos_w[0, :2].cpu().numpy()
    assert np.linalg.norm(beside) == pytest.approx(0.8, abs=1e-5)
    scene.ngeom = 0
    ghost.debug_vis(MujocoNativeDebugVisualizer(scene, model, env_idx=0))
    drawn = [scene.geoms[i] for i in range(scene.ngeom)]
    assert bool(drawn) == bool(valid[0]), f"step {step}"
    assert all(np.allclose(g.rgba[:3], color) for g in drawn)
  assert seen == {False, True}
