"""The robot in plain MuJoCo: the task's scene, actuated as a policy's contract says.

The model is mjlab's own: the task's robot (`EntityCfg`: MJCF, collisions,
position actuators with their effort limits, joint armature) on the task's
terrain, composed by mjlab's `Scene` and compiled by MuJoCo, with the task's
MuJoCo options (`MujocoCfg.apply`: timestep, integrator, solver and its
iterations). The task's sensors (contact and ray-cast) are left out: the
observations read MjData instead (`mjlab_psm.deploy.observations`). The PD
gains are then set from the contract, joint by joint: kp on the position
actuator's gain and bias, kv on its velocity bias, as mjlab's
`BuiltinPositionActuator` writes them.

Foot contact is observed as mjlab observes it. mjlab's env step invalidates
its contact sensor's cache after each physics substep and reads the sensor
(rewards, air time) before its closing `mj_forward`; the actor's
`foot_contact` term then reads that cached value. So the flags are those of
the contact list the last `mj_step` found before integrating: the state one
physics substep (5 ms) before the one the other terms see. `Plant.step` keeps
them as `foot_contact` before it refreshes the state (`touching`); after a
reset they are the reset state's own.

Each trajectory starts from the robot's initial pose (the model's `init_state`
keyframe) at rest, raised by the middle of the task's reset height range,
facing +x: the task resets the robot at random headings and offsets, which
flat ground makes immaterial.
"""

from __future__ import annotations

import copy
import functools
import math

import mujoco
import numpy as np
from mjlab.envs.mdp.terminations import bad_orientation
from mjlab.scene import Scene, SceneCfg

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.deploy.contract import DeployError, PolicyContract
from mjlab_psm.eval.env import eval_env_cfg
from mjlab_psm.robots import G1, RobotSpec

ENTITY = "robot"
"""The robot's entity name in mjlab's scenes (a prefix of its MuJoCo names)."""
TERRAIN_BODY = "terrain"
"""The body of mjlab's terrain entity: what a foot's contact is with."""


class Plant:
  """One robot in a compiled `mujoco.MjModel`, with the addresses the loop uses."""

  def __init__(self, contract: PolicyContract, task: str, robot: RobotSpec = G1):
    cfg, limits, model = _task_scene(task)
    self.task, self.limits, self.robot = task, limits, robot
    self.tilt_limit = _tilt_limit(cfg, task)
    self.decimation = cfg.decimation
    if abs(1.0 / (cfg.sim.mujoco.timestep * cfg.decimation) - CONTROL_FPS) > 1e-6:
      raise DeployError(f"--task {task}: does not act at {CONTROL_FPS:g} Hz")
    self.model = m = copy.copy(model)
    self.data = mujoco.MjData(m)
    joints = model_joints(m)
    check_joints(contract, joints)
    ids = [m.joint(f"{ENTITY}/{n}").id for n in contract.joint_names]
    self.qpos_ids, self.dof_ids = m.jnt_qposadr[ids], m.jnt_dofadr[ids]
    self.actuators = _actuators(m, ids, contract)
    m.actuator_gainprm[self.actuators, 0] = contract.stiffness
    m.actuator_biasprm[self.actuators, 1] = -contract.stiffness
    m.actuator_biasprm[self.actuators, 2] = -contract.damping
    root = m.body(f"{ENTITY}/{robot.root_body}")
    self.root_body = root.id
    self.root_qpos = int(m.jnt_qposadr[root.jntadr[0]])
    self.root_dof = int(m.jnt_dofadr[root.jntadr[0]])
    self.mass = float(
      sum(m.body_mass[b] for b in range(m.nbody) if _is_robot(m.body(b).name))
    )
    self.spec_qpos = m.jnt_qposadr[
      [m.joint(f"{ENTITY}/{n}").id for n in robot.joint_names]
    ]
    self.site_ids = np.array([m.site(f"{ENTITY}/{s}").id for s in robot.foot_sites])
    self.foot_of_body = np.full(m.nbody, -1)
    for i, site in enumerate(self.site_ids):
      self.foot_of_body[_subtree(m, int(m.site_bodyid[site]))] = i
    self.terrain = m.body(TERRAIN_BODY).id
    self.sensors = {
      m.sensor(s).name.removeprefix(f"{ENTITY}/"): slice(
        m.sensor_adr[s], m.sensor_adr[s] + m.sensor_dim[s]
      )
      for s in range(m.nsensor)
    }
    key = m.key("init_state")
    self.start_qpos = key.qpos.copy()
    low, high = cfg.events["reset_base"].params["pose_range"].get("z", (0.0, 0.0))
    self.start_qpos[self.root_qpos + 2] += 0.5 * (low + high)
    self.start_ctrl = key.ctrl.copy()
    self.foot_contact = np.zeros(len(self.site_ids))
    """(2,) the contact flags the actor observes (module doc)."""

  def reset(self) -> None:
    """The start state (module doc), kinematics and contacts computed."""
    m, d = self.model, self.data
    mujoco.mj_resetData(m, d)
    d.qpos[:] = self.start_qpos
    d.ctrl[:] = self.start_ctrl
    mujoco.mj_forward(m, d)
    self.foot_contact = self.touching()

  def step(self, targets: np.ndarray) -> None:
    """One control step: the targets held for `decimation` physics steps; the
    last step's contacts kept as `foot_contact` (module doc); then the derived
    quantities (sensors, kinematics) refreshed for the new state, as mjlab's
    env step does before it observes."""
    self.data.ctrl[self.actuators] = targets
    for _ in range(self.decimation):
      mujoco.mj_step(self.model, self.data)
    self.foot_contact = self.touching()
    mujoco.mj_forward(self.model, self.data)

  def sensor(self, name: str) -> np.ndarray:
    """The robot's MJCF sensor `name` (e.g. 'imu_lin_vel'), from MjData."""
    return self.data.sensordata[self.sensors[name]].copy()

  def root_rotation(self) -> np.ndarray:
    """(3, 3) root body orientation, body to world."""
    return self.data.xmat[self.root_body].reshape(3, 3).copy()

  def touching(self) -> np.ndarray:
    """(2,) 1.0 where a foot (the subtree of the body carrying its sole site)
    touches the terrain in MuJoCo's current contact list, else 0.0."""
    m, d = self.model, self.data
    n = d.ncon
    a, b = m.geom_bodyid[d.contact.geom1[:n]], m.geom_bodyid[d.contact.geom2[:n]]
    feet = np.concatenate(
      [self.foot_of_body[a[b == self.terrain]], self.foot_of_body[b[a == self.terrain]]]
    )
    out = np.zeros(len(self.site_ids))
    out[feet[feet >= 0]] = 1.0
    return out

  def tilt(self) -> float:
    """Angle (rad) between the root's z axis and the world's."""
    return math.acos(float(np.clip(self.data.xmat[self.root_body][8], -1.0, 1.0)))


