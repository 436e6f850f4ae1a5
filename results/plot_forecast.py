"""Plot the predictors' upper-body forecasts against the clip they are driven by.

Each predictor's step-0 forecast (`style_ceiling.forecast_track`: driven by the
clip's own lower body and twist, i.e. what a PSM policy that walked like the
clip would be asked to do with its arms) beside the clip's own joint angles,
for a few arm joints over the longest walking segment's first seconds.

  python results/plot_forecast.py ../shared/data/lafan1_g1_walk/walk1_subject2.csv \
    --predictor v1=results/policies/predictor_g1_v1.pt \
    --predictor predictor_g1=src/mjlab_psm/assets/predictor_g1.pt --predictor bundled= \
    --out results/forecast_walk1_subject2.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from style_ceiling import forecast_track

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.features.layout import FeatureLayout
from mjlab_psm.motion import load_clip
from mjlab_psm.motion.kinematics import RobotKinematics
from mjlab_psm.motion.resample import resample
from mjlab_psm.robots import G1
from mjlab_psm.style.predictor_io import load_style_predictor

JOINTS = ("left_shoulder_pitch_joint", "right_shoulder_pitch_joint", "left_elbow_joint")


def _longest_run_start(mask: np.ndarray) -> int:
  """Where the longest run of True in `mask` starts (the longest forecast)."""
  edges = np.flatnonzero(np.diff(np.r_[0, mask.astype(int), 0]))
  starts, ends = edges[::2], edges[1::2]
  return int(starts[np.argmax(ends - starts)])


def main() -> None:
  ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  ap.add_argument("clip", type=Path)
  ap.add_argument(
    "--predictor",
    action="append",
    required=True,
    help="NAME=FILE (FILE empty: the bundled predictor); repeat to compare",
  )
  ap.add_argument("--seconds", type=float, default=8.0)
  ap.add_argument("--out", type=Path, required=True)
  args = ap.parse_args()
  layout, kin = FeatureLayout.from_robot(G1), RobotKinematics(G1)
  clip = resample(load_clip(args.clip), CONTROL_FPS)
  names = list(G1.upper_body_joints)
  cols = [names.index(j) for j in JOINTS]
  tracks, means = {}, {}
  for spec in args.predictor:
    label, _, path = spec.partition("=")
    predictor = load_style_predictor(path, layout, "cpu")
    tracks[label] = forecast_track(clip, predictor, layout, kin)
    means[label] = predictor.target_mean[: len(names)].numpy()
  valid = ~np.isnan(next(iter(tracks.values()))[:, 0])
  if not valid.any():
    raise SystemExit(f"{args.clip}: no walking segment long enough to forecast")
  start = _longest_run_start(valid)
  frames = slice(start, min(start + int(args.seconds * CONTROL_FPS), clip.num_frames))
  t = np.arange(frames.stop - frames.start) / CONTROL_FPS
  upper = clip.joint_pos[:, [G1.joint_names.index(j) for j in names]]
  fig, axes = plt.subplots(len(JOINTS), 1, figsize=(9, 2.4 * len(JOINTS)), sharex=True)
  for ax, col, joint in zip(axes, cols, JOINTS, strict=True):
    ax.plot(t, upper[frames, col], color="black", lw=2, label=f"clip ({clip.name})")
    for i, (label, track) in enumerate(tracks.items()):
      color = f"C{i}"
      ax.plot(t, track[frames, col], color=color, label=f"forecast, {label}")
      ax.axhline(means[label][col], color=color, ls=":", lw=1)
    ax.set_ylabel(f"{joint.removesuffix('_joint')}\n(rad)")
  axes[0].legend(loc="upper right", fontsize=8, ncol=len(tracks) + 1)
  axes[-1].set_xlabel("time from the first forecast (s); dotted: training mean")
  fig.suptitle("Upper-body forecast driven by the clip's own lower body")
  fig.tight_layout()
  args.out.parent.mkdir(parents=True, exist_ok=True)
  fig.savefig(args.out, dpi=110)
  print(f"wrote {args.out}")


if __name__ == "__main__":
  main()
