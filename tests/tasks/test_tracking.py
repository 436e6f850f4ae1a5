"""G1-Tracking: builds from a clip file, follows the clip, trains end to end.

The clip is synthesised: a unicycle walk whose forward speed ramps up while it
turns at a constant rate, so its twist is known in closed form and changes
from frame to frame (an off-by-one frame would show).
"""

from __future__ import annotations

import hashlib
import inspect
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from mjlab.envs import ManagerBasedRlEnv
from mjlab.tasks.registry import load_env_cfg, load_rl_cfg, load_runner_cls
from mjlab.tasks.tracking.config.g1.env_cfgs import unitree_g1_flat_tracking_env_cfg
from mjlab.tasks.tracking.mdp import MotionCommand
from mjlab.utils.lab_api.math import quat_from_euler_xyz, quat_mul

from mjlab_psm.features.offline import command_twist
from mjlab_psm.motion import kinematics_for, load_clip, write_bones_seed_csv
from mjlab_psm.motion.cache import tracking_npz
from mjlab_psm.robots import G1
from mjlab_psm.style.config import PsmStyleCfg
from mjlab_psm.tasks.tracking.config.g1.env_cfgs import BODY_TERMS, IMITATION
from mjlab_psm.tasks.tracking.rl import TrackingOnPolicyRunner

TASK = "G1-Tracking"
SECONDS, CONTROL_FPS = 6.0, 30.0
"""LAFAN1-G1 CSVs are 30 fps: the env sees the clip resampled to 50 Hz."""
V0, V1, WZ = 0.2, 0.8, 0.2
"""Forward speed ramps V0 -> V1 (m/s) over the clip; constant yaw rate (rad/s)."""


def speed(t: np.ndarray) -> np.ndarray:
  return V0 + (V1 - V0) * t / SECONDS


@pytest.fixture(scope="module")
def clip_csv(tmp_path_factory) -> Path:
  """The walk as a LAFAN1-G1 CSV (headerless; root xyz, quat xyzw, joints)."""
  fine = np.linspace(0.0, SECONDS, 60001)
  yaw = WZ * fine
  dt = fine[1] - fine[0]
  step = speed(fine) * dt
  x = np.concatenate([[0.0], np.cumsum((step * np.cos(yaw))[:-1])])
  y = np.concatenate([[0.0], np.cumsum((step * np.sin(yaw))[:-1])])
  keep = np.arange(0, fine.size, round(fine.size / (SECONDS * CONTROL_FPS)))
  t, yaw = fine[keep], yaw[keep]
  zeros = np.zeros_like(t)
  root = np.column_stack([x[keep], y[keep], zeros + 0.78])
  xyzw = np.column_stack([zeros, zeros, np.sin(yaw / 2), np.cos(yaw / 2)])
  lim = kinematics_for(G1).joint_limits
  phase = np.linspace(0.0, np.pi, len(G1.joint_names))
  joints = np.clip(0.3 * np.sin(2 * np.pi * t[:, None] + phase), lim[:, 0], lim[:, 1])
  path = tmp_path_factory.mktemp("clip") / "walk.csv"
  np.savetxt(path, np.column_stack([root, xyzw, joints]), fmt="%.7f", delimiter=",")
  return path


def tracking_env(
  clip: Path, cache: Path, num_envs: int, play: bool = False, task: str = TASK
) -> ManagerBasedRlEnv:
  """G1-Tracking (or `task`) on `clip` (converted into `cache`), on CPU, not yet reset."""
  cfg = load_env_cfg(task, play=play)
  cfg.scene.num_envs = num_envs
  cfg.commands["motion"].motion_file = str(clip)
  cfg.commands["motion"].cache_dir = str(cache)
  return ManagerBasedRlEnv(cfg=cfg, device="cpu")


@pytest.fixture(scope="module")
def env(clip_csv, tmp_path_factory):
  env = tracking_env(clip_csv, tmp_path_factory.mktemp("cache"), 2)
  env.reset()
  yield env
  env.close()


