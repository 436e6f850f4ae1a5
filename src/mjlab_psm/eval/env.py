"""A task's PLAY environment, set up so that only the evaluation moves the robot.

Changes to `load_env_cfg(task, play=True)`:
- every `interval` and `step` event (the random pushes) is removed: the
  evaluation applies its own disturbances; startup and reset randomisation
  (friction, encoder bias, CoM, initial pose) stays, so replicas differ;
- the velocity command term (`twist`, mjlab's `UniformVelocityCommand`) never
  resamples, has no heading, standing, world-frame or forward-only envs and
  samples zero on reset: the rollout writes `vel_command_b` itself every step.
  Its configured ranges are kept as the limits a schedule is clamped to.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from mjlab.entity import Entity
from mjlab.envs import ManagerBasedRlEnv, ManagerBasedRlEnvCfg
from mjlab.rl import RslRlVecEnvWrapper
from mjlab.tasks.registry import list_tasks, load_env_cfg, load_rl_cfg
from mjlab.tasks.velocity.mdp import UniformVelocityCommandCfg

from mjlab_psm.features.layout import FPS
from mjlab_psm.robots import G1, RobotSpec

TWIST = "twist"


class EvalError(ValueError):
  """Bad evaluation input (file, task, policy); the message says what to fix."""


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


def eval_env_cfg(
  task: str, num_envs: int, seed: int
) -> tuple[ManagerBasedRlEnvCfg, CommandLimits]:
  """The task's play config for evaluation (module doc), and its command limits."""
  check_task(task)
  cfg = load_env_cfg(task, play=True)
  twist = cfg.commands.get(TWIST)
  if not isinstance(twist, UniformVelocityCommandCfg):
    raise EvalError(
      f"task {task!r} has no velocity command term {TWIST!r} "
      "(UniformVelocityCommandCfg): it is not a velocity task"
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
  cfg.events = {
    k: e for k, e in cfg.events.items() if e.mode not in ("interval", "step")
  }
  cfg.scene.num_envs = num_envs
  cfg.seed = seed
  return cfg, limits


class EvalEnv:
  """The built environment and the handles a rollout reads and writes."""

  def __init__(
    self, task: str, num_envs: int, device: str, seed: int = 0, robot: RobotSpec = G1
  ):
    cfg, self.limits = eval_env_cfg(task, num_envs, seed)
    self.task = task
    self.agent_cfg = load_rl_cfg(task)
    self.env = ManagerBasedRlEnv(cfg=cfg, device=device)
    if abs(1.0 / self.env.step_dt - FPS) > 1e-6:
      self.env.close()
      raise EvalError(f"task {task!r} runs at {1 / self.env.step_dt:g} Hz, not {FPS:g}")
    self.vec = RslRlVecEnvWrapper(self.env, clip_actions=self.agent_cfg.clip_actions)
    self.robot: Entity = self.env.scene["robot"]
    self.twist = self.env.command_manager.get_term(TWIST)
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
    """Write (N, 3) yaw-frame twists into the command term."""
    term = self.twist
    term.vel_command_b[:] = twist
    term.is_standing_env[:] = False
    term.is_heading_env[:] = False
    term.is_world_env[:] = False

  def close(self) -> None:
    self.env.close()
