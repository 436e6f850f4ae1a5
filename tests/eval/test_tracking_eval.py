"""Evaluating G1-Tracking: specs, clip windows, rollouts on the clip, the report.

The clip is synthesised (no licensed data): a 4 s LAFAN1-G1 CSV walking a
circle at 0.5 m/s, 201 frames at 50 Hz, all of it one walking segment, so its
1 s windows start at frames 0, 50, 100 and 150. The untrained (zero) policy
falls within about a second, which is all the rollout checks need.
"""

from __future__ import annotations

import json
from dataclasses import fields, replace
from pathlib import Path

import numpy as np
import pytest
import torch

from mjlab_psm.cli import main
from mjlab_psm.eval.disturbances import standard_schedule
from mjlab_psm.eval.env import CommandLimits, EvalEnv, EvalError
from mjlab_psm.eval.policies import PolicySpec, load_policy
from mjlab_psm.eval.protocol import ProtocolCfg, plan
from mjlab_psm.eval.report import write_report
from mjlab_psm.eval.rollout import Rollouts, run_rollouts
from mjlab_psm.eval.run import evaluate, load_schedules
from mjlab_psm.eval.schedules import Schedule
from mjlab_psm.motion import kinematics_for, load_clip
from mjlab_psm.robots import G1

TASK = "G1-Tracking"
SECONDS, CSV_FPS, SPEED, YAW_RATE = 4.0, 30.0, 0.5, 0.2
CFG = ProtocolCfg(
  duration_s=1.0,
  warmup_s=0.2,
  seeds=1,
  envelope="small",
  envelope_push_s=0.2,
  envelope_watch_s=0.6,
)
WARM = 10
"""`CFG.warmup_s` in 50 Hz frames."""


def write_walk(path: Path, yaw_rate: float = YAW_RATE) -> None:
  """A headerless LAFAN1-G1 CSV walking a circle at SPEED, turning at `yaw_rate`."""
  t = np.arange(round(SECONDS * CSV_FPS) + 1) / CSV_FPS
  yaw = yaw_rate * t
  zero = np.zeros_like(t)
  root = np.column_stack(
    [
      SPEED * np.sin(yaw) / yaw_rate,
      SPEED * (1 - np.cos(yaw)) / yaw_rate,
      zero + 0.78,
    ]
  )
  xyzw = np.column_stack([zero, zero, np.sin(yaw / 2), np.cos(yaw / 2)])
  lim = kinematics_for(G1).joint_limits
  phase = np.linspace(0.0, np.pi, len(G1.joint_names))
  joints = np.clip(0.3 * np.sin(2 * np.pi * t[:, None] + phase), lim[:, 0], lim[:, 1])
  np.savetxt(path, np.column_stack([root, xyzw, joints]), fmt="%.7f", delimiter=",")


@pytest.fixture(scope="module")
def clips(tmp_path_factory) -> Path:
  """A directory holding the walk as `walk.csv`."""
  folder = tmp_path_factory.mktemp("clips")
  write_walk(folder / "walk.csv")
  return folder


@pytest.fixture(scope="module", autouse=True)
def motion_cache(tmp_path_factory):
  """Clip conversions go to a temporary cache, not ~/.cache."""
  with pytest.MonkeyPatch.context() as mp:
    cache = tmp_path_factory.mktemp("motions")
    mp.setattr("mjlab_psm.motion.cache.default_cache_dir", lambda: cache)
    yield cache


@pytest.fixture(scope="module")
def schedules(clips) -> list[Schedule]:
  return load_schedules(clips, [], CFG.duration_s, None, scripted=True)


@pytest.fixture(scope="module")
def env(clips):
  env = EvalEnv(TASK, num_envs=2, device="cpu", clip=clips / "walk.csv")
  yield env
  env.close()


def test_spec_names_the_clip_and_refusals_name_the_fix(
  clips, schedules, tmp_path, capsys
):
  spec = PolicySpec.parse(f"t={TASK}@walk:zero")
  assert spec == PolicySpec("t", TASK, None, "walk")
  assert PolicySpec.parse("v=G1-Velocity-Vanilla:zero").clip is None
  with pytest.raises(EvalError, match=f"tracks a clip.*t={TASK}@CLIP:zero"):
    PolicySpec.parse(f"t={TASK}:zero")
  with pytest.raises(EvalError, match="not a clip; drop '@walk'"):
    PolicySpec.parse("v=G1-Velocity-Vanilla@walk:zero")
  # An unknown stem is refused before anything runs, listing the clips.
  with pytest.raises(EvalError, match="no window of a clip 'run'.*evaluated.*: walk"):
    evaluate([f"t={TASK}@run:zero"], schedules, CFG)
  with pytest.raises(SystemExit) as ex:
    main(
      ["eval", "--policy", f"t={TASK}:zero", "--clips", str(clips)]
      + ["--out", str(tmp_path)]
    )
  assert ex.value.code == 1 and "tracks a clip" in capsys.readouterr().err