def motion_of(env: ManagerBasedRlEnv) -> MotionCommand:
  return env.command_manager.get_term("motion")


def test_registration_train_and_play() -> None:
  train, play = load_env_cfg(TASK), load_env_cfg(TASK, play=True)
  for group in ("actor", "critic"):
    assert list(train.observations[group].terms) == list(play.observations[group].terms)
  assert list(train.actions) == list(play.actions)
  actor = train.observations["actor"].terms
  assert {"command", "motion_phase", "reference_upper_body"} <= set(actor)
  assert train.observations["actor"].terms["command"].params["command_name"] == "twist"

  stock = unitree_g1_flat_tracking_env_cfg().commands["motion"]
  motion, play_motion = train.commands["motion"], play.commands["motion"]
  assert motion.body_names == stock.body_names
  assert motion.anchor_body_name == "torso_link"
  assert motion.sampling_mode == "adaptive" and play_motion.sampling_mode == "start"
  velocity = load_env_cfg("G1-Velocity-PSM")
  # The velocity tasks' reset events put the robot; the clip only picks a frame.
  assert not motion.reset_to_clip and not play_motion.reset_to_clip
  for name in ("reset_base", "reset_robot_joints"):
    assert train.events[name] == velocity.events[name]
  assert set(train.terminations) == set(velocity.terminations)
  assert train.events["push_robot"] == velocity.events["push_robot"]
  assert "push_robot" not in play.events
  assert not play.observations["actor"].enable_corruption
  assert play.episode_length_s >= 1e6 and not play.curriculum

  style = train.curriculum["style"].params
  assert style["upper_terms"] == (IMITATION,) and style["gait_terms"] == ()
  assert style["upper_iters"] == PsmStyleCfg().upper_iters
  assert train.rewards[IMITATION].weight == PsmStyleCfg().upper_weight

  assert load_runner_cls(TASK) is TrackingOnPolicyRunner
  assert "registry_name" in inspect.signature(TrackingOnPolicyRunner).parameters
  rl = load_rl_cfg(TASK)
  assert rl.experiment_name == "g1_tracking" and rl.logger == "tensorboard"


def test_clip_conversion_is_cached(clip_csv: Path, tmp_path: Path) -> None:
  digest = hashlib.sha256(G1.name.encode() + clip_csv.read_bytes()).hexdigest()
  npz = tracking_npz(clip_csv, G1, str(tmp_path))
  assert npz == tmp_path / f"{digest}.npz"
  stamp = npz.stat().st_mtime_ns
  assert tracking_npz(clip_csv, G1, str(tmp_path)) == npz
  assert npz.stat().st_mtime_ns == stamp
  # A 50 Hz tracking npz is mjlab's own format: used in place.
  assert tracking_npz(npz, G1, str(tmp_path / "other")) == npz
  # The same clip as BONES-SEED (120 fps, degrees, cm): the same reference, up
  # to resampling 50 -> 120 -> 50 Hz.
  bones = tmp_path / "walk_bones.csv"
  write_bones_seed_csv(load_clip(clip_csv), bones)
  again = np.load(tracking_npz(bones, G1, str(tmp_path)))
  np.testing.assert_allclose(again["joint_pos"], np.load(npz)["joint_pos"], atol=2e-3)


def test_builds_and_steps(
  env: ManagerBasedRlEnv, clip_csv: Path, tmp_path: Path
) -> None:
  n = env.num_envs
  assert env.reward_manager.get_term_cfg(IMITATION).weight == 0.0  # curriculum
  for _ in range(5):
    obs, reward, *_ = env.step(torch.zeros(n, env.action_manager.total_action_dim))
  assert obs["actor"].shape[0] == n and torch.isfinite(obs["actor"]).all()
  assert torch.isfinite(obs["critic"]).all() and torch.isfinite(reward).all()

  play = tracking_env(clip_csv, tmp_path, 1, play=True)
  try:
    play.reset()
    om, pm = env.observation_manager, play.observation_manager
    assert pm.active_terms["actor"] == om.active_terms["actor"]
    assert pm.group_obs_dim["actor"] == om.group_obs_dim["actor"]
    assert play.action_manager.active_terms == env.action_manager.active_terms
    assert play.action_manager.total_action_dim == env.action_manager.total_action_dim
    # Play starts on the clip's first frame, which mjlab's reset-path update
    # has already advanced by one.
    assert motion_of(play).time_steps.tolist() == [1]
  finally:
    play.close()


