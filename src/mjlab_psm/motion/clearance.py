"""Take a clip's arms out of the robot's body, moving them as little as possible.

Human arms swing close to the hips, and a retargeted clip often puts the G1's
wrists inside its hip links (results/README.md, "Feasible targets", counts them).
Such a pose is one the simulator pushes apart and r_loco's self-collision term
charges, so no policy can reach it, and a predictor trained on it learns a
target the robot must not match. `clear_self_contacts` keeps every pair of the
robot's collision geoms `clearance` apart, frame after frame:

- MuJoCo's collision detection on the robot's model with the task's collision
  settings (`EntityCfg.collisions`) lists the pairs closer than `clearance`;
- a weighted minimum-norm step of the spec's `clearance_joints` (the arms)
  along the contacts' normal Jacobians separates them (damped least squares,
  repeated until clear); moving an arm outward (`clearance_preferred`, the
  shoulder roll) costs less than the rest, so the swing survives;
- each frame starts from its clip pose plus `decay` times the previous frame's
  correction: corrections grow and fade over several frames, and keep the
  side they started on (a wrist deep in a hip is not pushed through it).

Contacts between two bodies no clearance joint moves (say knee on knee) are
left as they are and counted.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache

import mujoco
import numpy as np
from tqdm import tqdm

from mjlab_psm.motion.clip import Clip
from mjlab_psm.motion.ingest import check
from mjlab_psm.motion.kinematics import load_factory
from mjlab_psm.robots import RobotSpec


@dataclass(frozen=True)
class ClearanceCfg:
  """How far apart the bodies are kept and how the arms may move to get there."""

  clearance: float = 0.01
  """Distance (m) kept between any two of the robot's collision geoms."""
  preferred_cost: float = 1.0
  other_cost: float = 3.0
  """Cost per squared radian of moving a preferred / any other clearance joint."""
  decay: float = 0.9
  """Share of the previous frame's correction each frame starts from."""
  max_step: float = 0.1
  """Largest change of one joint (rad) per solver iteration."""
  max_iters: int = 40

  def __post_init__(self):
    if not self.clearance >= 0:
      raise ValueError(f"clearance must be >= 0 m, got {self.clearance}")
    if not 0 <= self.decay <= 1:
      raise ValueError(f"decay must be in [0, 1], got {self.decay}")
    if not (self.preferred_cost > 0 and self.other_cost > 0):
      raise ValueError("joint costs must be > 0")


@dataclass(frozen=True)
class ClearanceReport:
  """What `clear_self_contacts` did to one clip."""

  name: str
  frames: int
  in_contact_before: int
  """Frames with two bodies interpenetrating (distance < 0) in the clip."""
  unresolved: int
  """Frames where the solver left a pair it moves closer than the clearance."""
  left_alone: int
  """Frames in contact by pairs no clearance joint moves (e.g. knee on knee)."""
  joint_names: tuple[str, ...]
  mean_abs_correction: np.ndarray
  """(J,) mean |change| (rad) of each clearance joint over the corrected frames."""
  max_abs_correction: np.ndarray

  def row(self) -> str:
    worst = int(np.argmax(self.max_abs_correction))
    return (
      f"| {self.name} | {self.frames} | {self.in_contact_before} "
      f"({100 * self.in_contact_before / max(self.frames, 1):.0f} %) | "
      f"{self.unresolved} | {self.left_alone} | {self.mean_abs_correction.max():.3f} | "
      f"{self.max_abs_correction[worst]:.2f} ({self.joint_names[worst]}) |"
    )

  @staticmethod
  def header() -> str:
    return (
      "| clip | frames | in contact before | unresolved | other pairs in contact | "
      "largest mean change (rad) | largest change (rad) |\n"
      "| --- | --- | --- | --- | --- | --- | --- |"
    )


@lru_cache(maxsize=None)
def _collision_model(robot: RobotSpec, clearance: float) -> mujoco.MjModel:
  """The robot as the task collides it, reporting pairs within `clearance`."""
  spec = load_factory(robot.mjspec_factory)()
  for collision in load_factory(robot.entity_cfg_factory)().collisions:
    collision.edit_spec(spec)
  for geom in spec.geoms:
    if geom.contype or geom.conaffinity:
      geom.margin = clearance
  return spec.compile()


