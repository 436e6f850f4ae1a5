"""Closed-loop rollouts of one policy: a schedule or a clip drives the command.

Step k (0-based) of a trajectory: the policy acts on an observation that
carries u[k] (the command is written before the previous step, so the
observation the env returns already holds it), scheduled disturbances at k
are applied, the env steps, and the state after the step is logged as frame
k. So frame k answers command k, which is logged as read off the task's
`twist` term when the policy acts.

On a tracking task the command follows the clip instead: after the batch
reset each env's clip is set to its start (`EvalEnv.start`), so that u[k] is
the clip's twist at frame `clip_frames[k]` (and the reference the policy sees,
that frame's pose). A trajectory ends at its own length or at
its first fall: a non-time-out termination of the task (mjlab's `fell_over`,
bad orientation, for the velocity tasks) or the root below `fall_height`.
The env then resets itself; frames from the fall on are not used, and a
batch stops early once all its robots are down.

Trajectories run `num_envs` at a time (longest first, so a batch has similar
lengths); the env is reset and re-seeded (`seed + batch`) for each batch.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields

import numpy as np
import torch
from tqdm import tqdm

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.eval.disturbances import Disturbance, apply_disturbances
from mjlab_psm.eval.env import EvalEnv
from mjlab_psm.eval.policies import Policy
from mjlab_psm.features.frames import yaw_frame_twist
from mjlab_psm.features.gait import ContactRule, foot_contact


@dataclass(frozen=True)
class RolloutSpec:
  """One trajectory: a velocity schedule (`twist`) or a stretch of the clip of a
  tracking task (`clip_frames`), one or the other."""

  twist: np.ndarray | None = None
  """(T, 3) command per control step (yaw frame), already clamped."""
  disturbances: tuple[Disturbance, ...] = ()
  clip_frames: range | None = None
  """The clip frame (50 Hz) whose command the policy sees at each of T steps."""

  def __post_init__(self):
    if (self.twist is None) == (self.clip_frames is None):
      raise ValueError("a rollout follows either a twist schedule or clip frames")

  @property
  def steps(self) -> int:
    return len(self.twist) if self.twist is not None else len(self.clip_frames)


@dataclass
class Rollouts:
  """Per-step logs, (N, T, ...) padded to the longest trajectory."""

  command: np.ndarray
  """(N, T, 3) command in force at step k: the schedule's, or on a tracking
  task the clip's twist. From a fall on (the env's reset rewrites the term)
  the schedule's is kept, zero on a tracking task; those frames are not used."""
  twist: np.ndarray
  """(N, T, 3) measured yaw-frame root twist after step k."""
  joint_pos: np.ndarray
  """(N, T, J) robot-spec joint order."""
  root_pos: np.ndarray
  root_quat: np.ndarray
  """(N, T, 4) wxyz."""
  foot_pos: np.ndarray
  """(N, T, 2, 3) sole sites (left, right), world frame; `contact()` from them."""
  foot_quat: np.ndarray
  length: np.ndarray
  """(N,) steps of each trajectory."""
  fall_step: np.ndarray
  """(N,) first frame at which the robot had fallen; -1 if it never did."""

  @property
  def fell(self) -> np.ndarray:
    return self.fall_step >= 0

  @staticmethod
  def concat(parts: Sequence[Rollouts]) -> Rollouts:
    """The trajectories of `parts` in order, zero-padded to the longest."""
    sizes = [len(p.length) for p in parts]
    steps = max(p.joint_pos.shape[1] for p in parts)
    out = _empty(sum(sizes), steps, parts[0].joint_pos.shape[2])
    start = 0
    for part, size in zip(parts, sizes, strict=True):
      logs = {f.name: getattr(part, f.name) for f in fields(Rollouts)}
      _write(out, slice(start, start + size), logs)
      start += size
    return out

  def contact(self, rule: ContactRule | None = None) -> np.ndarray:
    """(N, T, 2) foot contacts by the features' kinematic rule (as on clips)."""
    pos = torch.from_numpy(self.foot_pos)
    return foot_contact(pos, CONTROL_FPS, rule or ContactRule()).numpy()


def run_rollouts(
  env: EvalEnv,
  policy: Policy,
  specs: Sequence[RolloutSpec],
  seed: int = 0,
  fall_height: float = 0.4,
  progress: str | None = None,
) -> Rollouts:
  """Run every spec (see module doc); `progress` labels a tqdm bar."""
  n = env.num_envs
  order = sorted(range(len(specs)), key=lambda i: -specs[i].steps)
  batches = [order[i : i + n] for i in range(0, len(order), n)]
  t_max = max(s.steps for s in specs)
  out = _empty(len(specs), t_max, len(env.joint_ids))
  bar = tqdm(
    total=sum(specs[b[0]].steps for b in batches),
    desc=progress,
    disable=progress is None,
    unit="step",
  )
  for bi, batch in enumerate(batches):
    logs = _run_batch(
      env, policy, [specs[i] for i in batch], seed + bi, fall_height, bar
    )
    _write(out, batch, logs)
  bar.close()
  return out


