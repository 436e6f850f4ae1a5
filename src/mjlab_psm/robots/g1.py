"""Unitree G1 (29 DoF) as mjlab 1.6 models it."""

from mjlab_psm.robots.spec import RobotSpec

_LEG = ("hip_pitch", "hip_roll", "hip_yaw", "knee", "ankle_pitch", "ankle_roll")
_ARM = (
  "shoulder_pitch",
  "shoulder_roll",
  "shoulder_yaw",
  "elbow",
  "wrist_roll",
  "wrist_pitch",
  "wrist_yaw",
)
_WAIST = ("waist_yaw_joint", "waist_roll_joint", "waist_pitch_joint")


def _side(side: str, parts: tuple[str, ...]) -> tuple[str, ...]:
  return tuple(f"{side}_{p}_joint" for p in parts)


G1 = RobotSpec(
  name="unitree_g1",
  joint_names=(
    _side("left", _LEG)
    + _side("right", _LEG)
    + _WAIST
    + _side("left", _ARM)
    + _side("right", _ARM)
  ),
  history_joints=_side("left", _LEG[:4]) + _side("right", _LEG[:4]),
  upper_body_joints=_WAIST + _side("left", _ARM) + _side("right", _ARM),
  root_body="pelvis",
  foot_sites=("left_foot", "right_foot"),
  lr_pairs=(("left_", "right_"),),
  # Roll and yaw axes flip under a sagittal reflection; pitch axes do not.
  negate_under_mirror=("_roll", "_yaw"),
  default_height=0.78,
  walking_height=0.76,
  mjspec_factory="mjlab.asset_zoo.robots.unitree_g1.g1_constants:get_spec",
  entity_cfg_factory="mjlab.asset_zoo.robots:get_g1_robot_cfg",
  clearance_joints=_side("left", _ARM) + _side("right", _ARM),
  clearance_preferred=_side("left", _ARM[1:2]) + _side("right", _ARM[1:2]),
)
