"""`StyleStateCfg.compile`: the compiled per-step code agrees with the eager one.

A compiled G1-Velocity-PSM env takes random actions in 0.7 s episodes (time-outs
auto-reset it after a paid style reward); each call of its four compiled
functions (the step's features, the checks after the predictor query, the gait
match as the rewards take it, the upper-body reward) is repeated by the eager function on the same
inputs, and the outputs must agree to float rounding, step after step, resets
included.
"""

import torch

from mjlab_psm.style.rewards import masked_pose_reward

STEPS = 50


def _checked(compiled, eager, calls: list):
  """`compiled`, with each call's outputs recorded beside `eager`'s."""

  def run(*args):
    out = compiled(*args)
    calls.append((out, eager(*args)))
    return out

  return run


def test_compiled_update_matches_eager(make_env):
  def edit(cfg):
    cfg.commands["psm"].compile = True
    cfg.curriculum.pop("style", None)  # every style reward runs
    cfg.episode_length_s = 0.7  # 35 steps: 25 of history, then paid rewards

  env = make_env("G1-Velocity-PSM", num_envs=3, edit=edit)
  state = env.command_manager.get_term("psm")
  r_up = env.reward_manager.get_term_cfg("style_upper_body").func
  assert state.all_envs.advance.func is not state.some_envs.advance.func
  assert r_up._reward is not masked_pose_reward
  steps, finishes, matches, rewards = [], [], [], []
  fast, eager = state.all_envs, state.some_envs
  fast.advance = _checked(fast.advance, eager.advance, steps)
  fast.finish = _checked(fast.finish, eager.finish, finishes)
  fast.match = _checked(fast.match, eager.match, matches)
  r_up._reward = _checked(r_up._reward, masked_pose_reward, rewards)
  gen = torch.Generator().manual_seed(0)
  resets = paid = 0
  with torch.inference_mode():  # as in rsl-rl's rollouts
    for _ in range(STEPS):
      action = torch.rand(3, env.action_manager.total_action_dim, generator=gen)
      _, _, terminated, truncated, _ = env.step(2.0 * action - 1.0)
      resets += int(terminated.sum() + truncated.sum())
      paid += int(state.buffers.forecast_valid.sum())
  calls = (steps, finishes, matches, rewards)
  assert [len(c) for c in calls] == [STEPS] * 4  # once per step each
  for out, ref in steps + finishes + matches + rewards:
    for a, b in zip(out, ref, strict=True):
      if a.dtype == torch.bool:
        assert torch.equal(a, b)
      else:
        torch.testing.assert_close(a, b, atol=1e-5, rtol=1e-5)
  assert resets > 0, "no env reset: the reset path was not exercised"
  assert paid > 0, "no forecast was valid: the style rewards were not paid"