def _write(out: Rollouts, rows, logs: dict[str, np.ndarray]) -> None:
  """Rows `rows` of `out` from per-trajectory logs; steps past theirs stay zero."""
  for key, value in logs.items():
    target = getattr(out, key)
    if value.ndim == 1:
      target[rows] = value
    else:
      target[rows, : value.shape[1]] = value


def _empty(num: int, steps: int, joints: int) -> Rollouts:
  def z(*shape):
    return np.zeros((num, steps, *shape), dtype=np.float32)

  return Rollouts(
    command=z(3),
    twist=z(3),
    joint_pos=z(joints),
    root_pos=z(3),
    root_quat=z(4),
    foot_pos=z(2, 3),
    foot_quat=z(2, 4),
    length=np.zeros(num, dtype=np.int64),
    fall_step=np.full(num, -1, dtype=np.int64),
  )


def _run_batch(
  env: EvalEnv,
  policy: Policy,
  specs: list[RolloutSpec],
  seed: int,
  fall_height: float,
  bar: tqdm,
) -> dict[str, np.ndarray]:
  n, dev, b = env.num_envs, env.device, len(specs)
  steps = max(s.steps for s in specs)
  u = torch.zeros(n, steps, 3, device=dev)
  for i, s in enumerate(specs):
    if s.twist is not None:
      u[i, : s.steps] = torch.as_tensor(s.twist, dtype=torch.float32)
      u[i, s.steps :] = u[i, s.steps - 1]
  events = _events_by_step(specs, 1.0 / env.step_dt, dev)
  robot = env.robot
  logs = {
    "command": u.clone(),
    "twist": torch.zeros(n, steps, 3, device=dev),
    "joint_pos": torch.zeros(n, steps, len(env.joint_ids), device=dev),
    "root_pos": torch.zeros(n, steps, 3, device=dev),
    "root_quat": torch.zeros(n, steps, 4, device=dev),
    "foot_pos": torch.zeros(n, steps, 2, 3, device=dev),
    "foot_quat": torch.zeros(n, steps, 2, 4, device=dev),
  }
  fall = torch.full((n,), -1, dtype=torch.long, device=dev)
  env.env.seed(seed)
  env.vec.reset()
  env.start([s.clip_frames for s in specs])
  env.set_command(u[:, 0])
  obs = env.vec.get_observations()
  for k in range(steps):
    up = fall < 0
    logs["command"][up, k] = env.command[up]
    with torch.inference_mode():
      action = policy(obs)
    env.set_command(u[:, min(k + 1, steps - 1)])
    if k in events:
      apply_disturbances(robot, *events[k])
    obs, _, _, _ = env.vec.step(action)
    d = robot.data
    logs["twist"][:, k] = yaw_frame_twist(
      d.root_link_quat_w, d.root_link_lin_vel_w, d.root_link_ang_vel_w
    )
    logs["joint_pos"][:, k] = d.joint_pos[:, env.joint_ids]
    logs["root_pos"][:, k] = d.root_link_pos_w
    logs["root_quat"][:, k] = d.root_link_quat_w
    logs["foot_pos"][:, k] = d.site_pos_w[:, env.site_ids]
    logs["foot_quat"][:, k] = d.site_quat_w[:, env.site_ids]
    fallen = env.env.termination_manager.terminated | (
      d.root_link_pos_w[:, 2] < fall_height
    )
    fall = torch.where((fall < 0) & fallen, k, fall)
    bar.update(1)
    if (fall[:b] >= 0).all():
      bar.update(steps - k - 1)
      break
  out = {k: v[:b].cpu().numpy() for k, v in logs.items()}
  out["length"] = np.array([s.steps for s in specs])
  fall_step = fall[:b].cpu().numpy()
  out["fall_step"] = np.where(fall_step < out["length"], fall_step, -1)
  return out


def _events_by_step(specs: list[RolloutSpec], fps: float, dev) -> dict[int, tuple]:
  """step -> (env_ids, impulse, lin_kick, ang_kick) of the disturbances at it."""
  by_step: dict[int, list[tuple[int, Disturbance]]] = {}
  for i, s in enumerate(specs):
    for e in s.disturbances:
      by_step.setdefault(e.step(fps), []).append((i, e))
  out = {}
  for k, items in by_step.items():
    out[k] = (
      torch.tensor([i for i, _ in items], dtype=torch.long, device=dev),
      torch.tensor([e.impulse for _, e in items], dtype=torch.float32, device=dev),
      torch.tensor([e.lin_kick for _, e in items], dtype=torch.float32, device=dev),
      torch.tensor([e.ang_kick for _, e in items], dtype=torch.float32, device=dev),
    )
  return out
