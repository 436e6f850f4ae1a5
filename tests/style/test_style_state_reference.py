"""The PSM state's per-step update against a plain recomputation from recorded poses.

The update keeps rolling buffers and reads the simulator directly to stay cheap
per step; here every recorded state since each env's last reset (auto-resets
and an explicit one included) goes through the feature functions used on clips,
window by window, and the buffers, measurement, cues and forecast must match.
The gait rewards, which share one measurement per step, are checked against
their kernel the same way.
"""

import pytest
import torch
from mjlab.utils.lab_api.math import quat_from_matrix

from mjlab_psm.constants import CONTROL_FPS, GAIT_NAMES, HISTORY_LEN
from mjlab_psm.features.command import command_cues, constant_twist
from mjlab_psm.features.frames import yaw_frame_twist
from mjlab_psm.features.gait import duty_cycle, foot_contact
from mjlab_psm.features.pose import BodyPose
from mjlab_psm.features.vectors import history_step, target_step

STEPS = 70
EXPLICIT_RESET_AT = 40
ACTION_SCALE = 1.0


def _record(state) -> dict[str, torch.Tensor]:
  """The poses the update saw, through mjlab's public entity properties."""
  d = state.robot.data
  feet = state.reads.foot_site_ids
  mat = state._env.sim.data.site_xmat[:, d.indexing.site_ids[feet]]
  return {
    "joint_pos": d.joint_pos[:, state.reads.joint_ids].clone(),
    "root_pos": d.root_link_pos_w.clone(),
    "root_quat": d.root_link_quat_w.clone(),
    "foot_pos_w": d.site_pos_w[:, feet].clone(),
    "foot_quat_w": quat_from_matrix(mat).clone(),
    "lin_vel": d.root_link_lin_vel_w.clone(),
    "ang_vel": d.root_link_ang_vel_w.clone(),
    "cmd": state._env.command_manager.get_command("twist")[:, :3].clone(),
  }


def _reference(state, seq: list[dict[str, torch.Tensor]]) -> dict[str, torch.Tensor]:
  """One env's state after the poses `seq` (oldest first) since its reset."""
  s = {k: torch.stack([r[k] for r in seq]) for k in seq[0]}
  twist = yaw_frame_twist(s["root_quat"], s["lin_vel"], s["ang_vel"])
  poses = BodyPose(*(s[k] for k in BodyPose._fields))
  hist = history_step(state.layout, poses, twist)
  contact = foot_contact(s["foot_pos_w"], CONTROL_FPS, state.cfg.contact)
  window = state.cfg.contact.duty_window
  duty = duty_cycle(contact, window)
  last = {k: v[-1] for k, v in s.items()}
  measured = target_step(
    state.layout, BodyPose(*(last[k] for k in BodyPose._fields)), duty[-1]
  )
  history = torch.zeros(HISTORY_LEN, hist.shape[-1])
  n = min(len(seq), HISTORY_LEN)
  history[HISTORY_LEN - n :] = hist[-n:]
  contacts = torch.zeros(window, 2, dtype=torch.bool)
  m = min(len(seq), window)
  contacts[window - m :] = contact[-m:]
  return {
    "history": history,
    "contacts": contacts,
    "measured": measured,
    "cues": command_cues(constant_twist(last["cmd"]), 1.0 / CONTROL_FPS),
    "steps": torch.tensor(len(seq)),
  }


