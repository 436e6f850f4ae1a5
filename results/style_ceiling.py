"""What upper-body DTW PSM could reach with its predictor, on the evaluation clips.

PSM rewards the policy for matching the forecast, not the clip, so its
upper-body DTW to the clip cannot beat the forecast's own. This scores, on the
harness's clip windows (`eval.schedules.clip_schedules`, same DTW and sigmas),
upper bodies that need no simulation:
- `default pose`: the arms held at the robot's default (a policy ignoring style),
- `training mean`: the predictor's training-set mean pose (its constant part),
- `forecast`: the predictor's step-0 forecast driven by the clip's own lower
  body and twist (a PSM policy that matched its target exactly), the training
  mean where fewer than 25 frames of history exist in the walking segment;
- `mean + true swing`: the training mean plus the clip's own upper body minus
  its centred 1 s moving average (the window's), the best any predictor can do
  that knows the gait-locked swing but not the subject's posture.

  python results/style_ceiling.py ../shared/data/lafan1_g1_walk [--predictor FILE]
    [--clip-names walk1_subject2 walk3_subject2]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch
from mjlab.utils.string import resolve_expr

from mjlab_psm.constants import CONTROL_FPS, HISTORY_LEN
from mjlab_psm.eval.dtw import dtw
from mjlab_psm.eval.metrics import StyleSigmas
from mjlab_psm.eval.schedules import clip_schedules
from mjlab_psm.features.dataset import slow_upper_body
from mjlab_psm.features.gait import ContactRule
from mjlab_psm.features.layout import FeatureLayout
from mjlab_psm.features.offline import clip_features, windows
from mjlab_psm.motion import WalkingFilterCfg, load_clips
from mjlab_psm.motion.kinematics import RobotKinematics, load_factory
from mjlab_psm.motion.resample import resample
from mjlab_psm.motion.walking import located_walking_segments
from mjlab_psm.robots import G1
from mjlab_psm.scripts.eval import HELD_OUT
from mjlab_psm.style.predictor_io import load_style_predictor


def segment_forecasts(clip, predictor, layout, kin):
  """Per walking segment of `clip` (50 Hz): (first forecast frame, (N, 25)
  step-0 forecasts, (N, 25) next-step targets), windows as in training."""
  for start, seg in located_walking_segments(clip, WalkingFilterCfg(), G1):
    feats = clip_features(seg, kin.forward(seg), layout, ContactRule())
    history, command, target = windows(feats, horizon=1)
    with torch.no_grad():
      forecast = predictor(history, command)[:, 0].numpy()
    # History ending at frame t forecasts frame t + 1.
    yield start + HISTORY_LEN, forecast, target[:, 0].numpy()


def forecast_track(clip, predictor, layout, kin) -> np.ndarray:
  """(T, 17) step-0 forecast of the upper body at every frame of `clip`, NaN
  outside walking segments and where the segment has < 25 frames of history."""
  n_up = len(G1.upper_body_joints)
  out = np.full((clip.num_frames, n_up), np.nan)
  for first, forecast, _ in segment_forecasts(clip, predictor, layout, kin):
    out[first : first + len(forecast)] = forecast[:, :n_up]
  return out


def named_clips(directory: Path, names) -> list:
  """The clips of `directory` (any format `load_clips` reads) named `names`,
  in that order, at 50 Hz."""
  found = {c.name: c for c in load_clips(directory)}
  return [resample(found[name], CONTROL_FPS) for name in names]


def default_pose(joints: tuple[str, ...]) -> np.ndarray:
  """The joints' angles in the robot's initial state, resolved as mjlab does."""
  patterns = load_factory(G1.entity_cfg_factory)().init_state.joint_pos
  return np.array(resolve_expr(patterns, joints, 0.0))


def main() -> None:
  ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  ap.add_argument("clips", type=Path)
  ap.add_argument("--predictor", default="")
  ap.add_argument("--clip-names", nargs="+", default=list(HELD_OUT))
  args = ap.parse_args()
  layout, kin = FeatureLayout.from_robot(G1), RobotKinematics(G1)
  predictor = load_style_predictor(args.predictor, layout, "cpu")
  n_up = len(G1.upper_body_joints)
  mean = predictor.target_mean[:n_up].numpy().astype(np.float64)
  default = default_pose(G1.upper_body_joints)
  sigma = StyleSigmas.from_style().upper
  clips = named_clips(args.clips, args.clip_names)
  tracks = {c.name: forecast_track(c, predictor, layout, kin) for c in clips}
  names = ("default pose", "training mean", "forecast", "mean + true swing")
  scores: dict[str, list[float]] = {name: [] for name in names}
  for s in clip_schedules(clips):
    ref = s.reference[:, :n_up]
    fc = tracks[s.clip][s.start_frame : s.start_frame + len(ref)]
    fc = np.where(np.isnan(fc), mean, fc)
    scores["default pose"].append(dtw(np.broadcast_to(default, ref.shape), ref, sigma))
    scores["training mean"].append(dtw(np.broadcast_to(mean, ref.shape), ref, sigma))
    scores["forecast"].append(dtw(fc, ref, sigma))
    slow = slow_upper_body(torch.from_numpy(ref), n_up, 1.0).numpy()
    scores["mean + true swing"].append(dtw(mean + ref - slow, ref, sigma))
  print(
    f"upper-body DTW to the clip, {len(scores['forecast'])} windows of {args.clip_names}"
  )
  for name, v in scores.items():
    print(f"  {name:<18} {np.mean(v):.3f} +- {np.std(v):.3f}")


if __name__ == "__main__":
  main()
