"""The poses PSM's features take, read straight from the simulator's arrays.

Views wherever the indices are contiguous, and no orientation conversion
where the sole sites are unrotated on their bodies: mjlab's entity properties
would convert every site's matrix on each access.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch
from mjlab.entity import Entity
from mjlab.utils.lab_api.math import quat_from_matrix

from mjlab_psm.features.pose import BodyPose
from mjlab_psm.robots import RobotSpec

if TYPE_CHECKING:
  from mjlab.sim import Simulation


class PoseReads:
  """`reads(sim, ids)`: the pose of `spec`'s joints, root and soles for rows `ids`."""

  def __init__(self, robot: Entity, spec: RobotSpec, device: str):
    self.joint_ids = robot.find_joints(spec.joint_names, preserve_order=True)[0]
    """The entity's index of each of the spec's joints, in spec order."""
    self.upper_joint_ids = [
      int(self.joint_ids[i]) for i in spec.index(spec.upper_body_joints)
    ]
    """The entity's index of each upper-body joint, in the targets' order."""
    self.foot_site_ids = robot.find_sites(spec.foot_sites, preserve_order=True)[0]
    """The spec's (left, right) sole sites in the entity's site order."""
    indexing, model = robot.indexing, robot.data.model
    self._qpos = index_or_slice(indexing.joint_q_adr[self.joint_ids].tolist(), device)
    self._root = indexing.root_body_id
    sites = indexing.site_ids[self.foot_site_ids]
    self._sites = index_or_slice(sites.tolist(), device)
    unrotated = torch.tensor([1.0, 0.0, 0.0, 0.0], device=device)
    self._feet_on_bodies = bool(torch.all(model.site_quat[..., sites, :] == unrotated))
    """Sole sites unrotated on their bodies (G1): the body quaternion is the foot's."""
    self._foot_bodies = index_or_slice(model.site_bodyid[sites].tolist(), device)

  def __call__(self, sim: Simulation, ids) -> BodyPose:
    data = sim.data
    if self._feet_on_bodies:
      foot_quat = data.xquat[ids][:, self._foot_bodies]
    else:
      foot_quat = quat_from_matrix(data.site_xmat[ids][:, self._sites])
    return BodyPose(
      joint_pos=data.qpos[ids][:, self._qpos],
      root_pos=data.xpos[ids][:, self._root],
      root_quat=data.xquat[ids][:, self._root],
      foot_pos_w=data.site_xpos[ids][:, self._sites],
      foot_quat_w=foot_quat,
    )


def index_or_slice(ids: list[int], device: str) -> slice | torch.Tensor:
  """A slice (views, no gather) where `ids` is a contiguous run, else a tensor."""
  if ids == list(range(ids[0], ids[0] + len(ids))):
    return slice(ids[0], ids[0] + len(ids))
  return torch.tensor(ids, device=device)
