"""PSM's state, rewards and curriculum in the real G1-Velocity-PSM env (Warp CPU)."""

import pytest
import torch
from mjlab.tasks.registry import load_env_cfg

from mjlab_psm.constants import HISTORY_LEN
from mjlab_psm.eval.replay import ClipReplay
from mjlab_psm.features.offline import command_twist
from mjlab_psm.motion import WalkingFilterCfg, load_lafan1_csv, walking_segments
from mjlab_psm.robots import G1
from mjlab_psm.style.predictor_io import load_style_predictor

STYLE_TERMS = ("style_upper_body", "style_step_length", "style_duty_cycle")


@pytest.fixture(scope="module")
def env(make_env):
  """PSM env at full style weights (no style curriculum) and no pushes."""
  return make_env(
    "G1-Velocity-PSM", num_envs=3, edit=lambda cfg: cfg.curriculum.pop("style")
  )


def _style_rewards(env) -> torch.Tensor:
  rm = env.reward_manager
  cols = [rm.active_terms.index(n) for n in STYLE_TERMS]
  return rm._step_reward[:, cols].clone()


def _zero_step(env):
  return env.step(torch.zeros(env.num_envs, env.action_manager.total_action_dim))


def test_style_reward_masked_for_24_steps_then_on(env):
  env.reset()
  for step in range(1, 31):
    _, _, terminated, truncated, _ = _zero_step(env)
    assert not (terminated | truncated).any(), f"an env reset at step {step}"
    r = _style_rewards(env)
    if step < HISTORY_LEN:
      assert torch.all(r == 0), f"style reward non-zero at step {step}"
    else:
      assert torch.all(r > 0), f"style reward zero at step {step}"
    # The critic reads the target: zero until it is valid, not a forecast of
    # zero-padded history.
    state = env.command_manager.get_term("psm")
    assert torch.all(state.buffers.forecast[~state.buffers.forecast_valid] == 0), (
      f"step {step}"
    )
  assert state.buffers.forecast_valid.all() and state.buffers.forecast.abs().sum() > 0


def test_reset_of_one_env_leaves_others(env):
  env.reset()
  for _ in range(30):
    _zero_step(env)
  state = env.command_manager.get_term("psm")
  before = {
    k: getattr(state.buffers, k).clone()
    for k in ("history", "contacts", "steps", "forecast")
  }
  env.reset(env_ids=torch.tensor([0]))
  for k, v in before.items():
    now = getattr(state.buffers, k)
    assert torch.equal(now[1:], v[1:]), f"{k} of untouched envs changed"
  assert state.buffers.steps[0] == 1 and not state.buffers.forecast_valid[0]
  assert torch.all(state.buffers.history[0, :-1] == 0)


def test_upper_body_at_forecast_gives_full_reward(env):
  env.reset()
  for _ in range(30):
    _zero_step(env)
  state = env.command_manager.get_term("psm")
  robot = state.robot
  q = robot.data.joint_pos.clone()
  upper = [state.reads.joint_ids[i] for i in state.layout.upper_body_joint_ids]
  q[:, upper] = state.command[:, : state.layout.num_upper]
  robot.write_joint_state_to_sim(q, torch.zeros_like(q))
  env.sim.forward()
  term = env.reward_manager.get_term_cfg("style_upper_body")
  r = term.func(env, **term.params)
  torch.testing.assert_close(r, torch.ones_like(r))
  q[:, upper] += 0.3
  robot.write_joint_state_to_sim(q, torch.zeros_like(q))
  env.sim.forward()
  assert torch.all(term.func(env, **term.params) < 0.6)


def test_nonfinite_state_is_masked_and_counted(env):
  env.reset()
  for _ in range(30):
    _zero_step(env)
  state = env.command_manager.get_term("psm")
  count = int(state.buffers.nonfinite_count)
  state.buffers.history[2, 5, 0] = float("nan")  # still in the window after one roll
  _zero_step(env)
  assert int(state.buffers.nonfinite_count) == count + 1
  assert state.buffers.forecast_valid[:2].all() and not state.buffers.forecast_valid[2]
  assert torch.isfinite(state.buffers.forecast).all()
  term = env.reward_manager.get_term_cfg("style_upper_body")
  assert term.func(env, **term.params)[2] == 0


