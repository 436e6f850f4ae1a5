"""Videos of policies beside the clip on one clip window, rendered headless.

`render_window` picks one window of `clip_schedules` (by name, or the first
of a kind), rolls every policy out on its velocity schedule, one env each
(the window's nominal trial of `mjlab_psm.eval.protocol.plan`; with `pushes`
the disturbed one, the harness's push schedule), and replays the clip
kinematically over the same window beside them. The rollouts' states are
kept as qpos per step (`Rollouts`: root pose and joint angles) and rendered
afterwards (`eval.video`) on a copy of the task's single-world
`sim.mj_model`, so rendering reads none of the batched Warp data; the clip
is posed on the first policy's model. The protocol's warm-up is not shown:
frame k of a policy is step warm + k of its trajectory, frame k of the clip
the window's frame k. From a fall on, a policy's panel holds its last pose
before the fall.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import mujoco
import numpy as np
from scipy.ndimage import uniform_filter1d

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.eval.config import ProtocolCfg, RenderCfg, RenderError
from mjlab_psm.eval.disturbances import Disturbance
from mjlab_psm.eval.env import EvalEnv, EvalError
from mjlab_psm.eval.policies import PolicySpec, load_policy
from mjlab_psm.eval.protocol import plan
from mjlab_psm.eval.rollout import Rollouts, run_rollouts
from mjlab_psm.eval.schedules import KINDS, Schedule, clip_schedules
from mjlab_psm.eval.video import (
  Mark,
  Panel,
  check_gl,
  frame_count,
  render_frames,
  write_outputs,
)
from mjlab_psm.motion.clip import Clip
from mjlab_psm.motion.load import load_clips
from mjlab_psm.motion.resample import resample
from mjlab_psm.robots import G1, RobotSpec

__all__ = ["RenderCfg", "make_panel", "render_frames", "render_window"]

PUSH_SHOWN_S = 0.5
"""How long a scheduled push stays marked (arrow and label) after it lands."""


def qpos_layout(
  model: mujoco.MjModel, robot: RobotSpec = G1, entity: str = "robot"
) -> tuple[int, np.ndarray]:
  """(qpos address of the root's free joint, qpos addresses of the spec's
  joints in spec order) of mjlab's entity `entity` in `model`."""
  root = model.body(f"{entity}/{robot.root_body}")
  free = int(root.jntadr[0])
  if root.jntnum[0] < 1 or model.jnt_type[free] != mujoco.mjtJoint.mjJNT_FREE:
    raise RenderError(f"{robot.root_body} of entity {entity!r} has no free joint")
  joints = [model.joint(f"{entity}/{name}").id for name in robot.joint_names]
  return int(model.jnt_qposadr[free]), model.jnt_qposadr[joints]


def make_panel(
  title: str,
  subtitle: str,
  model: mujoco.MjModel,
  root_pos: np.ndarray,
  root_quat: np.ndarray,
  joint_pos: np.ndarray,
  cfg: RenderCfg,
  marks: tuple[Mark, ...] = (),
  robot: RobotSpec = G1,
) -> Panel:
  """A panel of T poses (root position, wxyz quaternion, spec-order joint
  angles); the model's other coordinates stay at `qpos0`."""
  free, joints = qpos_layout(model, robot)
  qpos = np.tile(model.qpos0, (len(root_pos), 1))
  qpos[:, free : free + 3] = root_pos
  qpos[:, free + 3 : free + 7] = root_quat
  qpos[:, joints] = joint_pos
  size = max(round(cfg.smooth_s * CONTROL_FPS), 1)
  root = np.asarray(root_pos, float)
  lookat = uniform_filter1d(root, size, axis=0, mode="nearest")
  heading = uniform_filter1d(yaw(root_quat), size, mode="nearest")
  return Panel(title, subtitle, model, qpos, root, lookat, heading, marks)


