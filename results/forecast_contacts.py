"""How often PSM's style target puts the G1's arms into its body.

The target is the predictor's step-0 forecast of the upper body. Driven by a
clip's own legs and twist (as in `style_ceiling.py`), the forecast replaces the
clip's upper body in its walking frames, and `motion.clearance`'s collision
check (the task's collision geoms) counts the frames where an arm body
interpenetrates another body; the clip's own pose is counted beside it. A
target in contact is one r_up pays for and `self_collisions` charges.
With `--policy`, the same check runs on a G1-Velocity-PSM policy's nominal
rollout of each held-out clip's first forward window (one env, CPU): its
style target on its own legs and root, and its own pose.

  python results/forecast_contacts.py ../shared/data/lafan1_g1_walk \\
    --predictor bundled --predictor cleared=.work/pred_clear/predictor.pt \\
    [--policy results/policies/psm.pt]
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

import numpy as np
from plot_arm_swing import NOMINAL, forward_windows, nominal_rollout
from style_ceiling import HELD_OUT, forecast_track, named_clips

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.eval import PolicySpec
from mjlab_psm.features.layout import FeatureLayout
from mjlab_psm.motion import Clip
from mjlab_psm.motion.clearance import arm_contact_frames
from mjlab_psm.motion.kinematics import RobotKinematics
from mjlab_psm.robots import G1
from mjlab_psm.style.predictor_io import load_style_predictor


def rollout_contacts(policy: Path, clips: Path) -> None:
  """Target and robot pose in arm contact along the policy's own rollouts."""
  spec = PolicySpec.parse(f"psm=G1-Velocity-PSM:{policy}")
  upper = G1.index(G1.upper_body_joints)

  def record(state):
    data = state.robot.data
    pose = (data.root_link_pos_w[0], data.root_link_quat_w[0], data.joint_pos[0])
    target = state.command[0, : state.layout.num_upper]
    return [x.numpy().astype(np.float64) for x in (*pose, target)], bool(
      state.buffers.forecast_valid[0]
    )

  print(
    "\n| policy rollout | window | steps | robot pose in contact | target in contact |"
  )
  print("| --- | --- | --- | --- | --- |")
  for name in HELD_OUT:
    schedule = forward_windows(clips, name)[0]
    _, records, _ = nominal_rollout(spec, schedule, NOMINAL, record)
    pos, quat, joints, target = (
      np.stack(x) for x in zip(*(r for r, valid in records if valid), strict=True)
    )
    robot = Clip("robot", CONTROL_FPS, pos, quat, joints)
    aimed = joints.copy()
    aimed[:, upper] = target
    own = arm_contact_frames(robot, G1)
    hit = arm_contact_frames(replace(robot, joint_pos=aimed), G1)
    print(
      f"| {policy.name} | {schedule.name} | {len(own)} | {100 * own.mean():.0f} % | "
      f"{100 * hit.mean():.0f} % |"
    )


def main() -> None:
  ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  ap.add_argument("clips", type=Path)
  ap.add_argument(
    "--predictor", action="append", default=[], help="NAME=FILE, or 'bundled'"
  )
  ap.add_argument("--clip-names", nargs="+", default=[*HELD_OUT, "walk2_subject4"])
  ap.add_argument("--every", type=int, default=5, help="check every n-th frame")
  ap.add_argument("--policy", type=Path, help="a G1-Velocity-PSM checkpoint")
  args = ap.parse_args()
  layout, kin = FeatureLayout.from_robot(G1), RobotKinematics(G1)
  upper = G1.index(G1.upper_body_joints)
  clips = named_clips(args.clips, args.clip_names)
  print(
    "| predictor | clip | frames checked | clip pose in contact | target in contact |"
  )
  print("| --- | --- | --- | --- | --- |")
  for spec in args.predictor or ["bundled"]:
    name, _, path = spec.partition("=")
    predictor = load_style_predictor(path, layout, "cpu")
    for clip in clips:
      forecast = forecast_track(clip, predictor, layout, kin)
      walking = ~np.isnan(forecast).any(axis=1)
      joint_pos = clip.joint_pos.copy()
      joint_pos[np.ix_(walking, upper)] = forecast[walking]
      target = replace(clip, joint_pos=joint_pos)
      frames = np.flatnonzero(walking)[:: args.every]
      own = arm_contact_frames(clip, G1, frames)
      hit = arm_contact_frames(target, G1, frames)
      n = len(frames)
      print(
        f"| {name} | {clip.name} | {n} | {own.sum()} ({100 * own.mean():.0f} %) | "
        f"{hit.sum()} ({100 * hit.mean():.0f} %) |"
      )
  if args.policy is not None:
    rollout_contacts(args.policy, args.clips)


if __name__ == "__main__":
  main()