def test_twist_follows_clip(env: ManagerBasedRlEnv, clip_csv: Path) -> None:
  motion = motion_of(env)
  steps = motion.time_steps.clone()

  # What `features` makes of the clip's velocity, frame by frame.
  clip = load_clip(clip_csv)
  table = command_twist(clip)
  twist = env.command_manager.get_command("twist")
  torch.testing.assert_close(twist, table[steps], atol=1e-4, rtol=0)

  try:  # the command moves with the motion's frame, which we now set
    for frame in (60, 150, 240):
      motion.time_steps[:] = frame
      got = env.command_manager.get_command("twist")
      torch.testing.assert_close(got, table[[frame] * 2], atol=1e-4, rtol=0)
      # In the clip's own yaw frame: forward at the ramp's speed, turning.
      exact = torch.tensor([speed(frame / 50.0), 0.0, WZ]).expand(2, 3)
      torch.testing.assert_close(got, exact.float(), atol=0.01, rtol=0)
  finally:
    motion.time_steps[:] = steps


def test_observations_show_clip(env: ManagerBasedRlEnv, clip_csv: Path) -> None:
  motion = motion_of(env)
  clip = load_clip(clip_csv)
  steps = motion.time_steps
  om = env.observation_manager
  phase_cfg = om.get_term_cfg("actor", "motion_phase")
  phase = phase_cfg.func(env, **phase_cfg.params)
  torch.testing.assert_close(phase[:, 0], steps.float() / clip.num_frames)

  ref_cfg = om.get_term_cfg("actor", "reference_upper_body")
  ref = ref_cfg.func(env, **ref_cfg.params)
  upper = G1.index(G1.upper_body_joints)
  default = env.scene["robot"].data.default_joint_pos[:, upper]
  expected = torch.as_tensor(clip.joint_pos[steps.numpy()][:, upper]).float()
  assert ref.shape == (env.num_envs, 17)
  torch.testing.assert_close(ref, expected - default, atol=1e-5, rtol=0)


def test_imitation_is_one_at_reference(env: ManagerBasedRlEnv) -> None:
  motion, robot = motion_of(env), env.scene["robot"]
  term = env.reward_manager.get_term_cfg(IMITATION)
  upper = G1.index(G1.upper_body_joints)

  def reward_at(offset: float) -> torch.Tensor:
    q = robot.data.joint_pos.clone()
    q[:, upper] = motion.joint_pos[:, upper] + offset
    robot.write_joint_state_to_sim(q, torch.zeros_like(q))
    env.sim.forward()
    return term.func(env, **term.params)

  torch.testing.assert_close(reward_at(0.0), torch.ones(env.num_envs))
  sigma = torch.tensor(
    [
      next(s for p, s in PsmStyleCfg().upper_sigma.items() if re.fullmatch(p, name))
      for name in G1.upper_body_joints
    ]
  )
  expected = torch.exp(-((0.05 / sigma) ** 2).mean()).expand(env.num_envs)
  torch.testing.assert_close(reward_at(0.05), expected, atol=1e-5, rtol=0)


def test_held_out_clip(shared_clips_dir: Path, tmp_path: Path) -> None:
  """A real LAFAN1-G1 walk (read in place, converted into tmp_path)."""
  path = shared_clips_dir / "walk1_subject2.csv"
  env = tracking_env(path, tmp_path, 2)
  try:
    env.reset()
    obs, *_ = env.step(torch.zeros(2, env.action_manager.total_action_dim))
    assert torch.isfinite(obs["actor"]).all()
    table = env.command_manager.get_term("twist").table
    assert table.shape == (load_clip(path).num_frames, 3)
    # A walk: forward on the whole, mostly along the pelvis heading.
    vx, vy = table[:, 0], table[:, 1]
    assert 0.2 < vx.mean() < 1.5 and vx.abs().mean() > 2 * vy.abs().mean()
  finally:
    env.close()
  assert [p.suffix for p in tmp_path.iterdir()] == [".npz"]