def test_clip_windows_know_their_frames(clips, schedules):
  windows = [s for s in schedules if s.clip is not None]
  assert [s.start_frame for s in windows] == [0, 50, 100, 150]
  assert all(s.clip == "walk" and s.clip_frames == 201 for s in windows)
  assert windows[0].clip_file == clips / "walk.csv"
  assert {s.clip for s in schedules} == {"walk", None}  # and the scripted ones


def test_tracking_plan(schedules):
  trials = plan([s for s in schedules if s.clip], CFG, None)
  # Window 0 has no clip frames before it for the warm-up: left out.
  by_name = {t.name: t for t in trials if t.group != "envelope"}
  assert sorted(by_name) == ["walk_f0-201_w1", "walk_f0-201_w2", "walk_f0-201_w3"]
  assert all(t.spec.twist is None for t in trials)
  nominal = by_name["walk_f0-201_w1"].spec
  assert nominal.clip_frames == range(50 - WARM, 100) and not nominal.disturbances
  # The envelope follows the clip from the first window it runs.
  envelope = [t.spec for t in trials if t.group == "envelope"]
  assert len(envelope) == 4
  assert all(s.clip_frames == range(50 - WARM, 50 + 40) for s in envelope)


def test_tracking_plan_frames_windows_and_pushes_them_alike():
  def window(start: int) -> Schedule:
    return Schedule(
      f"c_w{start}",
      "forward",
      np.zeros((150, 3)),
      reference=np.zeros((150, 25)),
      clip="c",
      clip_file=Path("c.csv"),
      start_frame=start,
      clip_frames=400,
    )

  cfg = ProtocolCfg(duration_s=3.0, warmup_s=0.2, seeds=1, envelope="none")
  windows = [window(s) for s in (10, 11, 249, 250)]
  assert len(plan(windows, cfg, CommandLimits((-1, 1), (-1, 1), (-1, 1)))) == 8
  # Tracking needs the warm-up and one frame before a window (frame 11 on)
  # and one after it (250 + 150 reaches the clip's 400 frames).
  trials = plan(windows, cfg, None)
  assert [t.name for t in trials] == ["c_w11", "c_w11", "c_w249", "c_w249"]
  nominal, pushed = trials[0].spec, trials[1].spec
  assert nominal.clip_frames == pushed.clip_frames == range(1, 161)
  assert not nominal.disturbances
  assert pushed.disturbances == standard_schedule(0.2, 3.2, cfg.push_impulse)
  with pytest.raises(EvalError, match="no window of clip 'c'"):
    plan([window(5)], cfg, None)
  scripted = Schedule("s", "forward", np.zeros((150, 3)))
  with pytest.raises(EvalError, match="clip windows of its own clip"):
    plan([window(50), scripted], cfg, None)


def test_tracking_rollout_starts_on_the_clip_and_logs_its_twist(env, schedules, clips):
  motion, robot = env.motion, env.robot
  # The same 50 Hz frames: the motion is the clip load_clip reads.
  clip = load_clip(clips / "walk.csv")
  assert motion.motion.time_step_total == clip.num_frames
  np.testing.assert_allclose(motion.motion.joint_pos.numpy(), clip.joint_pos, atol=1e-6)

  trials = plan([s for s in schedules if s.clip], CFG, None)
  specs = [t.spec for t in trials if t.group == "nominal"][:2]
  first = [s.clip_frames.start for s in specs]
  assert first == [40, 90]
  zero = load_policy(PolicySpec("z", TASK, None, "walk"), env)
  frames, poses = [], []

  def recording(obs):
    frames.append(motion.time_steps.clone())
    poses.append(robot.data.joint_pos.clone())
    return zero(obs)

  r = run_rollouts(env, recording, specs, fall_height=0.4)
  frames = torch.stack(frames).numpy()
  # When the policy acts at step k the motion is at clip frame first + k (so
  # frame k is logged with the counter at first + k + 1), the robot having
  # started standing in the default pose, as in the velocity tasks, not in
  # the clip's state.
  torch.testing.assert_close(poses[0], robot.data.default_joint_pos)
  start = motion.motion.joint_pos[[f - 1 for f in first]]
  assert (start - robot.data.default_joint_pos).abs().max() > 0.05
  # The logged command is the clip's twist at those frames, until the fall.
  table = env.twist.table.numpy()
  for i, f in enumerate(first):
    up = r.fall_step[i] + 1 if r.fell[i] else r.length[i]
    assert up > WARM + 5
    np.testing.assert_array_equal(frames[:up, i], f + np.arange(up))
    np.testing.assert_array_equal(r.command[i, :up], table[f : f + up])
  # Frame WARM is the window's first: the twist a velocity policy is given.
  window = next(s for s in schedules if s.start_frame == 50)
  np.testing.assert_allclose(r.command[0, WARM], window.twist[0], atol=1e-5)
  # The twist follows the clip whatever is written.
  before = env.command.clone()
  env.set_command(torch.ones(2, 3))
  torch.testing.assert_close(env.command, before)


