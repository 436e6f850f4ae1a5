"""Our tasks pass the checks mjlab applies to its own, and build and step."""

import math

import pytest
import torch
from mjlab.tasks.registry import list_tasks, load_env_cfg, load_rl_cfg

OUR_TASKS = [t for t in list_tasks() if t.startswith("G1-")]


def test_tasks_registered_through_the_entry_point():
  assert {"G1-Velocity-PSM", "G1-Velocity-Vanilla"} <= set(OUR_TASKS)


@pytest.mark.parametrize("task", OUR_TASKS)
def test_train_and_play_configs(task):
  train, play = load_env_cfg(task), load_env_cfg(task, play=True)
  assert play.episode_length_s >= 1e6, "play episodes should be endless"
  assert not play.observations["actor"].enable_corruption
  assert "push_robot" not in play.events
  assert set(train.observations) == set(play.observations)
  for group in train.observations:
    assert list(train.observations[group].terms) == list(play.observations[group].terms)
  assert set(train.actions) == set(play.actions)
  assert not train.observations["critic"].enable_corruption
  assert not play.observations["critic"].enable_corruption
  assert load_rl_cfg(task).logger == "tensorboard"


def test_vanilla_and_psm_differ_only_by_style():
  vanilla, psm = load_env_cfg("G1-Velocity-Vanilla"), load_env_cfg("G1-Velocity-PSM")
  assert list(vanilla.observations["actor"].terms) == list(
    psm.observations["actor"].terms
  )
  extra = set(psm.rewards) - set(vanilla.rewards)
  assert extra and all(n.startswith("style_") for n in extra)
  assert set(vanilla.rewards) <= set(psm.rewards)
  # Steering over a gait cycle: off in Vanilla, switched on with PSM's style.
  steering = psm.curriculum["style"].params["steering_terms"]
  assert steering and all(vanilla.rewards[n].weight == 0 for n in steering)
  for name, term in vanilla.rewards.items():
    if name not in steering:
      assert math.isclose(term.weight, psm.rewards[name].weight), name
  assert set(psm.commands) - set(vanilla.commands) == {"psm"}
  assert set(vanilla.events) == set(psm.events)


@pytest.mark.parametrize("task", ["G1-Velocity-Vanilla", "G1-Velocity-PSM"])
def test_task_builds_and_steps(task, make_env):
  env = make_env(task, num_envs=2)
  for _ in range(5):
    obs, reward, *_ = env.step(torch.zeros(2, env.action_manager.total_action_dim))
  assert obs["actor"].shape == (2, 101)
  assert torch.isfinite(reward).all()