@pytest.mark.slow
def test_train_end_to_end(clip_csv: Path, tmp_path: Path) -> None:
  """`mjlab train` from the installed package writes a checkpoint and an ONNX."""
  cli = Path(sys.executable).parent / "mjlab"
  cmd = [
    str(cli),
    "train",
    TASK,
    "--env.scene.num-envs",
    "4",
    "--agent.max-iterations",
    "2",
    "--env.commands.motion.motion-file",
    str(clip_csv),
    "--env.commands.motion.cache-dir",
    str(tmp_path / "cache"),
  ]
  env = {**os.environ, "CUDA_VISIBLE_DEVICES": ""}
  run = subprocess.run(
    cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600
  )
  assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
  assert "ONNX export failed" not in run.stdout
  (run_dir,) = (tmp_path / "logs" / "rsl_rl" / "g1_tracking").iterdir()
  assert sorted(p.name for p in run_dir.glob("model_*.pt"))
  assert (run_dir / f"{run_dir.name}.onnx").is_file()


@pytest.mark.slow
def test_psm_cli_trains_tracking_on_a_clip(
  clip_csv: Path, run_psm, tmp_path: Path
) -> None:
  """`mjlab-psm train --task G1-Tracking --motion-file CLIP` (the GPU recipe)."""
  train = ("train", "--task", TASK, "--num-envs", "2", "--iterations", "2")
  clip = ("--motion-file", str(clip_csv), "--seed", "7", "--save-interval", "1")
  run = run_psm(*train, *clip, cwd=tmp_path)
  assert "seed=7" in run.stdout
  (run_dir,) = (tmp_path / "logs" / "rsl_rl" / "g1_tracking").iterdir()
  assert {"model_0.pt", "model_1.pt"} <= {p.name for p in run_dir.glob("model_*.pt")}


def test_psm_cli_refuses_a_clip_for_a_velocity_task(clip_csv: Path, run_psm) -> None:
  train = ("train", "--task", "G1-Velocity-PSM", "--motion-file", str(clip_csv))
  run = run_psm(*train, ok=False)
  assert run.returncode != 0
  assert "has no motion command" in run.stderr


def test_a_fall_costs_the_termination_price(env: ManagerBasedRlEnv) -> None:
  """Only the env that falls pays `termination` (-1000 x dt = -20)."""
  robot = env.scene["robot"]
  pose = robot.data.root_link_pose_w.clone()
  pose[0, 3:] = torch.tensor([0.0, 1.0, 0.0, 0.0])  # upside down: fell over
  robot.write_root_link_pose_to_sim(pose[:1], env_ids=torch.tensor([0]))
  _, reward, terminated, _, _ = env.step(
    torch.zeros(env.num_envs, env.action_manager.total_action_dim)
  )
  assert terminated.tolist() == [True, False]
  per_term = [dict(env.reward_manager.get_active_iterable_terms(i)) for i in (0, 1)]
  assert per_term[0]["termination"] == [-1000.0]  # per second, before dt
  assert per_term[1]["termination"] == [0.0]
  assert reward[0] < -15.0 < reward[1]


def test_resets_stand_at_a_sampled_frame(env: ManagerBasedRlEnv) -> None:
  """The velocity tasks' reset (default pose, at rest); the clip moves on."""
  env.reset()
  robot, motion = env.scene["robot"], motion_of(env)
  torch.testing.assert_close(robot.data.joint_pos, robot.data.default_joint_pos)
  assert robot.data.root_link_lin_vel_w.abs().max() < 1e-4
  # The clip at that frame walks with another pose, which was not written.
  assert (motion.joint_pos - robot.data.joint_pos).abs().max() > 0.05
  assert motion.body_lin_vel_w[:, 0].norm(dim=-1).min() > 0.1


