"""G1-Tracking: the clip-tracking baseline, on the velocity tasks' MDP.

One policy per reference clip (`--env.commands.motion.motion-file PATH`:
LAFAN1-G1 CSV, BONES-SEED CSV or tracking npz). BeyondMimic's machinery comes
from mjlab's `MotionCommand` as its G1 tracking task sets it up (body names,
"torso_link" anchor, adaptive start sampling in training, the clip's start
in play), without its reference-state initialisation (below). Everything
else is `g1_locomotion_env_cfg`, so the only difference from G1-Velocity-PSM
is where the upper-body target comes from: the clip's pose at the current
frame here, the predictor's forecast there.

Rewards: r_loco unchanged, with the velocity command (`twist`) following the
clip's smoothed root twist at the current frame, plus r_imit
(`imitation_upper_body`: PSM's r_up kernel, sigma and weight against the clip's
upper-body pose), ramped in by PSM's curriculum (same `upper_iters`, fading
`pose_upper` likewise; no gait terms).

Deployment: besides the velocity tasks' inputs, the actor observes the clip
phase (`motion_phase`, frame / number of frames) and the clip's upper-body pose
at that frame (`reference_upper_body`, 17 angles minus the default pose), and
its `command` is the clip's twist there. A deployed policy therefore needs the
clip itself, played one frame per 20 ms control step from frame 0 and looped;
the exported ONNX holds the policy only.

Differences from mjlab's `Mjlab-Tracking-Flat-Unitree-G1`, and why:
- no full-body tracking rewards (anchor and body pose / velocity errors): the
  legs are free as in the velocity tasks, which this baseline is compared with;
- the velocity tasks' terminations (fall over at 70 deg, 20 s time-out), not
  the anchor / end-effector deviation ones, so fall rates compare across tasks;
- the velocity tasks' observations (no anchor pose, no 58-number joint
  reference), pushes and domain randomisation, for the same reason;
- the velocity tasks' reset (standing in the default pose, at rest), not
  BeyondMimic's reference-state initialisation (the clip's state at the
  sampled frame, perturbed): the motion command only picks the frame
  (`reset_to_clip=False`), so the three tasks share one reset, and PPO, which
  hardly learns from mid-stride starts, learns from standing ones
  (results/README.md, "Tracking"). The velocity command curriculum is
  dropped: the clip sets the speeds;
- one reward term more, `termination` (mjlab's `is_terminated`, weight
  -1000, i.e. -20 per fall after mjlab's dt scaling): without it, r_loco's
  positive terms pay too little early against the action-rate penalty, and
  PPO learns to fall at once (results/README.md, "Tracking").
- ONNX export as the velocity tasks (policy only), not mjlab's tracking runner
  bundling the reference arrays behind a time-step input.
As in mjlab, a clip that ends mid-episode is resampled (a new frame, the robot
left where it is), and in play the clip loops.

G1-Tracking-FullBody (`full_body=True`) adds what the upper-body baseline
leaves free: mjlab's BeyondMimic body terms `motion_body_pos` and
`motion_body_ori` (its weights and stds) over the motion command's 14 bodies,
legs included, and the clip's leg pose beside the upper body's in the actor's
input (`reference_lower_body`). They ramp in over PSM's `gait_iters` as PSM's
gait rewards do, and fade the same gait-phase shaping: the legs follow the
clip's timing where PSM's follow its gait descriptors. These terms compare
body poses relative to the anchor (the clip's bodies moved onto the robot's
torso position and heading), so they hold with the shared standing reset.
Left out: BeyondMimic's global anchor terms (world position and orientation
against the clip's, meaningful only for a robot started on the clip) and its
world-frame body velocity terms (the robot's heading is not the clip's).
"""

from __future__ import annotations

from copy import deepcopy
from dataclasses import fields

