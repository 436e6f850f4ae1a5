"""Fit `HumanSteps`: the clips' stride and step period as lines in planar speed.

Every touchdown in the walking segments of the training clips (the held-out
subject left out) gives a stride along the clip's smoothed direction of
travel and the period since the previous touchdown (`features.touchdowns`, the
rule the step rewards use online). Their medians per 0.1 m/s of commanded
speed are fitted by a line over 0.2-1.2 m/s; the held-out clips are printed
beside the fit. Then the step width (the gait descriptor) by commanded speed,
training against held-out subjects, over the harness's clip windows: what a
width target that follows the command would learn; and the mean step width
and foot yaw of each group.

  python results/step_targets.py ../shared/data/lafan1_g1_walk
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch
from nominal_trial import clip_windows, training_clips

from mjlab_psm.constants import CONTROL_FPS, GAIT_NAMES
from mjlab_psm.features.offline import clip_steps, command_twist
from mjlab_psm.motion import load_clips
from mjlab_psm.motion.kinematics import RobotKinematics
from mjlab_psm.motion.resample import resample
from mjlab_psm.motion.walking import WalkingFilterCfg, walking_segments
from mjlab_psm.robots import G1
from mjlab_psm.scripts.eval import HELD_OUT
from mjlab_psm.style.rewards import HumanSteps


def touchdowns(clips) -> np.ndarray:
  """(E, 3) speed, stride and period of every touchdown after a segment's first."""
  kin, rows = RobotKinematics(G1), []
  for clip in clips:
    for seg in walking_segments(resample(clip, CONTROL_FPS), WalkingFilterCfg(), G1):
      steps = clip_steps(seg, kin.forward(seg))
      twist = command_twist(seg)
      landed = (steps.age == 0) & (steps.count == 2)
      speed = torch.linalg.norm(twist[:, :2], dim=-1)
      rows.append(torch.stack([speed, steps.stride, steps.period], -1)[landed])
  return torch.cat(rows).numpy()


def binned(e: np.ndarray, width: float = 0.1, least: int = 20) -> np.ndarray:
  """(B, 3) bin centre, median stride, median period per speed bin."""
  out = []
  for lo in np.arange(0.0, e[:, 0].max(), width):
    m = (e[:, 0] >= lo) & (e[:, 0] < lo + width)
    if m.sum() >= least:
      out.append((lo + width / 2, np.median(e[m, 1]), np.median(e[m, 2])))
  return np.array(out)


STANCE = ("step_width", "left_foot_yaw", "right_foot_yaw")


def stance(clips: Path, names) -> np.ndarray:
  """(F, 4) commanded planar speed, step width and left / right foot yaw of
  every harness window frame."""
  channels = [len(G1.upper_body_joints) + GAIT_NAMES.index(d) for d in STANCE]
  rows = []
  for name in names:
    for s in clip_windows(clips, name, None):
      ref, twist = np.asarray(s.reference), np.asarray(s.twist)
      n = min(len(ref), len(twist))
      speed = np.hypot(*twist[:n, :2].T)
      rows.append(np.concatenate([speed[:, None], ref[:n][:, channels]], -1))
  return np.concatenate(rows)


def print_widths(clips: Path) -> None:
  groups = {
    "training": stance(clips, training_clips(clips)),
    "held-out": stance(clips, HELD_OUT),
  }
  print("\n| speed (m/s) | " + " | ".join(f"{g} width (m)" for g in groups) + " |")
  print("| --- |" + " --- |" * len(groups))
  for lo in np.arange(0.2, 1.4, 0.2):
    cells = []
    for w in groups.values():
      m = (w[:, 0] >= lo) & (w[:, 0] < lo + 0.2)
      cells.append(f"{w[m, 1].mean():.3f} ± {w[m, 1].std():.3f}" if m.any() else "-")
    print(f"| {lo:.1f}-{lo + 0.2:.1f} | " + " | ".join(cells) + " |")
  for group, w in groups.items():
    means = ", ".join(
      f"{d} {m:+.3f}" for d, m in zip(STANCE, w[:, 1:].mean(0), strict=True)
    )
    print(f"{group} mean: {means}")


def main() -> None:
  ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  ap.add_argument("clips", type=Path)
  args = ap.parse_args()
  train = binned(touchdowns(load_clips(args.clips, exclude=HELD_OUT)))
  lo, hi = HumanSteps().speed_range
  fit = train[(train[:, 0] > lo) & (train[:, 0] < hi)]
  stride = np.polyfit(fit[:, 0], fit[:, 1], 1)
  period = np.polyfit(fit[:, 0], fit[:, 2], 1)
  print("| speed (m/s) | stride (m) | period (s) |\n| --- | --- | --- |")
  for v, s, p in train:
    print(f"| {v:.2f} | {s:.3f} | {p:.3f} |")
  print(f"\nstride = {stride[1]:.3f} + {stride[0]:.3f} v")
  print(f"period = {period[1]:.3f} + {period[0]:.3f} v")
  print(f"defaults: {HumanSteps()}")
  steps = HumanSteps()
  for name in HELD_OUT:
    e = touchdowns(load_clips(args.clips, names=(name,)))
    e = e[(e[:, 0] > lo)]
    target_s, target_p = steps.targets(torch.as_tensor(e[:, 0]))
    print(
      f"{name}: {len(e)} touchdowns at {np.median(e[:, 0]):.2f} m/s; stride "
      f"{np.median(e[:, 1]):.3f} (target {target_s.median():.3f}), period "
      f"{np.median(e[:, 2]):.3f} (target {target_p.median():.3f})"
    )
  print_widths(args.clips)


if __name__ == "__main__":
  main()
