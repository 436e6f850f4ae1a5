"""Clip-tracking terms for G1-Tracking: one reference clip, indexed by time.

- `ClipMotionCommandCfg`: mjlab's `MotionCommandCfg`, fed any clip `load_clip`
  reads, through `motion.cache.tracking_npz` (mjlab's `MotionLoader` reads
  only npz and plays one frame per control step).
- `ClipTwistCommandCfg`: the velocity command read off the clip, so the
  velocity tasks' rewards and `command` observation work unchanged.
- `motion_phase`, `reference_joint_pos`: what the actor sees of the clip.
- `imitation_upper_body`: PSM's r_up kernel against the clip's pose instead of
  the predictor's forecast.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property
from typing import TYPE_CHECKING

import torch
from mjlab.managers.command_manager import CommandTerm, CommandTermCfg
from mjlab.managers.reward_manager import RewardTermCfg
from mjlab.managers.scene_entity_config import SceneEntityCfg
from mjlab.tasks.tracking.mdp import MotionCommand, MotionCommandCfg

from mjlab_psm.features.offline import command_twist
from mjlab_psm.motion.cache import tracking_npz
from mjlab_psm.motion.clip import Clip
from mjlab_psm.robots import ROBOTS
from mjlab_psm.style.kernels import joint_sigmas, pose_kernel
from mjlab_psm.tasks.tracking.clip import MOTION

if TYPE_CHECKING:
  from mjlab.envs import ManagerBasedRlEnv


@dataclass(kw_only=True)
class ClipMotionCommandCfg(MotionCommandCfg):
  """mjlab's motion command; `motion_file` may be any clip `load_clip` reads."""

  cache_dir: str = ""
  """Converted clips; empty: `$XDG_CACHE_HOME/mjlab-psm/motions` (~/.cache)."""
  robot: str = "unitree_g1"
  """Key of the robot spec in `mjlab_psm.robots.ROBOTS`, for the conversion."""
  reset_to_clip: bool = True
  """Write the clip's state at the sampled frame into the robot at each
  resample (mjlab's reference-state initialisation); False leaves the robot as
  the reset events put it and only moves the clip's frame."""

  def build(self, env: ManagerBasedRlEnv) -> MotionCommand:
    if not self.motion_file:
      raise ValueError("no clip: set --env.commands.motion.motion-file PATH")
    npz = tracking_npz(self.motion_file, ROBOTS[self.robot], self.cache_dir)
    return ClipMotionCommand(replace(self, motion_file=str(npz)), env)


class ClipMotionCommand(MotionCommand):
  """mjlab's motion command, with its reset-state write optional."""

  cfg: ClipMotionCommandCfg

  def _write_reference_state_to_sim(self, *args, **kwargs) -> None:
    if self.cfg.reset_to_clip:
      super()._write_reference_state_to_sim(*args, **kwargs)


def reference_twist(motion: MotionCommand, dt: float) -> torch.Tensor:
  """(T, 3) the clip's root twist per frame, in the clip root's yaw frame and
  smoothed over a gait cycle: the same function `features` applies to clips.

  Body 0 is the root, as `MotionCommand` assumes when it writes reset states.
  """
  m = motion.motion
  clip = Clip(
    name="reference",
    fps=1.0 / dt,
    root_pos=m.body_pos_w[:, 0].cpu().numpy(),
    root_quat=m.body_quat_w[:, 0].cpu().numpy(),
    joint_pos=m.joint_pos.cpu().numpy(),
  )
  return command_twist(clip).to(motion.device)


@dataclass(kw_only=True)
class ClipTwistCommandCfg(CommandTermCfg):
  """A velocity command (vx, vy, wz) that follows the reference clip."""

  resampling_time_range: tuple[float, float] = (1.0e9, 1.0e9)
  motion_command_name: str = MOTION

  def build(self, env: ManagerBasedRlEnv) -> ClipTwistCommand:
    return ClipTwistCommand(self, env)


class ClipTwistCommand(CommandTerm):
  """The clip's twist at the motion command's current frame.

  Like `UniformVelocityCommand.vel_command_b` it is a body-frame command: the
  clip root's velocity in its own yaw frame, which the rewards compare with the
  robot's body-frame velocity. Heading drift against the clip thus never turns
  into a sideways command. It holds no state: every read indexes the motion
  command's time step, so it cannot lag behind it whatever the term order.
  """

  cfg: ClipTwistCommandCfg

  @property
  def motion(self) -> MotionCommand:
    return self._env.command_manager.get_term(self.cfg.motion_command_name)

  @cached_property
  def table(self) -> torch.Tensor:
    """(T, 3) per clip frame; built on first read, when the motion term exists."""
    return reference_twist(self.motion, self._env.step_dt)

  @property
  def command(self) -> torch.Tensor:
    return self.table[self.motion.time_steps]

  def _update_metrics(self) -> None:
    """Velocity errors are the rewards' business, as in the velocity tasks."""

  def _resample_command(self, env_ids: torch.Tensor) -> None:
    """The motion command resamples the frame; the twist follows it."""

  def _update_command(self, env_ids: torch.Tensor | None) -> None:
    """Nothing to advance: `command` reads the motion command's frame."""


def motion_phase(env: ManagerBasedRlEnv, command_name: str) -> torch.Tensor:
  """(N, 1) frame / number of frames, in [0, 1): where the reference is."""
  motion: MotionCommand = env.command_manager.get_term(command_name)
  return (motion.time_steps.float() / motion.motion.time_step_total)[:, None]


def reference_joint_pos(
  env: ManagerBasedRlEnv, command_name: str, asset_cfg: SceneEntityCfg
) -> torch.Tensor:
  """The clip's joint angles at the current frame minus the default pose (as
  `joint_pos_rel` gives the robot's own), for the joints of `asset_cfg`."""
  motion: MotionCommand = env.command_manager.get_term(command_name)
  ids = asset_cfg.joint_ids
  default = env.scene[asset_cfg.name].data.default_joint_pos
  return motion.joint_pos[:, ids] - default[:, ids]


class imitation_upper_body:
  """r_imit = exp(-(1/J) sum_j (q_j - qref_j)^2 / sigma_j^2) over `asset_cfg`'s
  joints, qref the clip's pose at the motion command's frame.

  The kernel of PSM's `style_upper_body`, so the two targets compare on equal
  terms; `sigma` maps joint-name patterns to radians or is one float.
  """

  def __init__(self, cfg: RewardTermCfg, env: ManagerBasedRlEnv):
    names = cfg.params["asset_cfg"].joint_names
    sigma = joint_sigmas(cfg.params["sigma"], names)
    self.sigma = torch.tensor(sigma, device=env.device)

  def __call__(
    self,
    env: ManagerBasedRlEnv,
    command_name: str,
    sigma: dict[str, float] | float,
    asset_cfg: SceneEntityCfg,
  ) -> torch.Tensor:
    del sigma
    motion: MotionCommand = env.command_manager.get_term(command_name)
    ids = asset_cfg.joint_ids
    q = env.scene[asset_cfg.name].data.joint_pos[:, ids]
    return pose_kernel(q, motion.joint_pos[:, ids], self.sigma)
