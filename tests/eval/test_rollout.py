"""Rollout timing (the observation of step k carries u[k]) and fall detection."""

import numpy as np
import torch

from mjlab_psm.eval.rollout import RolloutSpec, run_rollouts


def test_commands_reach_the_policy_on_time_and_falls_end_trajectories(stock_env):
  seen = []

  def zero_recording(obs):
    seen.append(obs["actor"][:, -3:].clone())  # the stock actor's last term
    return torch.zeros(stock_env.num_envs, 29)

  k = np.arange(200)[:, None]
  a = (k * [0.004, -0.002, 0.001]).astype(np.float32)
  b = (k * [-0.003, 0.001, -0.002]).astype(np.float32)
  r = run_rollouts(stock_env, zero_recording, [RolloutSpec(a), RolloutSpec(b[:150])])
  seen = torch.stack(seen).numpy()
  np.testing.assert_allclose(seen[:40, 0], a[:40], atol=1e-6)
  np.testing.assert_allclose(seen[:40, 1], b[:40], atol=1e-6)
  np.testing.assert_allclose(r.command[0], a)
  assert r.length.tolist() == [200, 150]
  # Zero actions only hold the default pose: the G1 tips over within 2 s,
  # and the batch stops once both are down.
  assert r.fell.all() and (r.fall_step > 25).all() and (r.fall_step < 120).all()
  assert len(seen) == r.fall_step.max() + 1
  # Before the fall both feet are on the ground most of the time (standing).
  contact = r.contact()[0, 10 : r.fall_step[0] - 20]
  assert contact.all(-1).mean() > 0.5