def test_kinematic_replay_pays_arms_that_follow_the_forecast_most(
  shared_clips_dir, make_env
):
  """Replaying a held-out clip's legs and twist, arms that follow the forecast
  (the target r_up reads at that step) score r_up = 1, above the clip's own
  arms and above arms frozen at the default pose: the reward's target is the
  forecast, joint for joint and step for step. The arm-swing term, whose
  target is the clips' swing at the commanded speed, pays the subject's own
  shoulders more than frozen ones (r_up does not: results/predictor_sources).

  The twist command is the clip's own (its yaw-frame root twist smoothed over
  a gait cycle, as the predictor's training commands are), held constant at
  each step as a velocity command is. Which of the clip's arms and the frozen
  ones scores higher is a property of the predictor, not of the reward
  (results/predictor_sources/README.md, "The upper-body reward on the clips'
  arms").
  """
  clip = load_lafan1_csv(shared_clips_dir / "walk1_subject2.csv")
  seg = walking_segments(clip, WalkingFilterCfg())[0].segment(0, 300)
  env = make_env("G1-Velocity-PSM", num_envs=1, play=True)
  state = env.command_manager.get_term("psm")
  term = env.reward_manager.get_term_cfg("style_upper_body")
  swing = env.reward_manager.get_term_cfg("style_arm_swing")
  rep = ClipReplay(env, seg, G1)
  twist = command_twist(seg)
  command = env.command_manager.get_term(state.cfg.twist_command_name).vel_command_b
  upper = list(state.layout.upper_body_joint_ids)
  default = state.robot.data.default_joint_pos[0, state.reads.joint_ids]
  means, swings = {}, {}
  for mode in ("forecast", "mocap", "frozen"):
    state.reset(torch.arange(1))
    swing.func.reset()
    rewards, amplitudes = [], []
    for t in range(seg.num_frames):
      q = rep.joint_pos[t].clone()
      if mode == "frozen":
        q[upper] = default[upper]
      elif mode == "forecast":
        q[upper] = state.command[0, : len(upper)]
      rep.write(t, joint_pos=q)
      if state.buffers.forecast_valid[0]:
        rewards.append(term.func(env, **term.params)[0].item())
        amplitude = swing.func(env, **swing.params)[0].item()
        if swing.func.filled[0] >= swing.func.window:
          amplitudes.append(amplitude)
      command[:] = twist[t]
      state.compute(dt=env.step_dt)
    means[mode] = sum(rewards) / len(rewards)
    swings[mode] = sum(amplitudes) / len(amplitudes)
  for name, values in (("r_up", means), ("arm swing", swings)):
    print(
      f"kinematic replay mean {name}: "
      + ", ".join(f"{k} {v:.3f}" for k, v in values.items())
    )
  assert means["forecast"] == pytest.approx(1.0, abs=1e-4)
  assert means["forecast"] > max(means["mocap"], means["frozen"]) + 0.2
  assert swings["mocap"] > swings["frozen"] + 0.2


def test_curriculum_locomotion_first_then_style(make_env):
  env = make_env("G1-Velocity-PSM", num_envs=1)
  rm = env.reward_manager
  ids = torch.arange(1)
  names = ("style_upper_body", "style_step_length", "style_stride", "pose_upper")
  configured = load_env_cfg("G1-Velocity-PSM").rewards
  full = {n: configured[n].weight for n in (*names, "foot_clearance")}

  def weights_at(iteration: int) -> dict[str, float]:
    env.common_step_counter = iteration * 24
    env.curriculum_manager.compute(env_ids=ids)
    return {n: rm.get_term_cfg(n).weight for n in (*names, "foot_clearance")}

  w0, w_mid, w_end = (weights_at(i) for i in (0, 400, 2000))
  assert all(w0[n] == 0 for n in names[:3])
  # The upper body ramps over 300-500, gait and steps over 300-600.
  assert 0 < w_mid["style_upper_body"] < full["style_upper_body"]
  assert w_mid["style_step_length"] / full["style_step_length"] == pytest.approx(1 / 3)
  assert w_mid["style_stride"] / full["style_stride"] == pytest.approx(1 / 3)
  assert all(w_end[n] == full[n] for n in names[:3])
  assert w_end["pose_upper"] < full["pose_upper"]
  assert abs(w_end["foot_clearance"]) < abs(full["foot_clearance"])


def test_step_rewards_follow_the_command_and_need_a_fresh_step(env):
  """style_stride / style_step_period: the kernel of the held touchdown
  against the clips' step at the commanded speed; zero for slow commands,
  before the touchdowns they need and for a stale step."""
  from mjlab_psm.style.rewards import HumanSteps, style_step

  state = env.command_manager.get_term("psm")
  twist = env.command_manager.get_term("twist")
  steps = HumanSteps()
  speed = torch.tensor([0.7, 0.7, 0.1])
  twist.vel_command_b[:] = 0.0
  twist.vel_command_b[:, 0] = speed
  stride, period = steps.targets(speed)
  held = state.buffers.step_state
  held.stride[:] = stride + torch.tensor([0.0, 0.2, 0.0])
  held.period[:] = period
  held.count[:] = 2.0
  held.age[:] = 5.0

  def reward(quantity: str) -> torch.Tensor:
    return style_step(env, "psm", quantity, 0.2, steps)

  r = reward("stride")
  assert r[0] == pytest.approx(1.0)
  assert r[1] == pytest.approx(torch.exp(torch.tensor(-1.0)).item(), rel=1e-5)
  assert r[2] == 0  # 0.1 m/s is below the speed range: no step target
  assert reward("period")[0] == pytest.approx(1.0)
  held.count[:] = 1.0  # a stride needs one touchdown, a period two
  assert reward("stride")[0] > 0 and reward("period")[0] == 0
  held.age[:] = steps.max_age_s * 50 + 1  # no step for longer than max_age_s
  assert reward("stride")[0] == 0
  env.reset()


