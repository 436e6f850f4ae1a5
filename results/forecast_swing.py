"""How much arm swing the predictor forecasts from a clip's legs when their
cadence or stride is changed: is the robot's faster, shorter gait why PSM's
style target hardly swings?

Each clip is played `--cadence` times faster at the same walking speed (its
root's horizontal displacement divided by the factor; the stance feet then
slide, which the predictor's root-frame inputs do not see) and with its leg
joints' excursions about their mean scaled by `--leg-amplitude`; the table
gives the standard deviation of the step-0 forecast of a few arm joints over
the clip's walking frames, and the mean step length measured on the changed
clip beside the one the predictor forecasts from it (PSM's gait target pulls
the robot from the first towards the second); `style_ceiling.segment_forecasts`.

  python results/forecast_swing.py ../shared/data/lafan1_g1_walk/walk1_subject2.csv \
    ../shared/data/lafan1_g1_walk/walk3_subject2.csv --cadence 1 1.5 2.5 \
    --leg-amplitude 1 0.4
"""

from __future__ import annotations

import argparse
import itertools
from dataclasses import replace
from pathlib import Path

import numpy as np
from style_ceiling import segment_forecasts

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.features.layout import FeatureLayout
from mjlab_psm.motion import Clip, load_clip
from mjlab_psm.motion.kinematics import RobotKinematics
from mjlab_psm.motion.resample import resample
from mjlab_psm.robots import G1
from mjlab_psm.style.predictor_io import load_style_predictor

JOINTS = ("left_shoulder_pitch_joint", "right_shoulder_pitch_joint", "left_elbow_joint")
LEGS = ("hip", "knee", "ankle")


def warped(clip: Clip, cadence: float, leg_amplitude: float) -> Clip:
  """`clip` `cadence` times faster at its own speed, leg excursions scaled."""
  root = clip.root_pos.copy()
  root[:, :2] = root[0, :2] + (root[:, :2] - root[0, :2]) / cadence
  legs = [i for i, j in enumerate(G1.joint_names) if any(k in j for k in LEGS)]
  joints = clip.joint_pos.copy()
  mean = joints[:, legs].mean(0)
  joints[:, legs] = mean + leg_amplitude * (joints[:, legs] - mean)
  return replace(clip, fps=clip.fps * cadence, root_pos=root, joint_pos=joints)


def main() -> None:
  ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  ap.add_argument("clips", type=Path, nargs="+")
  ap.add_argument("--cadence", type=float, nargs="+", default=[1.0, 2.5])
  ap.add_argument("--leg-amplitude", type=float, nargs="+", default=[1.0, 0.4])
  ap.add_argument("--predictor", default="", help="a predictor file; default: bundled")
  args = ap.parse_args()

  layout, kin = FeatureLayout.from_robot(G1), RobotKinematics(G1)
  predictor = load_style_predictor(args.predictor, layout, "cpu")  # "": bundled
  cols = [G1.upper_body_joints.index(j) for j in JOINTS]
  step = layout.target_names.index("step_length")
  names = " / ".join(j.removesuffix("_joint") for j in JOINTS)
  print(
    f"| clip | cadence | leg amplitude | frames | forecast std (rad): {names} "
    "| step length (m): measured / forecast |"
  )
  print("| --- | --- | --- | --- | --- | --- |")
  for file in args.clips:
    clip = load_clip(file)
    for c, a in itertools.product(args.cadence, args.leg_amplitude):
      segments = segment_forecasts(
        resample(warped(clip, c, a), CONTROL_FPS), predictor, layout, kin
      )
      _, forecasts, targets = zip(*segments, strict=True)
      forecast, target = np.concatenate(forecasts), np.concatenate(targets)
      std = " / ".join(f"{s:.3f}" for s in forecast[:, cols].std(0))
      steps = f"{target[:, step].mean():.3f} / {forecast[:, step].mean():.3f}"
      print(f"| {clip.name} | x{c:g} | x{a:g} | {len(forecast)} | {std} | {steps} |")


if __name__ == "__main__":
  main()
