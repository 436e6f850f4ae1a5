"""`track_turn_rate` pays steering over a gait cycle, not the sway within it."""

import math

import pytest
import torch
from mjlab.managers.reward_manager import RewardTermCfg
from mjlab.tasks.registry import load_env_cfg

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.features.offline import SMOOTH_WINDOW
from mjlab_psm.tasks.velocity.mdp import track_turn_rate

TERM = "track_turn_rate"
COMMAND = 0.4
"""Commanded yaw rate (rad/s) in these tests."""


@pytest.fixture(scope="module")
def env(make_env):
  def on(cfg):
    cfg.rewards[TERM].weight = 1.0

  return make_env("G1-Velocity-Vanilla", num_envs=2, edit=on)


def _term(env, name):
  return env.reward_manager.get_term_cfg(name)


def _value(env, name, yaw_rate: torch.Tensor) -> torch.Tensor:
  """The term's value with the root turning at `yaw_rate` (N,) under COMMAND."""
  twist = env.command_manager.get_term("twist").vel_command_b
  twist[:] = torch.tensor([0.0, 0.0, COMMAND])
  velocity = torch.zeros(env.num_envs, 6)
  velocity[:, 5] = yaw_rate
  env.scene["robot"].write_root_link_velocity_b_to_sim(velocity)
  env.sim.forward()
  term = _term(env, name)
  return term.func(env, **term.params)


def _cycle(env, gain: float, sway: float) -> tuple[torch.Tensor, torch.Tensor]:
  """One window of yaw rates: `gain` x COMMAND plus a sine sway of amplitude
  `sway` over the window; the last values of track_turn_rate and the mean of
  mjlab's track_angular_velocity over the window."""
  window = _term(env, TERM).func.window
  env.reward_manager.reset()
  instant = []
  for k in range(window):
    rate = gain * COMMAND + sway * math.sin(2 * math.pi * k / window)
    rate = torch.full((env.num_envs,), rate)
    instant.append(_value(env, "track_angular_velocity", rate))
    windowed = _value(env, TERM, rate)
  return windowed, torch.stack(instant).mean(0)


def test_off_by_default_with_the_clips_command_window():
  for task in ("G1-Velocity-Vanilla", "G1-Velocity-PSM"):
    term = load_env_cfg(task).rewards[TERM]
    assert term.weight == 0.0, task
    assert term.params["window_s"] == pytest.approx(SMOOTH_WINDOW / CONTROL_FPS)


def test_sway_about_the_command_costs_nothing(env):
  assert _term(env, TERM).func.window == SMOOTH_WINDOW
  windowed, instant = _cycle(env, gain=1.0, sway=0.6)
  assert torch.allclose(windowed, torch.ones(2), atol=1e-5)
  # mjlab's instantaneous kernel (std^2 0.5) pays the same steering far less.
  assert (instant < 0.75).all()


def test_under_turning_is_paid_by_its_mean_error(env):
  std = _term(env, TERM).params["std"]
  windowed, _ = _cycle(env, gain=0.3, sway=0.6)
  expected = math.exp(-((0.7 * COMMAND) ** 2) / std**2)
  assert torch.allclose(windowed, torch.full((2,), expected), atol=1e-5)


def test_a_reset_starts_the_mean_again(env):
  _cycle(env, gain=0.0, sway=0.0)  # a full window of error COMMAND
  env.reward_manager.reset(env_ids=torch.tensor([0]))
  value = _value(env, TERM, torch.full((2,), COMMAND))  # on command from now
  assert value[0].item() == pytest.approx(1.0)
  window = SMOOTH_WINDOW
  std = _term(env, TERM).params["std"]
  kept = math.exp(-((COMMAND * (window - 1) / window) ** 2) / std**2)
  assert value[1].item() == pytest.approx(kept, abs=1e-5)


@pytest.mark.parametrize(
  ("std", "window_s", "match"), [(0.0, 1.0, "std"), (0.5, 0.001, "window_s")]
)
def test_bad_parameters_refused(env, std, window_s, match):
  params = {"command_name": "twist", "std": std, "window_s": window_s}
  with pytest.raises(ValueError, match=match):
    track_turn_rate(RewardTermCfg(func=track_turn_rate, weight=1.0, params=params), env)
