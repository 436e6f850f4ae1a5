"""Which of the predictor's inputs makes PSM's style target still?

A PSM policy walks a held-out clip window's velocity schedule (the harness's
nominal trial, one env on the CPU) while its `StyleState`'s predictor inputs
are recorded every step: the 25-step history (hip/knee angles, root-frame
feet, yaw-frame twist) and the command cues. The clip's own inputs over the
same window come from the offline features. The predictor is then run on
both, and on each with one input group swapped for the other's, and the
table gives the standard deviation of a few arm joints' step-0 forecast over
the window: the group whose swap moves the forecast's swing is the one the
predictor reads the swing from.

  python results/forecast_inputs.py ../shared/data/lafan1_g1_walk \
    --policy results/policies/psm.pt [--predictor OTHER.pt]

`--predictor` forecasts with another predictor on the same recorded inputs
(the rollout keeps the policy's own): what its style target would have been.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch
from plot_arm_swing import NOMINAL, forward_windows, nominal_rollout

from mjlab_psm.constants import CONTROL_FPS, HISTORY_LEN
from mjlab_psm.eval import PolicySpec, ProtocolCfg
from mjlab_psm.features.gait import ContactRule
from mjlab_psm.features.layout import FeatureLayout
from mjlab_psm.features.offline import clip_features, windows
from mjlab_psm.motion import WalkingFilterCfg, load_clip
from mjlab_psm.motion.kinematics import RobotKinematics
from mjlab_psm.motion.resample import resample
from mjlab_psm.motion.walking import located_walking_segments
from mjlab_psm.robots import G1
from mjlab_psm.style.predictor_io import load_style_predictor

JOINTS = ("left_shoulder_pitch_joint", "right_shoulder_pitch_joint", "left_elbow_joint")


def robot_inputs(policy: str, schedule, cfg: ProtocolCfg):
  """(history (T, 25, H), cues (T, C), measured (T, 25), target (T, 25)) of a
  PSM policy's nominal trial, warm-up left out, and its predictor and layout."""
  spec = PolicySpec.parse(f"psm=G1-Velocity-PSM:{policy}")

  def record(s):
    return tuple(
      x[0].clone()
      for x in (s.buffers.history, s.buffers.cues, s.buffers.measured, s.command)
    )

  rollouts, records, state = nominal_rollout(spec, schedule, cfg, record)
  if rollouts.fell[0]:
    raise SystemExit(f"the policy fell at step {rollouts.fall_step[0]}")
  steps, warm = rollouts.joint_pos.shape[1], round(cfg.warmup_s * CONTROL_FPS)
  arrays = (torch.stack(x)[warm:] for x in zip(*records[-steps:], strict=True))
  return (*arrays, state.predictor, state.layout)


def clip_inputs(schedule, layout: FeatureLayout, steps: int):
  """(history, cues, next-step targets, skipped) of the clip over the
  window's frames, from the features; the first `skipped` frames have less
  than a full history."""
  start, seg = window_segment(schedule, steps)
  first = schedule.start_frame - start - HISTORY_LEN + 1  # window ending there
  feats = clip_features(seg, RobotKinematics(G1).forward(seg), layout, ContactRule())
  history, cues, targets = windows(feats, horizon=1)
  skipped = max(0, -first)
  rows = slice(first + skipped, first + steps)
  return history[rows], cues[rows], targets[rows, 0], skipped


def window_segment(schedule, steps: int):
  """(first frame, segment) of the walking segment of the schedule's clip
  (50 Hz) that holds its window's `steps` frames."""
  clip = resample(load_clip(schedule.clip_file), CONTROL_FPS)
  for start, seg in located_walking_segments(clip, WalkingFilterCfg(), G1):
    if start <= schedule.start_frame <= start + seg.num_frames - steps:
      return start, seg
  raise SystemExit(f"{schedule.name}: no walking segment holds the window")


