"""Closed-loop trajectories of an ONNX policy in plain MuJoCo, logged as eval logs them.

Step k of a trajectory, as in `mjlab_psm.eval.rollout`: the policy acts on an
observation that carries command u[k], the disturbances scheduled at k change
the root's velocity, the plant runs one control step (`Plant.step`), and the
state after it is frame k of the `Rollouts` (yaw-frame twist, joints in robot
spec order, root pose, sole sites). The next observation carries u[k + 1]. A
trajectory ends at its length or at its first fall: the root tilted past the
task's `bad_orientation` limit or below `fall_height`. An encoder bias b
(`ObservationNoise`) enters as on a robot, and as mjlab's action term applies
it: the joints are measured at q + b and the PD loop, closed on the encoders,
holds them at target - b.

A disturbance is eval's (`mjlab_psm.eval.disturbances`): an impulse J adds
J / M (M: the robot's mass) to the root's linear velocity, a kick adds its
linear and angular change, both given in the robot's yaw frame.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import mujoco
import numpy as np
import onnxruntime as ort
import torch
from tqdm import tqdm

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.deploy.contract import PolicyContract
from mjlab_psm.deploy.observations import (
  Inputs,
  ObservationBuilder,
  ObservationNoise,
)
from mjlab_psm.deploy.plant import Plant
from mjlab_psm.eval.disturbances import Disturbance
from mjlab_psm.eval.rollout import Rollouts, RolloutSpec
from mjlab_psm.features.frames import yaw_frame_twist

StepHook = Callable[[Plant], None]
"""Called after every control step (the live viewer's sync)."""


class OnnxPolicy:
  """The exported network, run by onnxruntime on the CPU, one observation at a time."""

  def __init__(self, contract: PolicyContract):
    self.session = ort.InferenceSession(
      str(contract.path), providers=["CPUExecutionProvider"]
    )
    self.input = self.session.get_inputs()[0].name

  def __call__(self, obs: np.ndarray) -> np.ndarray:
    return self.session.run(None, {self.input: obs[None]})[0][0].astype(np.float64)


def apply_disturbance(plant: Plant, event: Disturbance) -> None:
  """Change the root velocity by `event` (module doc)."""
  qvel = plant.data.qvel
  rot = plant.root_rotation()
  heading = math.atan2(rot[1, 0], rot[0, 0])
  c, s = math.cos(heading), math.sin(heading)
  yaw = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
  dv = np.array(event.lin_kick, dtype=float)
  dv[:2] += np.asarray(event.impulse) / plant.mass
  lin = slice(plant.root_dof, plant.root_dof + 3)
  ang = slice(plant.root_dof + 3, plant.root_dof + 6)
  qvel[lin] += yaw @ dv
  qvel[ang] += rot.T @ (yaw @ np.asarray(event.ang_kick, dtype=float))


def run_trajectory(
  plant: Plant,
  policy: OnnxPolicy,
  builder: ObservationBuilder,
  spec: RolloutSpec,
  fall_height: float,
  encoder_bias: np.ndarray,
  hook: StepHook | None = None,
) -> Rollouts:
  """One velocity-schedule trajectory (module doc), as a one-row `Rollouts`."""
  if spec.twist is None:
    raise ValueError("sim2sim follows velocity schedules, not clip frames")
  contract = builder.contract
  u, steps = np.asarray(spec.twist, dtype=np.float64), spec.steps
  events: dict[int, list[Disturbance]] = {}
  for e in spec.disturbances:
    events.setdefault(e.step(CONTROL_FPS), []).append(e)
  plant.reset()
  builder.reset()
  d = plant.data
  inputs = Inputs(u[0], np.zeros(contract.action_dim), encoder_bias)
  obs = builder(inputs)
  log = {k: [] for k in ("quat", "lin", "ang", "pos", "joints", "feet", "feet_q")}
  fall = -1
  for k in range(steps):
    action = policy(obs)
    for e in events.get(k, ()):
      apply_disturbance(plant, e)
    plant.step(contract.targets(action) - encoder_bias)
    _log_state(plant, log)
    if hook is not None:
      hook(plant)
    if d.xpos[plant.root_body][2] < fall_height or (
      plant.tilt_limit is not None and plant.tilt() > plant.tilt_limit
    ):
      fall = k
      break
    inputs = Inputs(u[min(k + 1, steps - 1)], action, encoder_bias)
    obs = builder(inputs)
  return _rollouts(log, u, steps, fall)


def _log_state(plant: Plant, log: dict[str, list]) -> None:
  d, root = plant.data, plant.root_body
  rot = plant.root_rotation()
  log["quat"].append(d.xquat[root].copy())
  log["lin"].append(d.qvel[plant.root_dof : plant.root_dof + 3].copy())
  log["ang"].append(rot @ d.qvel[plant.root_dof + 3 : plant.root_dof + 6])
  log["pos"].append(d.xpos[root].copy())
  log["joints"].append(d.qpos[plant.spec_qpos].copy())
  log["feet"].append(d.site_xpos[plant.site_ids].copy())
  quats = np.zeros((len(plant.site_ids), 4))
  for i, s in enumerate(plant.site_ids):
    mujoco.mju_mat2Quat(quats[i], d.site_xmat[s])
  log["feet_q"].append(quats)


def _rollouts(log: dict[str, list], u: np.ndarray, steps: int, fall: int) -> Rollouts:
  """`Rollouts` of one trajectory: frames logged so far, zero after a fall."""

  def padded(key: str) -> np.ndarray:
    x = np.asarray(log[key], dtype=np.float32)
    out = np.zeros((steps, *x.shape[1:]), dtype=np.float32)
    out[: len(x)] = x
    return out[None]

  quat = padded("quat")
  twist = yaw_frame_twist(
    torch.from_numpy(quat),
    torch.from_numpy(padded("lin")),
    torch.from_numpy(padded("ang")),
  )
  return Rollouts(
    command=u[None].astype(np.float32),
    twist=twist.numpy(),
    joint_pos=padded("joints"),
    root_pos=padded("pos"),
    root_quat=quat,
    foot_pos=padded("feet"),
    foot_quat=padded("feet_q"),
    length=np.array([steps]),
    fall_step=np.array([fall]),
  )


def run_trials(
  plant: Plant,
  contract: PolicyContract,
  specs: Sequence[RolloutSpec],
  fall_height: float,
  noise: ObservationNoise | None = None,
  seed: int = 0,
  progress: str | None = None,
  hook: StepHook | None = None,
) -> Rollouts:
  """Every spec in order, one after another; with `noise`, trajectory n draws
  its encoder bias and observation noise from seed (`seed`, n)."""
  policy = OnnxPolicy(contract)
  builder = ObservationBuilder(plant, contract, noise)
  parts = []
  bar = tqdm(
    total=sum(s.steps for s in specs),
    desc=progress,
    disable=progress is None,
    unit="step",
  )
  for n, spec in enumerate(specs):
    bias = np.zeros(contract.action_dim)
    if noise is not None:
      rng = np.random.default_rng([seed, n])
      bias = rng.uniform(*noise.encoder_bias, size=contract.action_dim)
      torch.manual_seed(int(rng.integers(2**31)))
    parts.append(run_trajectory(plant, policy, builder, spec, fall_height, bias, hook))
    bar.update(spec.steps)
  bar.close()
  return Rollouts.concat(parts)
