"""PSM's matching rewards: exponential kernels against the frozen predictor,
and against the clips' steps and arm swing at the commanded speed.

All but `style_arm_swing` read what they match from the `StyleState` command
term, so they hold no state of their own and may sit at weight 0 (mjlab then
skips them) without freezing anything; `style_arm_swing` keeps its own window,
which only it reads. Until a forecast from a full 25-step history exists after
a reset, and wherever a value is not finite, the forecast's rewards are 0 (and
counted).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import torch
from mjlab.managers.reward_manager import RewardTermCfg

from mjlab_psm.constants import CONTROL_FPS, GAIT_NAMES
from mjlab_psm.style.cuda_graph import GraphedStep
from mjlab_psm.style.kernels import joint_sigmas, pose_kernel
from mjlab_psm.style.reads import index_or_slice
from mjlab_psm.style.state import StyleState
from mjlab_psm.style.update import compiled

if TYPE_CHECKING:
  from mjlab.envs import ManagerBasedRlEnv


def masked_pose_reward(
  q: torch.Tensor, target: torch.Tensor, sigma: torch.Tensor, valid: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor]:
  """(r_up, NaN count): the pose kernel, zero where no forecast is `valid` or
  the reward is NaN.

  The kernel maps any error, even an infinite one, into [0, 1] or NaN, so NaN
  is the one non-finite value there is to catch.
  """
  reward = pose_kernel(q, target, sigma)
  nan = torch.isnan(reward)
  return torch.where(valid & ~nan, reward, 0.0), nan.sum()


class style_upper_body:
  """r_up = exp(-(1/J) sum_j (q_j - qhat_j)^2 / sigma_j^2) over the upper body.

  `sigma` maps joint-name patterns to radians (mjlab's regex-dict style) or is
  one float for all joints. Each call returns the term's own buffer, which
  the next call overwrites (the reward manager only reads it); where the
  state replays CUDA graphs (`StyleState.graphed`) the call is one too, and with
  `compile` the kernel and mask are compiled.
  """

  def __init__(self, cfg: RewardTermCfg, env: ManagerBasedRlEnv):
    state = env.command_manager.get_term(cfg.params["command_name"])
    assert isinstance(state, StyleState), "command_name must name a StyleState term"
    names = [state.layout.target_names[i] for i in range(state.layout.num_upper)]
    sigma = joint_sigmas(cfg.params["sigma"], names)
    self.state = state
    self.sigma = torch.tensor(sigma, device=env.device)
    self.upper_ids = index_or_slice(state.reads.upper_joint_ids, env.device)
    self.reward = torch.zeros(env.num_envs, device=env.device)
    self._reward = compiled(masked_pose_reward, state.cfg.compile)
    self._write: Callable[[], None] = self._write_reward
    if state.graphed:
      self._write = GraphedStep(self._write_reward, self._writes())

  def __call__(
    self, env: ManagerBasedRlEnv, command_name: str, sigma: dict[str, float] | float
  ) -> torch.Tensor:
    del env, command_name, sigma  # read when the term was built
    self._write()
    return self.reward

  def _writes(self) -> tuple[torch.Tensor, ...]:
    """Every tensor `_write_reward` writes."""
    return self.reward, self.state.match.nonfinite_rewards

  def _write_reward(self) -> None:
    state = self.state
    q = state.robot.data.joint_pos[:, self.upper_ids]
    target = state.command[:, : state.layout.num_upper]
    reward, nan = self._reward(q, target, self.sigma, state.buffers.forecast_valid)
    self.reward.copy_(reward)
    state.match.nonfinite_rewards += nan


@dataclass(frozen=True)
class HumanSwing:
  """The clips' shoulder swing as a function of commanded speed v (m/s): the
  std of each shoulder's pitch over the trailing `window_s`, a line through
  its median per 0.1 m/s over 0.2-1.2 m/s of the training clips (held-out
  subject left out), as `results/arm_swing_targets.py` fits it."""

  amplitude_at_rest: float = 0.042
  amplitude_per_speed: float = 0.130
  """Std (rad) = amplitude_at_rest + amplitude_per_speed * v."""
  speed_range: tuple[float, float] = (0.2, 1.2)
  """Commands slower than this carry no swing target (reward 0); faster ones
  take the fit's value at the top of the range."""
  window_s: float = 1.0
  """The trailing window (s) the std is taken over."""
  joints: tuple[str, ...] = ("left_shoulder_pitch_joint", "right_shoulder_pitch_joint")
  """The swinging joints, each asked for the same std (mirror symmetry)."""

  def target(self, speed: torch.Tensor) -> torch.Tensor:
    """The std (rad) the clips swing each joint with at `speed`."""
    v = speed.clamp(max=self.speed_range[1])
    return self.amplitude_at_rest + self.amplitude_per_speed * v

  def reward(
    self, std: torch.Tensor, speed: torch.Tensor, sigma: float
  ) -> torch.Tensor:
    """exp(-mean_j max(target - std_j, 0)^2 / sigma^2) of the joints' window
    stds (..., J) at commanded `speed` (...); 0 under the speed range."""
    short = (self.target(speed)[..., None] - std).clamp(min=0.0)
    reward = torch.exp(-(short / sigma).square().mean(-1))
    return torch.where(speed > self.speed_range[0], reward, 0.0)


def commanded_speed(env: ManagerBasedRlEnv, state: StyleState) -> torch.Tensor:
  """(N,) planar speed of the velocity command the style state reads."""
  cmd = env.command_manager.get_command(state.cfg.twist_command_name)
  return torch.linalg.norm(cmd[:, :2], dim=-1)


class style_arm_swing:
  """exp(-(1/J) sum_j max(s*(v) - std q_j, 0)^2 / sigma^2) over the shoulders'
  pitch, the stds over the trailing `swing.window_s`: at least the training
  clips' swing s*(v) at the commanded speed v (`HumanSwing`). One-sided
  because subjects swing more than the fit as often as not (the held-out
  one does); r_up still asks for the forecast's pose and phase.

  Like the step rewards, the target follows the command, not the forecast:
  the forecast's swing follows the robot's legs, and a forecast-referenced
  swing pays a trained policy's small swing more than the clips' own
  (results/predictor_sources/README.md, "A reward for the arm swing"). The
  term keeps its own window of angles, so it counts only while called
  (weight != 0: mjlab skips a term at weight 0); it is 0 until the window is
  full after a reset and for commands slower than `swing.speed_range`.
  """

  def __init__(self, cfg: RewardTermCfg, env: ManagerBasedRlEnv):
    state = env.command_manager.get_term(cfg.params["command_name"])
    assert isinstance(state, StyleState), "command_name must name a StyleState term"
    sigma, swing = cfg.params["sigma"], cfg.params["swing"]
    if not sigma > 0:
      raise ValueError(f"style_arm_swing: sigma must be > 0 (rad), got {sigma}")
    self.window = round(swing.window_s * CONTROL_FPS)
    if self.window < 2:
      raise ValueError(f"style_arm_swing: window_s {swing.window_s} is under two steps")
    ids = state.robot.find_joints(swing.joints, preserve_order=True)[0]
    self.state, self.joint_ids = state, index_or_slice(list(ids), env.device)
    self.angles = torch.zeros(env.num_envs, self.window, len(ids), device=env.device)
    """(N, window, J) ring of the joints' angles."""
    self.slot = 0
    self.filled = torch.zeros(env.num_envs, dtype=torch.long, device=env.device)
    """Steps in the window since the env's reset (capped at its length)."""

  def reset(self, env_ids: torch.Tensor | slice | None = None) -> None:
    self.filled[slice(None) if env_ids is None else env_ids] = 0

  def __call__(
    self, env: ManagerBasedRlEnv, command_name: str, sigma: float, swing: HumanSwing
  ) -> torch.Tensor:
    del command_name  # read when the term was built
    self.angles[:, self.slot] = self.state.robot.data.joint_pos[:, self.joint_ids]
    self.slot = (self.slot + 1) % self.window
    self.filled.add_(1).clamp_(max=self.window)
    reward = swing.reward(self.angles.std(1), commanded_speed(env, self.state), sigma)
    ok = self.filled >= self.window
    finite = torch.isfinite(reward)
    self.state.match.nonfinite_rewards += (ok & ~finite).sum()
    return torch.where(ok & finite, reward, 0.0)


class style_gait:
  """r_gait,i = exp(-(b_i - bhat_i)^2 / sigma_i^2) for one gait descriptor.

  b_i is measured from the simulator by the feature code used on clips, and
  all gait kernels are computed together once per step
  (`StyleState.gait_rewards`): `sigma` is read when the term is built.
  """

  def __init__(self, cfg: RewardTermCfg, env: ManagerBasedRlEnv):
    descriptor, sigma = cfg.params["descriptor"], cfg.params["sigma"]
    if descriptor not in GAIT_NAMES:
      raise KeyError(f"unknown gait descriptor {descriptor!r}; known: {GAIT_NAMES}")
    if not (math.isfinite(sigma) and sigma != 0):
      # Then a NaN reward is exactly a NaN error, which the shared mask catches.
      raise ValueError(f"sigma of {descriptor} must be finite and non-zero: {sigma}")
    state = env.command_manager.get_term(cfg.params["command_name"])
    assert isinstance(state, StyleState), "command_name must name a StyleState term"
    self.column = state.layout.num_upper + GAIT_NAMES.index(descriptor)
    known = float(state.gait_sigma[self.column])
    if math.isfinite(known) and known != torch.tensor(sigma).float().item():
      raise ValueError(
        f"two style_gait terms for {descriptor} with sigma {known} and {sigma}: "
        "one StyleState keeps one kernel width per descriptor"
      )
    state.gait_sigma[self.column] = sigma

  def __call__(
    self, env: ManagerBasedRlEnv, command_name: str, descriptor: str, sigma: float
  ) -> torch.Tensor:
    del descriptor, sigma
    state: StyleState = env.command_manager.get_term(command_name)
    return state.gait_rewards()[:, self.column]


@dataclass(frozen=True)
class HumanSteps:
  """The clips' steps as functions of planar speed v (m/s): lines through
  the median stride and period per 0.1 m/s over 0.2-1.2 m/s of the training
  clips (held-out subject left out), as `results/step_targets.py` fits them
  (results/README.md, "A reward that prefers the human gait")."""

  stride_at_rest: float = 0.184
  stride_per_speed: float = 0.341
  """Stride (m) = stride_at_rest + stride_per_speed * v."""
  period_at_rest: float = 0.780
  period_per_speed: float = -0.253
  """Period (s) between touchdowns = period_at_rest + period_per_speed * v."""
  speed_range: tuple[float, float] = (0.2, 1.2)
  """Commands slower than this carry no step target (reward 0); faster ones
  take the fit's value at the top of the range."""
  max_age_s: float = 1.2
  """A touchdown older than this is no step (reward 0): no stepping, no pay."""

  def targets(self, speed: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """(stride, period) the clips take at `speed`."""
    v = speed.clamp(max=self.speed_range[1])
    stride = self.stride_at_rest + self.stride_per_speed * v
    return stride, self.period_at_rest + self.period_per_speed * v


def style_step(
  env: ManagerBasedRlEnv,
  command_name: str,
  quantity: Literal["stride", "period"],
  sigma: float,
  steps: HumanSteps,
) -> torch.Tensor:
  """exp(-((x - x*(v)) / sigma)^2) of the latest touchdown's stride or period
  x (held by `StyleState`) against the clips' at the commanded speed v.

  The target follows the command, not the robot's legs, so that a policy
  whose short quick steps make the predictor forecast short quick steps is
  still asked for the clips' stride and cadence. Zero for commands slower
  than `steps.speed_range`, before the touchdowns that the quantity needs
  (one for a stride, two for a period) and once the latest is stale.
  """
  state: StyleState = env.command_manager.get_term(command_name)
  speed = commanded_speed(env, state)
  stride, period = steps.targets(speed)
  held = state.buffers.step_state
  value, target = (
    (held.stride, stride) if quantity == "stride" else (held.period, period)
  )
  needed = 1.0 if quantity == "stride" else 2.0
  ok = (
    (speed > steps.speed_range[0])
    & (held.count >= needed)
    & (held.age <= steps.max_age_s * CONTROL_FPS)
  )
  return torch.where(ok, torch.exp(-((value - target) / sigma).square()), 0.0)