class _Solver:
  """Per-frame separation of the robot's bodies by its clearance joints."""

  def __init__(self, robot: RobotSpec, cfg: ClearanceCfg):
    if not robot.clearance_joints:
      raise ValueError(f"{robot.name}: the robot spec names no clearance_joints")
    self.cfg = cfg
    self.model = m = _collision_model(robot, cfg.clearance)
    self.data = mujoco.MjData(m)
    self.qpos_adr = np.array([m.joint(n).qposadr[0] for n in robot.joint_names])
    self.cols = robot.index(robot.clearance_joints)
    self.dof_adr = np.array([m.joint(n).dofadr[0] for n in robot.clearance_joints])
    self.limits = np.stack([m.joint(n).range for n in robot.clearance_joints])
    cost = [
      cfg.preferred_cost if n in robot.clearance_preferred else cfg.other_cost
      for n in robot.clearance_joints
    ]
    self.inv_cost = 1.0 / np.array(cost)
    joint_bodies = {m.joint(n).bodyid[0] for n in robot.clearance_joints}
    self.movable = {b for b in range(1, m.nbody) if self._has_ancestor(b, joint_bodies)}

  def _has_ancestor(self, body: int, ancestors: set[int]) -> bool:
    while body > 0:
      if body in ancestors:
        return True
      body = self.model.body_parentid[body]
    return False

  def set_pose(self, clip: Clip, t: int) -> None:
    d = self.data
    d.qpos[:3] = clip.root_pos[t]
    d.qpos[3:7] = clip.root_quat[t]
    d.qpos[self.qpos_adr] = clip.joint_pos[t]

  def close_pairs(
    self, limit: float
  ) -> list[tuple[int, int, np.ndarray, np.ndarray, float]]:
    """(body1, body2, point, normal, distance) of robot pairs nearer than `limit`."""
    m, d = self.model, self.data
    mujoco.mj_fwdPosition(m, d)
    pairs = []
    for c in d.contact[: d.ncon]:
      b1, b2 = m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]
      if b1 and b2 and c.dist < limit:
        pairs.append((b1, b2, c.pos.copy(), c.frame[:3].copy(), c.dist))
    return pairs

  def fixable(self, pairs: list) -> list:
    """The pairs a clearance joint moves one body of."""
    return [p for p in pairs if p[0] in self.movable or p[1] in self.movable]

  def separate(self, q: np.ndarray) -> tuple[np.ndarray, bool]:
    """Clearance joints `q` moved until no pair they move is nearer than the
    clearance; whether that succeeded."""
    m, d, target = self.model, self.data, self.cfg.clearance
    jac1, jac2 = np.zeros((3, m.nv)), np.zeros((3, m.nv))
    for _ in range(self.cfg.max_iters):
      d.qpos[self.qpos_adr[self.cols]] = q
      fixable = self.fixable(self.close_pairs(target - 1e-4))
      if not fixable:
        return q, True
      rows, gaps = [], []
      for b1, b2, point, normal, dist in fixable:
        mujoco.mj_jac(m, d, jac1, None, point, b1)
        mujoco.mj_jac(m, d, jac2, None, point, b2)
        rows.append(normal @ (jac2 - jac1)[:, self.dof_adr])
        gaps.append(target - dist + 1e-3)
      g, h = np.array(rows), np.array(gaps)
      gram = (g * self.inv_cost) @ g.T + 1e-4 * np.eye(len(h))
      dq = self.inv_cost * (g.T @ np.linalg.solve(gram, h))
      dq *= min(1.0, self.cfg.max_step / max(np.abs(dq).max(), 1e-12))
      q = np.clip(q + dq, self.limits[:, 0], self.limits[:, 1])
    d.qpos[self.qpos_adr[self.cols]] = q
    return q, not self.fixable(self.close_pairs(target - 1e-4))


def arm_contact_frames(
  clip: Clip,
  robot: RobotSpec,
  frames: np.ndarray | None = None,
  cfg: ClearanceCfg = ClearanceCfg(),
) -> np.ndarray:
  """Whether a body the clearance joints move interpenetrates another, at each
  of `frames` (default: all) of `clip`: poses no policy can hold."""
  solver = _Solver(robot, cfg)
  frames = np.arange(clip.num_frames) if frames is None else frames
  hits = []
  for t in frames:
    solver.set_pose(clip, int(t))
    hits.append(bool(solver.fixable(solver.close_pairs(0.0))))
  return np.array(hits, dtype=bool)


def clear_self_contacts(
  clip: Clip,
  robot: RobotSpec,
  cfg: ClearanceCfg = ClearanceCfg(),
  progress: bool = True,
) -> tuple[Clip, ClearanceReport]:
  """`clip` with its clearance joints moved so that no two bodies touch."""
  check(clip, robot)
  solver = _Solver(robot, cfg)
  cols = solver.cols
  joint_pos = clip.joint_pos.copy()
  correction = np.zeros(len(cols))
  before = unresolved = left_alone = 0
  for t in tqdm(range(clip.num_frames), desc=clip.name, disable=not progress):
    solver.set_pose(clip, t)
    touching = solver.close_pairs(0.0)
    before += bool(touching)
    left_alone += len(solver.fixable(touching)) < len(touching)
    start = np.clip(clip.joint_pos[t, cols] + cfg.decay * correction, *solver.limits.T)
    q, clear = solver.separate(start)
    unresolved += not clear
    correction = q - clip.joint_pos[t, cols]
    joint_pos[t, cols] = q
  change = np.abs(joint_pos[:, cols] - clip.joint_pos[:, cols])
  moved = change.max(axis=1) > 1e-6
  report = ClearanceReport(
    name=clip.name,
    frames=clip.num_frames,
    in_contact_before=before,
    unresolved=unresolved,
    left_alone=left_alone,
    joint_names=robot.clearance_joints,
    mean_abs_correction=(
      change[moved].mean(axis=0) if moved.any() else np.zeros(len(cols))
    ),
    max_abs_correction=change.max(axis=0),
  )
  return replace(clip, joint_pos=joint_pos), report
