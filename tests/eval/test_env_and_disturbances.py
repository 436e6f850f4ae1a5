"""The evaluation env config, the push schedule and the disturbance model."""

import math

import numpy as np
import pytest
import torch
from mjlab.utils.lab_api.math import quat_apply_inverse, yaw_quat

from mjlab_psm.eval.disturbances import (
  EnvelopeGrid,
  apply_disturbances,
  robot_mass,
  standard_schedule,
)
from mjlab_psm.eval.env import EvalError, eval_env_cfg


def test_eval_cfg_leaves_the_command_to_the_rollout(stock_task):
  cfg, limits = eval_env_cfg(stock_task, num_envs=4, seed=3)
  assert cfg.scene.num_envs == 4 and cfg.seed == 3
  assert all(e.mode not in ("interval", "step") for e in cfg.events.values())
  twist = cfg.commands["twist"]
  assert twist.resampling_time_range[0] >= 1e9 and not twist.heading_command
  assert twist.rel_standing_envs == 0.0 and twist.ranges.lin_vel_x == (0.0, 0.0)
  # The play config's ranges survive as the clamp limits.
  assert limits.lin_vel_x == (-1.5, 2.0) and limits.ang_vel_z == (-0.7, 0.7)
  clamped = limits.clamp(np.array([[3.0, -2.0, 1.0], [0.5, 0.1, -0.2]]))
  np.testing.assert_allclose(clamped, [[2.0, -1.0, 0.7], [0.5, 0.1, -0.2]])


def test_eval_cfg_refuses_unknown_and_non_velocity_tasks():
  with pytest.raises(EvalError, match="unknown task 'G1-Nope'.*known:"):
    eval_env_cfg("G1-Nope", 1, 0)
  with pytest.raises(EvalError, match="no velocity command term"):
    eval_env_cfg("Mjlab-Cartpole-Balance", 1, 0)


def test_standard_schedule():
  events = standard_schedule(1.0, 11.0, impulse=20.0)
  assert [e.kind for e in events] == [
    "push_forward",
    "push_lateral",
    "push_backward",
    "push_combined",
    "kick",
  ]
  np.testing.assert_allclose([e.time_s for e in events], [2.0, 3.8, 5.6, 7.4, 9.2])
  np.testing.assert_allclose(events[0].impulse, (20.0, 0.0), atol=1e-12)
  np.testing.assert_allclose(events[1].impulse, (0.0, 20.0), atol=1e-12)
  np.testing.assert_allclose(events[2].impulse, (-20.0, 0.0), atol=1e-12)
  s = 20.0 / math.sqrt(2)
  np.testing.assert_allclose(events[3].impulse, (-s, s), atol=1e-12)
  assert events[4].impulse == (0.0, 0.0) and any(events[4].ang_kick)
  assert [e.kind for e in standard_schedule(1.0, 4.0)] == ["push_forward"]
  assert len(EnvelopeGrid.full().cells()) == 40


def test_an_impulse_changes_momentum_by_exactly_j(stock_env):
  env, robot = stock_env, stock_env.robot
  env.vec.reset()
  mass = robot_mass(robot)
  assert mass[0].item() == pytest.approx(33.34, abs=0.01)
  before = robot.data.root_link_vel_w.clone()
  ids = torch.tensor([0, 1])
  impulse = torch.tensor([[10.0, 5.0], [0.0, 0.0]])
  lin = torch.tensor([[0.0, 0.0, 0.0], [0.0, 0.0, 0.2]])
  ang = torch.tensor([[0.0, 0.0, 0.0], [0.0, 0.0, 0.5]])
  apply_disturbances(robot, ids, impulse, lin, ang)
  env.env.sim.forward()
  after = robot.data.root_link_vel_w
  q = yaw_quat(robot.data.root_link_quat_w)
  dv = quat_apply_inverse(q, after[:, :3] - before[:, :3])
  np.testing.assert_allclose((mass[0] * dv[0]).numpy(), [10.0, 5.0, 0.0], atol=1e-3)
  np.testing.assert_allclose(dv[1].numpy(), [0.0, 0.0, 0.2], atol=1e-4)
  np.testing.assert_allclose(
    (after[1, 3:] - before[1, 3:]).numpy(), [0, 0, 0.5], atol=1e-4
  )