def yaw(quat: np.ndarray) -> np.ndarray:
  """(T,) unwrapped heading (rad) of (T, 4) wxyz quaternions."""
  w, x, y, z = np.asarray(quat, float).T
  return np.unwrap(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


def clip_panel(
  clip: Clip, window: Schedule, model: mujoco.MjModel, cfg: RenderCfg
) -> Panel:
  """The clip over `window`'s frames (`clip` at 50 Hz, as the window counts)."""
  f = slice(window.start_frame, window.start_frame + len(window.twist))
  return make_panel(
    f"clip {clip.name}",
    "kinematic replay",
    model,
    clip.root_pos[f],
    clip.root_quat[f],
    clip.joint_pos[f],
    cfg,
  )


def rollout_panel(
  title: str,
  subtitle: str,
  model: mujoco.MjModel,
  rollouts: Rollouts,
  warm: int,
  steps: int,
  cfg: RenderCfg,
  disturbances: Sequence[Disturbance] = (),
) -> Panel:
  """Trajectory 0 of `rollouts` from step `warm` on, `steps` frames; from a
  fall on, its last pose before the fall, noted. `disturbances` (those of its
  spec) are marked where they land before a fall."""
  fall = int(rollouts.fall_step[0])
  k = np.arange(warm, warm + steps)
  if fall >= 0:
    k = np.minimum(k, max(fall - 1, 0))
  marks = []
  for d in disturbances:
    at = d.step(CONTROL_FPS)
    if warm <= at < warm + steps and (fall < 0 or at < fall):
      marks.append(_push_mark(d, at - warm, rollouts.root_quat[0, at], steps))
  if fall >= 0:
    when = (
      f"at {(fall - warm) / CONTROL_FPS:.1f} s" if fall >= warm else "in the warm-up"
    )
    marks.append(Mark(max(fall - warm, 0), steps, f"fell {when}"))
  return make_panel(
    title,
    subtitle,
    model,
    rollouts.root_pos[0, k],
    rollouts.root_quat[0, k],
    rollouts.joint_pos[0, k],
    cfg,
    tuple(marks),
  )


def _push_mark(
  disturbance: Disturbance, frame: int, root_quat: np.ndarray, steps: int
) -> Mark:
  """A push's mark: its yaw-frame direction turned into the world at landing."""
  local = np.add(disturbance.impulse, disturbance.lin_kick[:2])
  norm = np.linalg.norm(local)
  push = None
  if norm > 0:
    h = yaw(root_quat[None])[0]
    c, s = np.cos(h), np.sin(h)
    x, y = local / norm
    push = (float(c * x - s * y), float(s * x + c * y))
  stop = min(frame + round(PUSH_SHOWN_S * CONTROL_FPS), steps)
  return Mark(frame, stop, disturbance.kind, push)


def pick_window(schedules: Sequence[Schedule], name: str | None, kind: str) -> Schedule:
  """The window called `name`, or the first of `kind`."""
  if kind not in KINDS:
    raise EvalError(f"unknown window kind {kind!r}; known: {', '.join(KINDS)}")
  found = [s for s in schedules if (s.name == name if name else s.kind == kind)]
  if not found:
    known = ", ".join(f"{s.name} ({s.kind})" for s in schedules)
    what = f"window {name!r}" if name else f"{kind} window"
    raise EvalError(f"no {what} among the clip windows: {known or 'none'}")
  return found[0]


def policy_panel(
  spec: PolicySpec,
  window: Schedule,
  protocol: ProtocolCfg,
  cfg: RenderCfg,
  pushes: bool = False,
  device: str = "cpu",
  seed: int = 0,
) -> Panel:
  """`spec` rolled out on `window` (its nominal trial, or with `pushes` its
  disturbed one) in a one-env copy of its task, as a panel."""
  if spec.clip is not None and spec.clip != window.clip:
    raise EvalError(
      f"policy {spec.name!r} tracks clip {spec.clip!r}, the window is of {window.clip!r}"
    )
  protocol = replace(protocol, seeds=1, envelope="none")
  env = EvalEnv(
    spec.task, 1, device, seed, clip=window.clip_file if spec.clip else None
  )
  try:
    group = "disturbed" if pushes else "nominal"
    trial = next(t for t in plan([window], protocol, env.limits) if t.group == group)
    policy = load_policy(spec, env)
    rollouts = run_rollouts(
      env, policy, [trial.spec], seed, protocol.fall_height, progress=spec.name
    )
    model = copy.copy(env.env.sim.mj_model)
  finally:
    env.close()
  return rollout_panel(
    spec.name,
    spec.task + (f"@{spec.clip}" if spec.clip else ""),
    model,
    rollouts,
    round(protocol.warmup_s * CONTROL_FPS),
    len(window.twist),
    cfg,
    trial.spec.disturbances,
  )


def render_window(
  policies: Sequence[str],
  clips: Path,
  out: Path,
  cfg: RenderCfg,
  protocol: ProtocolCfg,
  clip_names: Sequence[str] = (),
  window: str | None = None,
  kind: str = "forward",
  pushes: bool = False,
  device: str = "cpu",
  seed: int = 0,
) -> list[Path]:
  """The clip and every `NAME=[TASK[@CLIP]:]PATH` policy on one window of
  `protocol.duration_s` (module doc); returns the files written."""
  if not policies:
    raise EvalError("no --policy given: nothing to render beside the clip")
  cfg.check()
  specs = [PolicySpec.parse(p) for p in policies]
  check_gl()
  loaded = load_clips(clips, names=() if clips.is_file() else clip_names)
  schedules = clip_schedules(loaded, protocol.duration_s)
  chosen = pick_window(schedules, window, kind)
  panels = [policy_panel(s, chosen, protocol, cfg, pushes, device, seed) for s in specs]
  clip = resample(next(c for c in loaded if c.name == chosen.clip), CONTROL_FPS)
  panels.insert(0, clip_panel(clip, chosen, panels[0].model, cfg))
  count = frame_count(len(chosen.twist), cfg)
  return write_outputs(render_frames(panels, cfg), out / chosen.name, cfg, count)
