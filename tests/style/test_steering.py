"""`track_turn_rate` pays steering over a gait cycle, not the sway within it;
PSM switches it on with its style."""

import math

import pytest
import torch
from mjlab.managers.reward_manager import RewardTermCfg
from mjlab.tasks.registry import load_env_cfg

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.features.offline import SMOOTH_WINDOW
from mjlab_psm.style import PsmStyleCfg, add_psm_style, track_turn_rate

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


def test_off_in_vanilla_on_in_psm_over_the_clips_command_window():
  vanilla, psm = (load_env_cfg(t) for t in ("G1-Velocity-Vanilla", "G1-Velocity-PSM"))
  assert vanilla.rewards[TERM].weight == 0.0
  assert psm.rewards[TERM].weight == PsmStyleCfg().turn_rate_weight > 0
  assert psm.curriculum["style"].params["steering_terms"] == (TERM,)
  for cfg in (vanilla, psm):
    term = cfg.rewards[TERM]
    assert term.params["window_s"] == pytest.approx(SMOOTH_WINDOW / CONTROL_FPS)
    assert term.params["std"] == cfg.rewards["track_angular_velocity"].params["std"]


def test_psm_switches_steering_on_where_style_starts(make_env):
  """Off through the shared locomotion phase (the fork from Vanilla stays
  exact), at full weight from `upper_iters[0]`, whatever weight was set."""
  env = make_env(
    "G1-Velocity-PSM",
    num_envs=1,
    edit=lambda c: setattr(c.rewards[TERM], "weight", 3.0),
  )
  start = env.cfg.curriculum["style"].params["upper_iters"][0]

  def weight_at(iteration: float) -> float:
    env.common_step_counter = int(iteration * 24)
    env.curriculum_manager.compute(env_ids=torch.arange(1))
    return _term(env, TERM).weight

  assert [weight_at(i) for i in (0, start - 1, start, 2 * start)] == [0, 0, 3.0, 3.0]


def test_add_psm_style_needs_a_yaw_kernel_width_or_none():
  cfg = load_env_cfg("G1-Velocity-Vanilla")
  del cfg.rewards["track_angular_velocity"]
  with pytest.raises(ValueError, match="turn_rate_std"):
    add_psm_style(cfg)
  add_psm_style(cfg, PsmStyleCfg(turn_rate_std=0.5))
  assert cfg.rewards[TERM].params["std"] == 0.5
  # At weight 0 the task's own term stays, outside the curriculum.
  cfg = load_env_cfg("G1-Velocity-Vanilla")
  own = cfg.rewards[TERM]
  add_psm_style(cfg, PsmStyleCfg(turn_rate_weight=0.0))
  assert cfg.rewards[TERM] is own
  assert cfg.curriculum["style"].params["steering_terms"] == ()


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
