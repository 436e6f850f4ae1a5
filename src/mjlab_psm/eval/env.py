"""A task's PLAY environment, set up so that only the evaluation moves the robot.

Changes to `load_env_cfg(task, play=True)`:
- every `interval` and `step` event (the random pushes) is removed: the
  evaluation applies its own disturbances; startup and reset randomisation
  (friction, encoder bias, CoM, initial pose) stays, so replicas differ;
- velocity tasks: the velocity command term (`twist`, mjlab's
  `UniformVelocityCommand`) never resamples, has no heading, standing,
  world-frame or forward-only envs and samples zero on reset: the rollout
  writes `vel_command_b` itself every step (`set_command`). Its configured
  ranges are kept as the limits a schedule is clamped to;
- tracking tasks (a `motion` command with a `motion_file`: G1-Tracking,
  G1-Tracking-FullBody) play the clip under evaluation, and their `twist`
  follows it (`ClipTwistCommand`): `set_command` does nothing, there are no
  limits, and `start` puts each env onto its own clip frame instead.
`EvalEnv.motion` (None for a velocity task) is the one switch between the two.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from mjlab.entity import Entity
from mjlab.envs import ManagerBasedRlEnv, ManagerBasedRlEnvCfg
from mjlab.rl import RslRlVecEnvWrapper
from mjlab.tasks.registry import list_tasks, load_env_cfg, load_rl_cfg
from mjlab.tasks.tracking.mdp import MotionCommand
from mjlab.tasks.velocity.mdp import UniformVelocityCommandCfg

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.eval.config import EvalError
from mjlab_psm.robots import G1, RobotSpec
from mjlab_psm.style.config import use_predictor
from mjlab_psm.style.state import TWIST
from mjlab_psm.tasks.tracking.clip import MOTION, use_clip
from mjlab_psm.tasks.tracking.clip import tracks_clip as config_tracks_clip
from mjlab_psm.tasks.weights import set_reward_weights


@dataclass(frozen=True)
class CommandLimits:
  """Per-axis (low, high) command limits of the task's play config."""

  lin_vel_x: tuple[float, float]
  lin_vel_y: tuple[float, float]
  ang_vel_z: tuple[float, float]

  def clamp(self, twist: np.ndarray) -> np.ndarray:
    """(T, 3) twists clipped to the limits, axis by axis."""
    lo, hi = np.array([self.lin_vel_x, self.lin_vel_y, self.ang_vel_z]).T
    return np.clip(twist, lo, hi)


def check_task(task: str) -> None:
  if task not in list_tasks():
    raise EvalError(f"unknown task {task!r}; known: {', '.join(sorted(list_tasks()))}")


def tracks_clip(task: str) -> bool:
  """Whether `task` tracks a reference clip (a `motion` command with a file)."""
  check_task(task)
  return config_tracks_clip(load_env_cfg(task, play=True))


def eval_env_cfg(
  task: str, num_envs: int, seed: int, clip: Path | None = None
) -> tuple[ManagerBasedRlEnvCfg, CommandLimits | None]:
  """The task's play config for evaluation (module doc), and its command
  limits: None for a tracking task, which plays `clip` (and needs one)."""
  check_task(task)
  cfg = load_env_cfg(task, play=True)
  if config_tracks_clip(cfg):
    _play_clip(cfg, task, clip)
    limits = None
  elif clip is not None:
    raise EvalError(f"task {task!r} is not a tracking task: it takes no clip")
  else:
    limits = _free_command(cfg, task)
  cfg.events = {
    k: e for k, e in cfg.events.items() if e.mode not in ("interval", "step")
  }
  cfg.scene.num_envs = num_envs
  cfg.seed = seed
  return cfg, limits


def _play_clip(cfg: ManagerBasedRlEnvCfg, task: str, clip: Path | None) -> None:
  if clip is None:
    raise EvalError(f"task {task!r} tracks a clip: give it one (TASK@CLIP)")
  use_clip(cfg, task, clip)


def _free_command(cfg: ManagerBasedRlEnvCfg, task: str) -> CommandLimits:
  """Hand the velocity command to the rollout; returns its play ranges."""
  twist = cfg.commands.get(TWIST)
  if not isinstance(twist, UniformVelocityCommandCfg):
    raise EvalError(
      f"task {task!r} has no velocity command term {TWIST!r} "
      "(UniformVelocityCommandCfg) nor a motion command: it is neither a velocity "
      "nor a tracking task"
    )
  r = twist.ranges
  limits = CommandLimits(tuple(r.lin_vel_x), tuple(r.lin_vel_y), tuple(r.ang_vel_z))
  twist.resampling_time_range = (1.0e9, 1.0e9)
  twist.heading_command = False
  twist.ranges = UniformVelocityCommandCfg.Ranges((0.0, 0.0), (0.0, 0.0), (0.0, 0.0))
  twist.rel_standing_envs = 0.0
  twist.rel_heading_envs = 0.0
  twist.rel_world_envs = 0.0
  twist.rel_forward_envs = 0.0
  twist.init_velocity_prob = 0.0
  twist.debug_vis = False
  return limits


