"""Does the forecast ask a PSM policy for the clips' toe-out, and what does the
leg posture term charge for it?

A G1-Velocity-PSM policy walks each held-out clip window's velocity schedule
(the harness's nominal trial, one env on the CPU) while its `StyleState` is
recorded every step. Per foot, over the windows (warm-up left out): the mean
foot yaw the predictor forecasts from the robot's own legs (the gait term's
target), the robot's measured foot yaw, and the clip's on the same frames;
then the price of the clip's toe-out in r_loco's `pose` term, whose walking
std holds the hip yaw at the default pose, and what a target that does not
follow the robot would pay: a kernel exp(-(yaw - toe-out)^2 / sigma^2) per
foot, its toe-out the training clips' mean foot yaw (their harness windows;
the held-out subject left out), priced per second at weight 0.5 a foot over
the robot's and the clip's steps.

  python results/foot_yaw_check.py ../shared/data/lafan1_g1_walk \
    --policy results/policies/psm_escape.pt
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from nominal_trial import (
  NOMINAL,
  clip_windows,
  nominal_rollout,
  training_clips,
  warmup_steps,
)
from tqdm import tqdm

from mjlab_psm.constants import GAIT_NAMES
from mjlab_psm.eval import PolicySpec

FEET = ("left_foot_yaw", "right_foot_yaw")
TARGET_WEIGHT = 0.5  # a foot, as each predictor gait term weighs
SIGMAS = (0.1, 0.15, 0.2)
CHANNELS = [17 + GAIT_NAMES.index(n) for n in FEET]
HIP_YAW_STD = 0.15  # mjlab's G1 walking std of the hip yaw in the `pose` term
NUM_JOINTS = 29  # the `pose` term averages over every joint


def window_yaw(policy: str, schedule) -> dict[str, np.ndarray] | None:
  """(T, 2) forecast, measured and clip foot yaw of one nominal trial; None
  where the policy fell."""
  spec = PolicySpec.parse(f"psm=G1-Velocity-PSM:{policy}")

  def record(s):
    return (
      s.command[0, CHANNELS].numpy().copy(),
      s.buffers.measured[0, CHANNELS].numpy().copy(),
    )

  rollouts, records, _ = nominal_rollout(spec, schedule, NOMINAL, record)
  if rollouts.fell[0]:
    return None
  steps, warm = rollouts.joint_pos.shape[1], warmup_steps()
  rows = records[-steps:][warm:]
  n = len(rows)
  return {
    "forecast": np.stack([r[0] for r in rows]),
    "measured": np.stack([r[1] for r in rows]),
    "clip": np.asarray(schedule.reference[warm : warm + n])[:, CHANNELS],
  }


def training_toe_out(clips: Path) -> np.ndarray:
  """(2,) mean foot yaw over the harness windows of the clips not held out."""
  refs = [
    np.asarray(s.reference)[:, CHANNELS]
    for n in training_clips(clips)
    for s in clip_windows(clips, n, None)
  ]
  return np.concatenate(refs).mean(axis=0)


def target_price(yaw: np.ndarray, toe_out: np.ndarray, sigma: float) -> float:
  """Reward per second of the toe-out kernel on (T, 2) foot yaw, both feet."""
  kernel = np.exp(-(((yaw - toe_out) / sigma) ** 2))
  return float(TARGET_WEIGHT * kernel.sum(axis=1).mean())


def pose_price(toe_out: float) -> float:
  """The factor the `pose` term's reward keeps when both hips yaw by `toe_out`
  rad (exp(-mean(err^2 / std^2)) over the 29 joints, the others at zero error)."""
  return float(np.exp(-2 * (toe_out / HIP_YAW_STD) ** 2 / NUM_JOINTS))


def main() -> None:
  ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  ap.add_argument("clips", type=Path)
  ap.add_argument("--clip", nargs="+", default=["walk1_subject2", "walk3_subject2"])
  ap.add_argument("--policy", required=True, help="a G1-Velocity-PSM checkpoint")
  ap.add_argument("--kind", default=None, help="only windows of this kind")
  ap.add_argument("--json", type=Path, help="write the figures here")
  args = ap.parse_args()
  schedules = [s for c in args.clip for s in clip_windows(args.clips, c, args.kind)]
  tracks = [window_yaw(args.policy, s) for s in tqdm(schedules, desc="windows")]
  kept = [t for t in tracks if t is not None]
  if not kept:
    raise SystemExit("the policy fell in every window")
  means = {k: np.concatenate([t[k] for t in kept]).mean(axis=0) for k in kept[0]}
  print(f"{len(kept)} of {len(schedules)} windows kept (a fall drops its window)")
  print("| foot | forecast (rad) | robot (rad) | clip (rad) |")
  print("| --- | --- | --- | --- |")
  for i, foot in enumerate(FEET):
    row = " | ".join(f"{means[k][i]:+.3f}" for k in ("forecast", "measured", "clip"))
    print(f"| {foot} | {row} |")
  toe_out = float(np.abs(means["clip"]).mean())
  print(
    f"pose term kept at the clips' toe-out ({toe_out:.3f} rad a hip): "
    f"{pose_price(toe_out):.3f} of its reward"
  )
  target = training_toe_out(args.clips)
  print(f"toe-out target (training clips' mean): {target[0]:+.3f} / {target[1]:+.3f}")
  print("| sigma (rad) | clip (1/s) | robot (1/s) | clip - robot |")
  print("| --- | --- | --- | --- |")
  prices = {}
  for sigma in SIGMAS:
    clip, robot = (
      target_price(np.concatenate([t[k] for t in kept]), target, sigma)
      for k in ("clip", "measured")
    )
    prices[str(sigma)] = {"clip": clip, "robot": robot}
    print(f"| {sigma} | {clip:.3f} | {robot:.3f} | {clip - robot:+.3f} |")
  if args.json:
    out = {k: v.tolist() for k, v in means.items()}
    out |= {
      "windows": len(kept),
      "of": len(schedules),
      "pose_kept": pose_price(toe_out),
      "toe_out_target": target.tolist(),
      "target_price": prices,
    }
    args.json.write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
  main()