@functools.cache
def _task_scene(task: str) -> tuple:
  """(play config, command limits, compiled model) of a velocity task, compiled
  once per task (meshes make it seconds); each plant copies the model."""
  cfg, limits = eval_env_cfg(task, 1, 0)
  if limits is None:
    raise DeployError(f"--task {task}: a tracking task; sim2sim runs velocity tasks")
  scene = SceneCfg(
    terrain=cfg.scene.terrain, entities={ENTITY: cfg.scene.entities[ENTITY]}
  )
  model = Scene(scene, device="cpu").compile()
  cfg.sim.mujoco.apply(model)
  return cfg, limits, model


def model_joints(model: mujoco.MjModel) -> list[str]:
  """The robot's hinge and slide joints in model order, without the entity prefix."""
  prefix = f"{ENTITY}/"
  return [
    model.joint(j).name.removeprefix(prefix)
    for j in range(model.njnt)
    if model.jnt_type[j] != mujoco.mjtJoint.mjJNT_FREE
    and model.joint(j).name.startswith(prefix)
  ]


def check_joints(contract: PolicyContract, joints: list[str]) -> None:
  """Refuse a contract naming joints the model lacks, or in another order than
  the model's: mjlab's joint observations and actions follow the model's joint
  order, which its exporter writes, so another order means the metadata does
  not describe this robot's policy."""
  path, names = contract.path, list(contract.joint_names)
  unknown = [n for n in names if n not in joints]
  if unknown:
    raise DeployError(f"--policy {path}: the robot model has no joints {unknown}")
  missing = [n for n in joints if n not in names]
  if missing:
    raise DeployError(f"--policy {path}: it does not drive the joints {missing}")
  if names != joints:
    i = next(i for i, (a, b) in enumerate(zip(names, joints, strict=True)) if a != b)
    raise DeployError(
      f"--policy {path}: joint_names lists the joints out of the model's order "
      f"(entry {i} is {names[i]!r}, the model's {joints[i]!r}); mjlab observes and "
      "acts on joints in the model's order and exports that order, so this "
      "metadata does not describe the policy's inputs and outputs"
    )


def _actuators(model: mujoco.MjModel, joint_ids: list[int], contract) -> np.ndarray:
  """The position actuator of each joint (mjlab's `<position>`: kp and kv in
  gain and bias)."""
  out = []
  for name, j in zip(contract.joint_names, joint_ids, strict=True):
    found = [
      a
      for a in range(model.nu)
      if model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT
      and model.actuator_trnid[a, 0] == j
    ]
    if (
      len(found) != 1
      or model.actuator_biastype[found[0]] != mujoco.mjtBias.mjBIAS_AFFINE
    ):
      raise DeployError(
        f"--policy {contract.path}: joint {name!r} has no single position actuator"
      )
    out.append(found[0])
  return np.array(out)


def _tilt_limit(cfg, task: str) -> float | None:
  """The task's `bad_orientation` limit (rad), its one non-time-out
  termination that sim2sim checks; None if it has none."""
  limit = None
  for name, term in cfg.terminations.items():
    if term.time_out:
      continue
    if term.func is not bad_orientation:
      raise DeployError(
        f"--task {task}: ends episodes on {name!r}, which sim2sim does not check"
      )
    limit = float(term.params["limit_angle"])
  return limit


def _is_robot(name: str) -> bool:
  return name.startswith(f"{ENTITY}/")


def _subtree(model: mujoco.MjModel, body: int) -> np.ndarray:
  """Ids of `body` and its descendants."""
  out = [body]
  for b in range(body + 1, model.nbody):
    if int(model.body_parentid[b]) in out:
      out.append(b)
  return np.array(out)
