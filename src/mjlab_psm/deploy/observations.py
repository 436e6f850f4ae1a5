"""The actor's observation vector, built from MjData term by term as the contract says.

Each term (`TERMS`) reads the plant's state as mjlab's velocity task defines it:
- base_lin_vel, base_ang_vel: the robot's MJCF velocimeter and gyro at its
  pelvis IMU site (`imu_lin_vel`, `imu_ang_vel`), site frame, m/s and rad/s;
- projected_gravity: the unit gravity direction in the root body's frame;
- joint_pos: joint angles less the contract's default pose (rad), with the
  encoder bias where one is simulated; joint_vel: joint rates (rad/s);
- actions: the policy's previous output, raw (zero before the first);
- command: the (vx, vy, wz) twist command, yaw frame;
- foot_contact: (left, right) 1.0 where the foot touches the ground in
  MuJoCo's contact list, as mjlab's contact sensor reports it: the list the
  last physics substep found, 5 ms before the state the other terms read
  (`Plant.foot_contact`).

Then, as mjlab's observation manager does, each term may be corrupted
(`ObservationNoise`, off by default), is clipped, scaled, and stacked over its
history (oldest frame first; the first frame after a reset fills it).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import torch
from mjlab.tasks.registry import load_env_cfg
from mjlab.utils.noise import NoiseCfg

from mjlab_psm.deploy.contract import ObsTerm, PolicyContract
from mjlab_psm.deploy.plant import Plant

GRAVITY_DIRECTION = np.array([0.0, 0.0, -1.0])


@dataclass
class Inputs:
  """What the observation reads besides MjData."""

  command: np.ndarray
  """(3,) twist command."""
  last_action: np.ndarray
  """(J,) the previous raw action."""
  encoder_bias: np.ndarray
  """(J,) added to the measured joint angles."""


def _base_lin_vel(plant: Plant, c: PolicyContract, x: Inputs) -> np.ndarray:
  return plant.sensor("imu_lin_vel")


def _base_ang_vel(plant: Plant, c: PolicyContract, x: Inputs) -> np.ndarray:
  return plant.sensor("imu_ang_vel")


def _projected_gravity(plant: Plant, c: PolicyContract, x: Inputs) -> np.ndarray:
  return plant.root_rotation().T @ GRAVITY_DIRECTION


def _joint_pos(plant: Plant, c: PolicyContract, x: Inputs) -> np.ndarray:
  return plant.data.qpos[plant.qpos_ids] + x.encoder_bias - c.default_joint_pos


def _joint_vel(plant: Plant, c: PolicyContract, x: Inputs) -> np.ndarray:
  return plant.data.qvel[plant.dof_ids].copy()


TERMS: dict[str, Callable[[Plant, PolicyContract, Inputs], np.ndarray]] = {
  "base_lin_vel": _base_lin_vel,
  "base_ang_vel": _base_ang_vel,
  "projected_gravity": _projected_gravity,
  "joint_pos": _joint_pos,
  "joint_vel": _joint_vel,
  "actions": lambda plant, c, x: x.last_action.copy(),
  "command": lambda plant, c, x: x.command.copy(),
  "foot_contact": lambda plant, c, x: plant.foot_contact.copy(),
}
"""Term name -> its value from the plant (module doc); the keys are
`contract.TERM_SIZES`'."""


@dataclass(frozen=True)
class ObservationNoise:
  """The task's training-time corruption of the actor's terms (mjlab noise
  configs, by term name) and its encoder-bias range (rad, per joint, drawn once
  per trajectory)."""

  terms: dict[str, NoiseCfg]
  encoder_bias: tuple[float, float]

  @staticmethod
  def from_task(task: str) -> ObservationNoise:
    """The training config's: the play config switches corruption off."""
    cfg = load_env_cfg(task, play=False)
    actor = cfg.observations["actor"]
    terms = {
      name: t.noise
      for name, t in actor.terms.items()
      if actor.enable_corruption and isinstance(t.noise, NoiseCfg)
    }
    event = cfg.events.get("encoder_bias")
    bias = tuple(event.params["bias_range"]) if event is not None else (0.0, 0.0)
    return ObservationNoise(terms, bias)


class ObservationBuilder:
  """The contract's observation vector from the plant's state (module doc)."""

  def __init__(
    self,
    plant: Plant,
    contract: PolicyContract,
    noise: ObservationNoise | None = None,
  ):
    self.plant, self.contract, self.noise = plant, contract, noise
    self.history: dict[str, deque] = {}

  def reset(self) -> None:
    """Forget the history (a new trajectory)."""
    self.history = {}

  def __call__(self, inputs: Inputs) -> np.ndarray:
    """(obs_dim,) float32: every term, processed, in the contract's order."""
    parts = []
    for term in self.contract.terms:
      value = np.asarray(TERMS[term.name](self.plant, self.contract, inputs), float)
      parts.append(self._stack(term, self._process(term, value)))
    return np.concatenate(parts).astype(np.float32)

  def _process(self, term: ObsTerm, value: np.ndarray) -> np.ndarray:
    """Noise (mjlab's own `NoiseCfg.apply`), clip, scale."""
    noise = self.noise.terms.get(term.name) if self.noise else None
    if noise is not None:
      value = noise.apply(torch.from_numpy(value[None])).numpy()[0]
    if np.isfinite(term.clip).any():
      value = np.clip(value, *term.clip)
    return value * term.scale

  def _stack(self, term: ObsTerm, value: np.ndarray) -> np.ndarray:
    if term.history <= 0:
      return value
    frames = self.history.get(term.name)
    if frames is None:
      frames = self.history[term.name] = deque([value] * term.history, term.history)
    else:
      frames.append(value)
    return np.concatenate(frames)