def main() -> None:
  ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  ap.add_argument("clips", type=Path)
  ap.add_argument("--clip", default="walk1_subject2")
  ap.add_argument("--policy", required=True, help="a G1-Velocity-PSM checkpoint")
  ap.add_argument("--predictor", type=Path, help="forecast with this one instead")
  args = ap.parse_args()

  schedule = forward_windows(args.clips, args.clip)[0]
  r_hist, r_cues, measured, target, predictor, layout = robot_inputs(
    args.policy, schedule, NOMINAL
  )
  c_hist, c_cues, c_target, skipped = clip_inputs(schedule, layout, len(r_hist))
  r_hist, r_cues = r_hist[skipped:], r_cues[skipped:]
  measured, target = measured[skipped:], target[skipped:]
  n = min(len(r_hist), len(c_hist))
  robot = (r_hist[:n].float(), r_cues[:n].float())
  clip = (torch.as_tensor(c_hist[:n]).float(), torch.as_tensor(c_cues[:n]).float())
  if args.predictor:
    predictor = load_style_predictor(str(args.predictor), layout, "cpu")
    with torch.no_grad():
      target = predictor(*robot)[:, 0]
  names = layout.history_names
  groups = {
    "hip/knee angles": [i for i, x in enumerate(names) if x.endswith("_joint")],
    "root-frame feet": [i for i, x in enumerate(names) if "_foot_" in x],
    "twist": [i for i, x in enumerate(names) if x.startswith("root_")],
  }
  groups["feet + twist"] = groups["root-frame feet"] + groups["twist"]
  cols = [G1.upper_body_joints.index(j) for j in JOINTS]

  def swing(history, cues) -> str:
    with torch.no_grad():
      forecast = predictor(history, cues)[:, 0].numpy()
    return " / ".join(f"{s:.3f}" for s in forecast[:, cols].std(0))

  print(f"{n} windows of {schedule.name}; forecast std (rad), left / right")
  print("shoulder pitch, left elbow\n")
  print(
    "| inputs | robot's, with this group from the clip | clip's, with it from the robot |"
  )
  print("| --- | --- | --- |")
  print(f"| none swapped | {swing(*robot)} | {swing(*clip)} |")
  for label, idx in groups.items():
    mixed = []
    for base, other in ((robot, clip), (clip, robot)):
      history = base[0].clone()
      history[..., idx] = other[0][..., idx]
      mixed.append(swing(history, base[1]))
    print(f"| {label} | {mixed[0]} | {mixed[1]} |")
  print(f"| command cues | {swing(robot[0], clip[1])} | {swing(clip[0], robot[1])} |")
  channel_table(names, robot[0][:, -1].numpy(), clip[0][:, -1].numpy())
  with torch.no_grad():
    from_clip = predictor(*clip)[:, 0]
  gait = slice(layout.num_upper, None)
  gait_table(
    layout.target_names[gait],
    [x[:n, gait] for x in (measured, target, from_clip, torch.as_tensor(c_target))],
  )


def dominant_hz(x: np.ndarray) -> float:
  """Frequency of the largest non-constant Fourier component of a 50 Hz series."""
  power = np.abs(np.fft.rfft(x - x.mean()))[1:]
  return float(np.fft.rfftfreq(len(x), 1.0 / CONTROL_FPS)[1:][power.argmax()])


def channel_table(names, robot: np.ndarray, clip: np.ndarray) -> None:
  print("\nhistory channels over the window (newest step of each history)\n")
  print("| channel | mean robot / clip | std robot / clip | dominant Hz robot / clip |")
  print("| --- | --- | --- | --- |")
  for i, name in enumerate(names):
    r, c = robot[:, i], clip[:, i]
    print(
      f"| {name} | {r.mean():.3f} / {c.mean():.3f} | {r.std():.3f} / {c.std():.3f}"
      f" | {dominant_hz(r):.2f} / {dominant_hz(c):.2f} |"
    )


def gait_table(names, series) -> None:
  print("\ngait descriptors, mean over the window\n")
  print("| descriptor | robot measured | its target | forecast from clip | clip |")
  print("| --- | --- | --- | --- | --- |")
  for i, name in enumerate(names):
    print(f"| {name} | " + " | ".join(f"{x[:, i].mean():.3f}" for x in series) + " |")


if __name__ == "__main__":
  main()
