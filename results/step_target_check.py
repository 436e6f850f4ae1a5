"""What the gait targets ask of a policy's shuffle, beside what the clip does.

A G1-Velocity-PSM policy walks a held-out clip window's velocity schedule
(the harness's nominal trial, one env on the CPU) while its `StyleState` is
recorded every step. Over the window (warm-up left out) the table gives:
- the predictor's `step_length` target (instantaneous foot separation along
  the heading, forecast from the robot's own legs) against the robot's and the
  clip's measured separation;
- the step rewards' targets (`HumanSteps` at the commanded speed: the stride
  and period of a touchdown) against the robot's touchdowns and the clip's
  over the same frames (`features.touchdowns`).
The ratios are target / clip: what share of the human step the target asks
for while the robot shuffles.

  python results/step_target_check.py ../shared/data/lafan1_g1_walk \
    --policy results/policies/psm_prev.pt
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch
from nominal_trial import (
  NOMINAL,
  clip_windows,
  nominal_rollout,
  warmup_steps,
  window_segment,
)

from mjlab_psm.constants import GAIT_NAMES
from mjlab_psm.eval import PolicySpec
from mjlab_psm.features.offline import clip_steps, command_twist
from mjlab_psm.motion.kinematics import RobotKinematics
from mjlab_psm.robots import G1
from mjlab_psm.style.rewards import HumanSteps

STEP_LENGTH = 17 + GAIT_NAMES.index("step_length")


def robot_steps(policy: str, schedule) -> dict[str, np.ndarray]:
  """Per step of the nominal trial (warm-up left out): the step-length target
  and measurement, the commanded speed, and the held touchdown state."""
  spec = PolicySpec.parse(f"psm=G1-Velocity-PSM:{policy}")

  def record(s):
    cmd = s._env.command_manager.get_command(s.cfg.twist_command_name)[0]
    held = s.buffers.step_state
    return (
      s.command[0, STEP_LENGTH].item(),
      s.buffers.measured[0, STEP_LENGTH].item(),
      torch.linalg.norm(cmd[:2]).item(),
      held.stride[0].item(),
      held.period[0].item(),
      held.age[0].item(),
      held.count[0].item(),
    )

  rollouts, records, _ = nominal_rollout(spec, schedule, NOMINAL, record)
  if rollouts.fell[0]:
    raise SystemExit(f"the policy fell at step {rollouts.fall_step[0]}")
  steps, warm = rollouts.joint_pos.shape[1], warmup_steps()
  rows = np.array(records[-steps:])[warm:]
  names = ("target", "measured", "speed", "stride", "period", "age", "count")
  return dict(zip(names, rows.T, strict=True))


def clip_window_steps(schedule, steps: int) -> dict[str, np.ndarray]:
  """The clip's touchdowns over the window's frames and its commanded speed."""
  start, seg = window_segment(schedule, steps)
  held = clip_steps(seg, RobotKinematics(G1).forward(seg))
  twist = command_twist(seg)
  rows = slice(schedule.start_frame - start, schedule.start_frame - start + steps)
  landed = ((held.age == 0) & (held.count == 2))[rows].numpy()
  return {
    "speed": torch.linalg.norm(twist[rows, :2], dim=-1).numpy(),
    "stride": held.stride[rows].numpy()[landed],
    "period": held.period[rows].numpy()[landed],
  }


def main() -> None:
  ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  ap.add_argument("clips", type=Path)
  ap.add_argument("--clip", nargs="+", default=["walk1_subject2", "walk3_subject2"])
  ap.add_argument("--policy", required=True, help="a G1-Velocity-PSM checkpoint")
  args = ap.parse_args()
  human = HumanSteps()
  print("| clip window | quantity | robot | its target | clip | target / clip |")
  print("| --- | --- | --- | --- | --- | --- |")
  for name in args.clip:
    schedule = clip_windows(args.clips, name)[0]
    robot = robot_steps(args.policy, schedule)
    clip = clip_window_steps(schedule, len(robot["speed"]))
    landed = (robot["age"] == 0) & (robot["count"] == 2)
    stride_t, period_t = (
      x.numpy() for x in human.targets(torch.as_tensor(robot["speed"]))
    )
    clip_sep = schedule.reference[: len(robot["speed"]), STEP_LENGTH]
    # Separations are means over the window; touchdowns are medians over events.
    rows = (
      ("step_length, mean (m)", np.mean, robot["measured"], robot["target"], clip_sep),
      (
        "stride, median (m)",
        np.median,
        robot["stride"][landed],
        stride_t,
        clip["stride"],
      ),
      (
        "period, median (s)",
        np.median,
        robot["period"][landed],
        period_t,
        clip["period"],
      ),
    )
    for label, stat, r, t, c in rows:
      print(
        f"| {schedule.name} | {label} | {stat(r):.3f} | {np.mean(t):.3f} |"
        f" {stat(c):.3f} | {np.mean(t) / stat(c):.2f}x |"
      )
    print(
      f"| {schedule.name} | commanded speed (m/s) | {robot['speed'].mean():.3f} | |"
      f" {clip['speed'].mean():.3f} | |"
    )


if __name__ == "__main__":
  main()
