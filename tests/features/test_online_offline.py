"""Offline (clip) and online (simulator) features agree on a kinematic replay.

A held-out LAFAN1 clip is written pose by pose into the real G1 env on Warp's
CPU backend; the PSM state computes its features from simulator state. History
and targets come from the same feature code on the same poses, so they must
agree to float32 rounding (1e-5). The command block differs by design where
the clip's future velocity changes: offline integrates the clip's future
(smoothed) twist, online the held command; only its current-target part, and
the held-twist function itself, must agree exactly.
"""

import pytest
import torch

from mjlab_psm.eval.replay import ClipReplay
from mjlab_psm.features.command import command_cues, constant_twist
from mjlab_psm.features.layout import FeatureLayout
from mjlab_psm.features.offline import clip_features, clip_steps, command_twist
from mjlab_psm.motion import (
  RobotKinematics,
  WalkingFilterCfg,
  load_lafan1_csv,
  walking_segments,
)
from mjlab_psm.robots import G1


@pytest.fixture(scope="module")
def replay(shared_clips_dir, make_env):
  clip = load_lafan1_csv(shared_clips_dir / "walk1_subject2.csv")
  seg = walking_segments(clip, WalkingFilterCfg())[0].segment(0, 300)
  layout = FeatureLayout.from_robot(G1)
  offline = clip_features(seg, RobotKinematics(G1).forward(seg), layout)
  env = make_env("G1-Velocity-PSM", num_envs=2, play=True)
  state = env.command_manager.get_term("psm")
  twist_term = env.command_manager.get_term("twist")
  held = command_twist(seg)
  rep = ClipReplay(env, seg, G1)
  state.reset(torch.arange(env.num_envs))
  online = {"history": [], "target": [], "command": [], "steps": []}
  for t in range(seg.num_frames):
    rep.write(t)
    twist_term.vel_command_b[:] = held[t]
    state.compute(dt=env.step_dt)
    online["history"].append(state.buffers.history[1, -1].clone())
    online["target"].append(state.buffers.measured[1].clone())
    online["command"].append(state.buffers.cues[1].clone())
    online["steps"].append(torch.stack([x[1] for x in state.buffers.step_state[:4]]))
  steps = clip_steps(seg, RobotKinematics(G1).forward(seg))
  offline_steps = torch.stack(list(steps[:4]), dim=-1)
  online = {k: torch.stack(v) for k, v in online.items()}
  return offline, online, held, offline_steps


def test_history_and_targets_agree(replay):
  offline, online, _, _ = replay
  err_h = (online["history"] - offline.history).abs().max().item()
  err_t = (online["target"] - offline.target).abs().max().item()
  print(f"largest offline/online error: history {err_h:.2e}, target {err_t:.2e}")
  assert err_h < 1e-5
  assert err_t < 1e-5


def test_command_block(replay):
  offline, online, held, _ = replay
  cmd = online["command"]
  lookahead = (cmd[:, 3:] - offline.command[:, 3:]).abs()
  print(
    f"command block: current target max err {(cmd[:, :3] - offline.command[:, :3]).abs().max():.2e};"
    f" lookahead cues (future clip twist vs held command) max {lookahead.max():.3f},"
    f" mean {lookahead.mean():.3f}"
  )
  torch.testing.assert_close(cmd[:, :3], offline.command[:, :3], atol=1e-5, rtol=0)
  expected = command_cues(constant_twist(held), dt=1 / 50)
  torch.testing.assert_close(cmd, expected, atol=1e-5, rtol=0)
  # Mocap's future deviates from a held command, but over 0.3-0.9 s only mildly.
  assert lookahead.mean() < 0.1


def test_touchdowns_agree(replay):
  """The style state's held stride, period, age and touchdown count follow
  the offline rule frame by frame, and the clip does take steps."""
  _, online, _, offline_steps = replay
  assert torch.allclose(online["steps"], offline_steps, atol=1e-5)
  _, stride, period, count = offline_steps.unbind(-1)
  assert count[-1] == 2
  walked = count == 2
  assert 0.2 < stride[walked].median() < 0.7  # the clip's steps, metres
  assert 0.3 < period[walked].median() < 1.0  # seconds between touchdowns