def test_envs_refuse_the_other_kind_of_trajectory(env, stock_env):
  with pytest.raises(EvalError, match="tracks its clip: every trajectory"):
    env.start([range(40, 90), None])
  with pytest.raises(EvalError, match="need frames 1 to 199"):
    env.start([range(0, 50)])
  with pytest.raises(EvalError, match="velocity task: no trajectory"):
    stock_env.start([range(40, 90)])
  with pytest.raises(EvalError, match="tracks a clip"):
    EvalEnv(TASK, num_envs=1, device="cpu")


def test_report_with_tracking_and_velocity_policies(schedules, tmp_path):
  metrics = evaluate(
    [f"track={TASK}@walk:zero", "vel=G1-Velocity-Vanilla:zero"],
    schedules,
    CFG,
    progress=False,
  )
  paths = write_report(metrics, tmp_path)
  written = json.loads((tmp_path / "metrics.json").read_text())
  assert written == metrics.to_json()
  track, vel = written["policies"]["track"], written["policies"]["vel"]
  assert (track["task"], track["clip"]) == (TASK, "walk") and vel["clip"] is None
  assert list(track["per_scenario"]) == ["clip/forward"]
  assert track["per_scenario"]["clip/forward"]["trajectories"] == 3
  assert vel["per_scenario"]["clip/forward"]["trajectories"] == 4
  assert {"scripted/lateral", "scripted/turn"} <= set(vel["per_scenario"])
  # Per clip: the velocity policy runs every window of it, the tracking one
  # those that leave room for its warm-up on the clip (3 of 4 here).
  assert list(track["per_clip"]) == list(vel["per_clip"]) == ["walk"]
  assert track["per_clip"]["walk"]["trajectories"] == 3
  assert vel["per_clip"]["walk"]["trajectories"] == 4
  assert track["envelope"]["trials_per_cell"] == 1
  md = (tmp_path / "report.md").read_text()
  assert f"| track | {TASK}@walk |" in md and "| vel | G1-Velocity-Vanilla |" in md
  assert "Tracking policies (TASK@CLIP) follow their clip" in md
  assert "## Per clip" in md and md.count("| walk | ") == 2
  assert tmp_path / "per_clip.png" in paths
  assert all(p.exists() for p in paths)


def test_trackers_given_one_name_are_one_method(clips, tmp_path):
  """One policy per clip, pooled: each clip's figures are those of its own
  policy run alone (same seeds), and the entry names both."""
  write_walk(tmp_path / "turn.csv", yaw_rate=-0.3)
  (tmp_path / "walk.csv").symlink_to(clips / "walk.csv")
  schedules = load_schedules(tmp_path, [], CFG.duration_s, None, scripted=False)
  cfg = replace(CFG, envelope="none")
  pooled = evaluate(
    [f"track={TASK}@walk:zero", f"track={TASK}@turn:zero"],
    schedules,
    cfg,
    progress=False,
  ).to_json()["policies"]
  alone = evaluate([f"track={TASK}@turn:zero"], schedules, cfg, progress=False)
  alone = alone.to_json()
  track, turn = pooled["track"], alone["policies"]["track"]
  assert list(pooled) == ["track"]
  assert (track["clip"], track["policy"]) == ("walk+turn", "zero + zero")
  assert sorted(track["per_clip"]) == ["turn", "walk"]
  assert track["per_clip"]["turn"] == turn["per_clip"]["turn"]
  assert [r for r in track["trajectories"] if r["clip"] == "turn"] == turn[
    "trajectories"
  ]
  assert len(track["trajectories"]) == 2 * len(turn["trajectories"])
  with pytest.raises(EvalError, match="repeat only for tracking policies"):
    evaluate([f"t={TASK}@walk:zero", f"t={TASK}@walk:zero"], schedules, cfg)
  with pytest.raises(EvalError, match=r"given 2 times \(G1-Velocity-Vanilla, "):
    evaluate(["v=G1-Velocity-Vanilla:zero", f"v={TASK}@walk:zero"], schedules, cfg)


def test_rollouts_concat_pads_the_shorter_with_zeros():
  def logs(n: int, steps: int, value: float) -> Rollouts:
    arrays = {
      f.name: np.full((n, steps, *shape), value, dtype=np.float32)
      for f, shape in zip(
        fields(Rollouts), [(3,), (3,), (29,), (3,), (4,), (2, 3), (2, 4)], strict=False
      )
    }
    return Rollouts(**arrays, length=np.full(n, steps), fall_step=np.full(n, -1))

  both = Rollouts.concat([logs(2, 5, 1.0), logs(1, 3, 2.0)])
  assert both.joint_pos.shape == (3, 5, 29) and both.foot_quat.shape == (3, 5, 2, 4)
  np.testing.assert_array_equal(both.length, [5, 5, 3])
  np.testing.assert_array_equal(both.foot_pos[2, :3], 2.0)
  np.testing.assert_array_equal(both.foot_pos[2, 3:], 0.0)
  np.testing.assert_array_equal(both.command[:2], 1.0)