class EvalEnv:
  """The built environment and the handles a rollout reads and writes.

  `clip`: the clip file a tracking task plays (required there, refused for a
  velocity task). `predictor`: the predictor a PSM task's style terms run
  instead of the bundled one. `reward_weights`: full-strength weights of
  reward terms by name (`tasks.weights`).
  """

  def __init__(
    self,
    task: str,
    num_envs: int,
    device: str,
    seed: int = 0,
    robot: RobotSpec = G1,
    clip: Path | None = None,
    predictor: Path | None = None,
    reward_weights: Mapping[str, float] | None = None,
  ):
    cfg, self.limits = eval_env_cfg(task, num_envs, seed, clip)
    if predictor is not None:
      use_predictor(cfg, task, predictor)
    set_reward_weights(cfg, task, reward_weights or {})
    self.task = task
    self.agent_cfg = load_rl_cfg(task)
    self.env = ManagerBasedRlEnv(cfg=cfg, device=device)
    if abs(1.0 / self.env.step_dt - CONTROL_FPS) > 1e-6:
      self.env.close()
      raise EvalError(
        f"task {task!r} runs at {1 / self.env.step_dt:g} Hz, not {CONTROL_FPS:g}"
      )
    self.vec = RslRlVecEnvWrapper(self.env, clip_actions=self.agent_cfg.clip_actions)
    self.robot: Entity = self.env.scene["robot"]
    self.twist = self.env.command_manager.get_term(TWIST)
    # A tracking task's motion command; None for a velocity task.
    self.motion: MotionCommand | None = (
      self.env.command_manager.get_term(MOTION) if self.limits is None else None
    )
    self.joint_ids = self.robot.find_joints(robot.joint_names, preserve_order=True)[0]
    self.site_ids = self.robot.find_sites(robot.foot_sites, preserve_order=True)[0]

  @property
  def num_envs(self) -> int:
    return self.env.num_envs

  @property
  def device(self) -> str:
    return self.env.device

  @property
  def step_dt(self) -> float:
    return self.env.step_dt

  @property
  def command(self) -> torch.Tensor:
    """(N, 3) yaw-frame twist command in force, as the policy observes it."""
    return self.twist.command

  def obs_dims(self, group: str) -> list[tuple[str, int]]:
    """(term, size) of an observation group."""
    om = self.env.observation_manager
    if group not in om.active_terms:
      raise EvalError(f"task {self.task!r} has no observation group {group!r}")
    sizes = om.group_obs_term_dim[group]
    return [
      (n, int(torch.Size(s).numel()))
      for n, s in zip(om.active_terms[group], sizes, strict=True)
    ]

  def set_command(self, twist: torch.Tensor) -> None:
    """Write (N, 3) yaw-frame twists into a velocity task's command term; a
    tracking task's follows its clip, so nothing is written there."""
    if self.motion is not None:
      return
    term = self.twist
    term.vel_command_b[:] = twist
    term.is_standing_env[:] = False
    term.is_heading_env[:] = False
    term.is_world_env[:] = False

  def start(self, clip_frames: Sequence[range | None]) -> None:
    """Put env i where trajectory i begins, right after the batch reset.

    A velocity task starts as reset (at rest, command zero): every entry must
    be None. A tracking task's robot starts as reset too (G1-Tracking writes
    no clip state: `ClipMotionCommandCfg.reset_to_clip`), and env i's clip is
    set to frame `clip_frames[i].start - 1` (`reset_to_frame`), then its frame
    counter advances once as mjlab's own reset advances it, so that step k
    shows the policy the command and reference of frame `clip_frames[i][k]`.
    The counter ends at `clip_frames[i].stop`, which must stay inside the
    clip: at its end the play clip loops.
    """
    tracking = self.motion is not None
    if any((f is not None) != tracking for f in clip_frames):
      what = "tracks its clip: every" if tracking else "is a velocity task: no"
      raise EvalError(f"task {self.task!r} {what} trajectory follows clip frames")
    if not tracking:
      return
    total = self.motion.motion.time_step_total
    for f in clip_frames:
      if f.start < 1 or f.stop >= total:
        raise EvalError(
          f"task {self.task!r}: clip frames [{f.start}, {f.stop}) need frames "
          f"1 to {total - 2} of its {total}-frame clip"
        )
    ids = torch.arange(len(clip_frames), device=self.device)
    starts = torch.tensor([f.start for f in clip_frames], device=self.device)
    for first in starts.unique().tolist():
      self.motion.reset_to_frame(ids[starts == first], first - 1)
    # The tail of mjlab's `reset()`: state to the sim, kinematics, command
    # update at dt = 0 (the frame counter's advance), sensors.
    env = self.env
    env.scene.write_data_to_sim()
    env.sim.forward()
    env.command_manager.compute(dt=0.0, env_ids=ids)
    env.sim.sense()

  def close(self) -> None:
    self.env.close()