@pytest.fixture(scope="module")
def run(make_env):
  """Random actions (envs fall and auto-reset), one explicit reset of env 0."""
  env = make_env(
    "G1-Velocity-PSM", num_envs=3, edit=lambda cfg: cfg.curriculum.pop("style")
  )
  env.reset()
  state = env.command_manager.get_term("psm")
  gen = torch.Generator().manual_seed(0)
  seqs = [[] for _ in range(env.num_envs)]
  snapshots, auto_resets = [], 0
  for t in range(STEPS):
    updated = range(env.num_envs)
    if t == EXPLICIT_RESET_AT:
      env.reset(env_ids=torch.tensor([0]))
      seqs[0], updated = [], [0]
    elif t > 0:
      action = torch.randn(
        env.num_envs, env.action_manager.total_action_dim, generator=gen
      )
      _, _, terminated, truncated, _ = env.step(ACTION_SCALE * action)
      for i in torch.nonzero(terminated | truncated).flatten().tolist():
        seqs[i] = []
        auto_resets += 1
    rec = _record(state)
    for i in updated:
      seqs[i].append({k: v[i] for k, v in rec.items()})
    snapshots.append(
      (
        [list(s) for s in seqs],
        {
          k: getattr(state.buffers, k).clone()
          for k in ("history", "contacts", "measured", "cues", "steps", "forecast")
        },
        state.buffers.forecast_valid.clone(),
      )
    )
  assert auto_resets > 0, "the run should include auto-resets"
  return state, snapshots


def test_buffers_match_a_recomputation_from_recorded_poses(run):
  state, snapshots = run
  for t, (seqs, got, _) in enumerate(snapshots):
    for i, seq in enumerate(seqs):
      want = _reference(state, seq)
      for k, v in want.items():
        torch.testing.assert_close(
          got[k][i], v, atol=1e-5, rtol=1e-5, msg=lambda m, k=k, t=t: f"{k}, t={t}: {m}"
        )


def test_forecast_is_the_predictor_on_the_reference_window(run):
  state, snapshots = run
  kinds = set()
  for seqs, got, valid in snapshots:
    refs = [_reference(state, seq) for seq in seqs]
    with torch.no_grad():
      out = state.predictor(
        torch.stack([r["history"] for r in refs]),
        torch.stack([r["cues"] for r in refs]),
      )
    want_valid = torch.tensor([len(s) >= HISTORY_LEN for s in seqs])
    assert torch.equal(valid, want_valid)
    # Before 25 steps of history the forecast is zero, not the predictor's
    # answer on zero padding.
    want = torch.where(want_valid[:, None, None], out, 0.0)
    torch.testing.assert_close(got["forecast"], want, atol=1e-4, rtol=1e-4)
    kinds.update(want_valid.tolist())
  assert kinds == {True, False}, "the check needs valid and invalid forecasts"


def test_measure_matches_the_update_on_the_same_pose(run):
  """Rewards call `measure()` before the update; on one pose both must agree."""
  state = run[0]
  for _ in range(3):
    now = state.measure()
    state.compute(dt=state._env.step_dt)
    torch.testing.assert_close(now, state.buffers.measured, atol=0, rtol=0)


def test_gait_rewards_are_the_kernel_of_the_measurement(run):
  """The gait rewards share one measurement and mask per step; each must still
  be exp(-((b_i - bhat_i) / sigma_i)^2), zeroed where invalid or not finite."""
  state = run[0]
  env = state._env
  env.common_step_counter += 1  # a fresh step for the shared measurement
  assert state.buffers.forecast_valid.any()
  i_len = state.layout.num_upper + GAIT_NAMES.index("step_length")
  state.buffers.forecast[:, state.cfg.forecast_step, i_len] = float("nan")
  count = int(state.match.nonfinite_rewards)
  measured, target = state.measure(), state.command
  for i, name in enumerate(GAIT_NAMES, start=state.layout.num_upper):
    term = env.reward_manager.get_term_cfg(f"style_{name}")
    got = term.func(env, **term.params)
    r = torch.exp(-((measured[:, i] - target[:, i]) / term.params["sigma"]).square())
    want = torch.where(state.buffers.forecast_valid & torch.isfinite(r), r, 0.0)
    torch.testing.assert_close(got, want, atol=0, rtol=0, msg=name)
  assert int(state.match.nonfinite_rewards) == count + env.num_envs