from mjlab.envs import ManagerBasedRlEnvCfg
from mjlab.envs.mdp.rewards import is_terminated
from mjlab.managers.curriculum_manager import CurriculumTermCfg
from mjlab.managers.observation_manager import ObservationTermCfg
from mjlab.managers.reward_manager import RewardTermCfg
from mjlab.managers.scene_entity_config import SceneEntityCfg
from mjlab.tasks.tracking.config.g1.env_cfgs import unitree_g1_flat_tracking_env_cfg

from mjlab_psm.robots import G1
from mjlab_psm.style.config import PsmStyleCfg
from mjlab_psm.style.curriculum import style_curriculum
from mjlab_psm.style.state import TWIST
from mjlab_psm.tasks.tracking.clip import MOTION
from mjlab_psm.tasks.tracking.mdp import (
  ClipMotionCommandCfg,
  ClipTwistCommandCfg,
  imitation_upper_body,
  motion_phase,
  reference_joint_pos,
)
from mjlab_psm.tasks.velocity.config.g1.env_cfgs import (
  GAIT_SHAPING_TERMS,
  UPPER_SHAPING_TERMS,
  g1_locomotion_env_cfg,
)

IMITATION = "imitation_upper_body"
TERMINATION = "termination"
BODY_TERMS = ("motion_body_pos", "motion_body_ori")
"""G1-Tracking-FullBody's BeyondMimic terms (anchor-relative body poses)."""


def g1_tracking_env_cfg(
  play: bool = False, full_body: bool = False
) -> ManagerBasedRlEnvCfg:
  cfg = g1_locomotion_env_cfg(play=play)
  style = PsmStyleCfg()

  stock_cfg = unitree_g1_flat_tracking_env_cfg(play=play)
  stock = stock_cfg.commands[MOTION]
  motion = ClipMotionCommandCfg(
    **{f.name: getattr(stock, f.name) for f in fields(stock)}
  )
  del cfg.commands[TWIST]
  cfg.commands[MOTION] = motion
  cfg.commands[TWIST] = ClipTwistCommandCfg(motion_command_name=MOTION)

  # Start standing, by the velocity tasks' reset events, at a sampled frame.
  motion.reset_to_clip = False
  cfg.curriculum.pop("command_vel", None)

  upper = SceneEntityCfg("robot", joint_names=G1.upper_body_joints, preserve_order=True)
  lower = SceneEntityCfg("robot", joint_names=G1.lower_body_joints, preserve_order=True)
  references = {"reference_upper_body": upper} | (
    {"reference_lower_body": lower} if full_body else {}
  )
  for group in ("actor", "critic"):
    terms = cfg.observations[group].terms
    terms["motion_phase"] = ObservationTermCfg(
      func=motion_phase, params={"command_name": MOTION}
    )
    for name, joints in references.items():
      terms[name] = ObservationTermCfg(
        func=reference_joint_pos,
        params={"command_name": MOTION, "asset_cfg": deepcopy(joints)},
      )

  cfg.rewards[TERMINATION] = RewardTermCfg(func=is_terminated, weight=-1000.0)
  cfg.rewards[IMITATION] = RewardTermCfg(
    func=imitation_upper_body,
    weight=style.upper_weight,
    params={
      "command_name": MOTION,
      "sigma": dict(style.upper_sigma),
      "asset_cfg": deepcopy(upper),
    },
  )
  body_terms = BODY_TERMS if full_body else ()
  for name in body_terms:
    cfg.rewards[name] = deepcopy(stock_cfg.rewards[name])
  if not play:
    cfg.curriculum["style"] = CurriculumTermCfg(
      func=style_curriculum,
      params={
        "upper_terms": (IMITATION,),
        "gait_terms": body_terms,
        "upper_shaping_terms": UPPER_SHAPING_TERMS,
        "gait_shaping_terms": GAIT_SHAPING_TERMS if full_body else (),
        "upper_iters": style.upper_iters,
        "gait_iters": style.gait_iters,
        "shaping_floor": style.shaping_floor,
        "steps_per_iteration": style.steps_per_iteration,
      },
    )
  return cfg