def test_half_precision_predictor_stays_close_to_float32(make_env):
  def half(cfg):
    cfg.commands["psm"].predictor_dtype = "float16"

  env = make_env("G1-Velocity-PSM", num_envs=2, edit=half)
  for _ in range(HISTORY_LEN + 2):
    _zero_step(env)
  state = env.command_manager.get_term("psm")
  assert (
    state.buffers.forecast.dtype == torch.float32 and state.buffers.forecast_valid.all()
  )
  exact = load_style_predictor("", state.layout, "cpu")
  with torch.no_grad():
    reference = exact(state.buffers.history, state.buffers.cues)
  diff = (state.buffers.forecast - reference).abs().max().item()
  assert 0 < diff < 0.02, f"float16 forecast differs by {diff}"


def test_two_widths_for_one_gait_descriptor_are_refused(make_env):
  """All gait kernels are computed together with one width per descriptor, so
  a second term for a descriptor must agree with the first or fail to build."""
  from copy import deepcopy

  def add_second_step_length(cfg, sigma):
    term = deepcopy(cfg.rewards["style_step_length"])
    term.params["sigma"] = sigma
    cfg.rewards["style_step_length_again"] = term

  first = make_env("G1-Velocity-PSM").reward_manager.get_term_cfg("style_step_length")
  same = first.params["sigma"]
  make_env("G1-Velocity-PSM", edit=lambda cfg: add_second_step_length(cfg, same))
  with pytest.raises(ValueError, match="two style_gait terms for step_length"):
    make_env("G1-Velocity-PSM", edit=lambda cfg: add_second_step_length(cfg, 2 * same))


def test_a_zero_upper_body_width_is_refused(make_env):
  def zero_wrist_sigma(cfg):
    cfg.rewards["style_upper_body"].params["sigma"][".*_wrist_.*"] = 0.0

  with pytest.raises(ValueError, match="sigma must be positive"):
    make_env("G1-Velocity-PSM", edit=zero_wrist_sigma)


def test_arm_swing_waits_for_a_full_window_and_forgets_at_reset(env):
  """style_arm_swing is 0 until a second of steps is in its window (an env
  that falls starts again) and for a command too slow to swing at, then in
  (0, 1]; a reset empties one env's window, not the others'."""
  swing = env.reward_manager.get_term_cfg("style_arm_swing")
  weight, swing.weight = swing.weight, 0.0  # skipped by env.step: only our calls count
  try:
    command = env.command_manager.get_term("twist").vel_command_b
    env.reset()
    swing.func.reset()
    calls = torch.zeros(env.num_envs, dtype=torch.long)
    for step in range(1, swing.func.window + 5):
      _, _, terminated, truncated, _ = _zero_step(env)
      command[:] = torch.tensor([0.5, 0.0, 0.0])
      calls = torch.where(terminated | truncated, 1, calls + 1)
      r = swing.func(env, **swing.params)
      full = calls >= swing.func.window
      assert torch.all(r[~full] == 0), f"arm swing before a full window, step {step}"
      assert torch.all((r[full] > 0) & (r[full] <= 1)), f"step {step}"
    assert full.any()
    kept = int(full.nonzero()[0, 0])
    swing.func.reset(torch.tensor([kept]))
    command[:] = torch.tensor([0.5, 0.0, 0.0])
    r = swing.func(env, **swing.params)
    assert r[kept] == 0 and (r[full] > 0).sum() == full.sum() - 1
    command[:] = 0.0  # standing: no swing asked for
    assert torch.all(swing.func(env, **swing.params) == 0)
  finally:
    swing.weight = weight


def test_human_swing_grows_with_speed_and_stops_at_the_fit_range():
  from mjlab_psm.style.rewards import HumanSwing

  swing = HumanSwing()
  at = swing.target(torch.tensor([0.3, 0.9, 1.2, 2.0]))
  assert at[0] < at[1] < at[2] and at[2] == at[3]
  assert 0.05 < at[0] and at[2] < 0.3  # rad of std: a human arm's swing


def test_arm_swing_is_on_by_default_and_ramps_with_the_upper_body():
  """The curriculum scales style_arm_swing with lambda_upper, so its weight,
  the default's or one set for training (`--reward-weight style_arm_swing
  1.0`), comes in with r_up."""
  from mjlab_psm.style.config import PsmStyleCfg

  cfg = load_env_cfg("G1-Velocity-PSM")
  assert cfg.rewards["style_arm_swing"].weight == PsmStyleCfg().arm_swing_weight == 0.5
  assert "style_arm_swing" in cfg.curriculum["style"].params["upper_terms"]


@pytest.mark.parametrize(
  ("param", "value", "message"),
  [("sigma", 0.0, "sigma must be > 0"), ("swing", 0.02, "under two steps")],
)
def test_a_bad_arm_swing_kernel_is_refused(make_env, param, value, message):
  from dataclasses import replace

  def edit(cfg):
    params = cfg.rewards["style_arm_swing"].params
    if param == "swing":
      params["swing"] = replace(params["swing"], window_s=value)
    else:
      params[param] = value

  with pytest.raises(ValueError, match=message):
    make_env("G1-Velocity-PSM", edit=edit)
