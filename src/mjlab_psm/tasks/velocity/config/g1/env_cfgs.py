"""G1-Velocity-Vanilla and G1-Velocity-PSM: one locomotion MDP, style or not.

The locomotion MDP (`g1_locomotion_env_cfg`, which G1-Tracking shares too)
starts from mjlab's stock `Mjlab-Velocity-Flat-Unitree-G1` config and changes:
- actor observes foot contacts too (the stock task gives them to the critic
  only); no phase clock, no predictor output, so the deployed interface is
  vanilla RL's;
- a root-height drift penalty (`root_height`), which the stock task lacks;
- the stock posture term is split into legs (`pose`) and upper body
  (`pose_upper`), same stds, weights 12/29 and 17/29 of the stock weight: PSM's
  curriculum fades `pose_upper` as the upper-body style comes in, instead of
  letting it pull the arms back to the default pose;
- `foot_clearance` and `foot_swing_height` are named the generic gait-phase
  shaping that PSM's curriculum attenuates;
- `track_turn_rate`, the yaw-rate tracking of a gait cycle's mean, at weight 0
  (off in Vanilla; `--reward-weight track_turn_rate W` turns it on; PSM's
  style switches it on: `style/steering.py`).
Kept as stock: velocity tracking, upright, joint limits, action rate,
slip and soft landing (impacts), self collisions, friction / encoder-bias /
CoM randomisation and pushes every 1-3 s throughout training.
"""

from __future__ import annotations

import re
from copy import deepcopy

from mjlab.envs import ManagerBasedRlEnvCfg
from mjlab.managers.observation_manager import ObservationTermCfg
from mjlab.managers.reward_manager import RewardTermCfg
from mjlab.tasks.velocity import mdp as vel_mdp
from mjlab.tasks.velocity.config.g1.env_cfgs import unitree_g1_flat_env_cfg

from mjlab_psm.robots import G1
from mjlab_psm.style.config import PsmStyleCfg, add_psm_style
from mjlab_psm.style.steering import turn_rate_term
from mjlab_psm.tasks.velocity.mdp import root_height_l2

GAIT_SHAPING_TERMS = ("foot_clearance", "foot_swing_height")
UPPER_SHAPING_TERMS = ("pose_upper",)


def g1_locomotion_env_cfg(play: bool = False) -> ManagerBasedRlEnvCfg:
  cfg = unitree_g1_flat_env_cfg(play=play)

  cfg.observations["actor"].terms["foot_contact"] = ObservationTermCfg(
    func=vel_mdp.foot_contact, params={"sensor_name": "feet_ground_contact"}
  )

  split_posture(cfg)
  cfg.rewards["root_height"] = RewardTermCfg(
    func=root_height_l2, weight=-10.0, params={"target_height": G1.walking_height}
  )
  yaw = cfg.rewards["track_angular_velocity"].params
  cfg.rewards["track_turn_rate"] = turn_rate_term(yaw["command_name"], yaw["std"], 0.0)
  return cfg


def split_posture(cfg: ManagerBasedRlEnvCfg) -> None:
  """Split mjlab's G1 posture term `pose` into legs (`pose`) and upper body
  (`pose_upper`, `UPPER_SHAPING_TERMS`), in place: a full-body posture term
  pulls the arms to the default pose against the style reward, and only its
  upper part should fade as style comes in."""
  pose = cfg.rewards["pose"]
  n_up, n_all = len(G1.upper_body_joints), len(G1.joint_names)
  upper = deepcopy(pose)
  _restrict_posture(upper, G1.upper_body_joints, pose.weight * n_up / n_all)
  _restrict_posture(pose, G1.lower_body_joints, pose.weight * (n_all - n_up) / n_all)
  cfg.rewards["pose_upper"] = upper


def _restrict_posture(
  term: RewardTermCfg, joints: tuple[str, ...], weight: float
) -> None:
  """Limit mjlab's posture term to `joints`, keeping only the stds that apply."""
  term.weight = weight
  term.params["asset_cfg"].joint_names = joints
  for key in ("std_standing", "std_walking", "std_running"):
    term.params[key] = {
      pat: std
      for pat, std in term.params[key].items()
      if any(re.fullmatch(pat, n) for n in joints)
    }


def g1_vanilla_env_cfg(play: bool = False) -> ManagerBasedRlEnvCfg:
  return g1_locomotion_env_cfg(play=play)


def g1_psm_env_cfg(play: bool = False) -> ManagerBasedRlEnvCfg:
  cfg = g1_locomotion_env_cfg(play=play)
  add_psm_style(
    cfg,
    PsmStyleCfg(
      upper_shaping_terms=UPPER_SHAPING_TERMS, gait_shaping_terms=GAIT_SHAPING_TERMS
    ),
  )
  if play:
    cfg.curriculum.pop("style", None)
  return cfg