FULL_BODY = "G1-Tracking-FullBody"


def test_full_body_variant_adds_beyondmimic_body_terms() -> None:
  train, play = load_env_cfg(FULL_BODY), load_env_cfg(FULL_BODY, play=True)
  base, stock = load_env_cfg(TASK), unitree_g1_flat_tracking_env_cfg()
  assert set(train.rewards) == set(base.rewards) | set(BODY_TERMS)
  for name in BODY_TERMS:  # mjlab's terms, weights and stds
    assert train.rewards[name] == stock.rewards[name]
  assert "motion_global_root_pos" not in train.rewards  # needs a start on the clip
  style = train.curriculum["style"].params
  assert style["gait_terms"] == BODY_TERMS
  assert style["gait_iters"] == PsmStyleCfg().gait_iters
  assert style["gait_shaping_terms"] == ("foot_clearance", "foot_swing_height")
  assert train.events == base.events and train.terminations == base.terminations
  actor = list(train.observations["actor"].terms)
  assert actor == [*base.observations["actor"].terms, "reference_lower_body"]
  assert actor == list(play.observations["actor"].terms) and not play.curriculum
  lower = train.observations["actor"].terms["reference_lower_body"]
  assert len(lower.params["asset_cfg"].joint_names) == 12
  assert load_runner_cls(FULL_BODY) is TrackingOnPolicyRunner
  assert load_rl_cfg(FULL_BODY).experiment_name == "g1_tracking_full_body"


def test_full_body_terms_track_the_legs_wherever_the_robot_stands(
  clip_csv: Path, tmp_path: Path
) -> None:
  """On the clip's pose the body terms pay 1, moved and turned anywhere (they
  compare anchor-relative poses: the standing reset keeps them meaningful);
  bent knees cost them, not the upper-body imitation."""
  env = tracking_env(clip_csv, tmp_path, 2, task=FULL_BODY)
  try:
    env.reset()
    for _ in range(3):
      obs, reward, *_ = env.step(torch.zeros(2, env.action_manager.total_action_dim))
      assert torch.isfinite(obs["actor"]).all() and torch.isfinite(reward).all()
    motion, robot = motion_of(env), env.scene["robot"]
    assert motion.cfg.body_names[0] == "pelvis"
    terms = {n: env.reward_manager.get_term_cfg(n) for n in (*BODY_TERMS, IMITATION)}
    knees = G1.index(("left_knee_joint", "right_knee_joint"))

    def rewards_at(shift: tuple[float, float], yaw: float, knee: float) -> dict:
      turn = quat_from_euler_xyz(*torch.tensor([[0.0, 0.0, yaw]] * 2).T)
      pos = motion.body_pos_w[:, 0] + torch.tensor([*shift, 0.0])
      robot.write_root_link_pose_to_sim(
        torch.cat([pos, quat_mul(turn, motion.body_quat_w[:, 0])], dim=-1)
      )
      q = motion.joint_pos.clone()
      q[:, knees] += knee
      robot.write_joint_state_to_sim(q, torch.zeros_like(q))
      env.sim.forward()
      motion.update_relative_body_poses()
      return {n: t.func(env, **t.params) for n, t in terms.items()}

    ones = torch.ones(env.num_envs)
    for shift, yaw in (((0.0, 0.0), 0.0), ((0.7, -0.4), 1.2)):
      for name, r in rewards_at(shift, yaw, 0.0).items():
        torch.testing.assert_close(r, ones, atol=1e-4, rtol=0, msg=name)
    bent = rewards_at((0.7, -0.4), 1.2, 0.4)
    for name in BODY_TERMS:
      assert torch.all(bent[name] < 0.99), name
    torch.testing.assert_close(bent[IMITATION], ones, atol=1e-4, rtol=0)
  finally:
    env.close()
