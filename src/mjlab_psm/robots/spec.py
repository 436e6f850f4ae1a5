"""What PSM needs to know about a humanoid, in one dataclass.

A new robot needs a new `RobotSpec` only: joint groups, feet and the mirror
table. The spec is pure data (no mjlab import): the motion and feature code and the
offline tools use it without building an environment.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class MirrorSpec:
  """Left-right mirror of a joint vector: `mirrored[i] = sign[i] * q[perm[i]]`.

  `perm` must be an involution and `sign[perm] == sign`, so that mirroring twice
  is the identity.
  """

  perm: tuple[int, ...]
  sign: tuple[float, ...]


@dataclass(frozen=True)
class RobotSpec:
  name: str
  joint_names: tuple[str, ...]
  """All actuated joints, in the simulator's (mjlab's) order."""
  history_joints: tuple[str, ...]
  """Lower-body joints fed to the predictor (order: left side, then right)."""
  upper_body_joints: tuple[str, ...]
  """Joints whose future the predictor forecasts and the style reward matches."""
  root_body: str
  foot_sites: tuple[str, str]
  """(left, right) sites at the sole centre: position and orientation of a foot."""
  lr_pairs: tuple[tuple[str, str], ...]
  """(left, right) substrings that swap under the mirror, e.g. ("left_", "right_")."""
  negate_under_mirror: tuple[str, ...]
  """Substrings of joint names whose angle flips sign under the mirror (roll, yaw)."""
  default_height: float
  """Nominal standing root height (m), for the walking filter's defaults."""
  walking_height: float
  """Root height (m) the locomotion tasks' `root_height` penalty holds while
  walking: knees bent a little below the standing pose."""
  mjspec_factory: str
  """'module:function' returning the robot's `mujoco.MjSpec` (for kinematics)."""
  entity_cfg_factory: str
  """'module:function' returning mjlab's `EntityCfg` for the robot."""
  clearance_joints: tuple[str, ...] = ()
  """Joints `motion.clearance` may move to take a clip's bodies out of each
  other: the arms, not the legs (they are the gait the predictor reads)."""
  clearance_preferred: tuple[str, ...] = ()
  """Of `clearance_joints`, those that move a limb away from the body
  (shoulder roll): cheaper to move, so an arm clears the hip and keeps its swing."""

  @property
  def lower_body_joints(self) -> tuple[str, ...]:
    """The joints outside `upper_body_joints` (the legs), in simulator order."""
    return tuple(j for j in self.joint_names if j not in self.upper_body_joints)

  def index(self, names: tuple[str, ...]) -> list[int]:
    """Indices of `names` within `joint_names`; raises on unknown names."""
    missing = [n for n in names if n not in self.joint_names]
    if missing:
      raise KeyError(f"{self.name}: unknown joints {missing}")
    return [self.joint_names.index(n) for n in names]

  def mirror_name(self, name: str) -> str:
    for left, right in self.lr_pairs:
      if left in name:
        return name.replace(left, right)
      if right in name:
        return name.replace(right, left)
    return name

  def joint_mirror(self, names: tuple[str, ...] | None = None) -> MirrorSpec:
    """Mirror table over `names` (default: all joints), checked for closure."""
    names = self.joint_names if names is None else names
    perm = []
    for n in names:
      partner = self.mirror_name(n)
      if partner not in names:
        raise ValueError(f"{self.name}: mirror partner {partner!r} of {n!r} missing")
      perm.append(names.index(partner))
    sign = tuple(
      -1.0 if any(s in n for s in self.negate_under_mirror) else 1.0 for n in names
    )
    return MirrorSpec(tuple(perm), sign)
