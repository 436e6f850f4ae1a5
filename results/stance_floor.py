"""How much gait DTW the stance alone costs, on the harness's held-out windows.

Each window's own gait descriptors, with step width and foot yaw replaced by
constants, scored against the window itself (the harness's DTW and sigmas):
everything else is the clip's, so the score is what a policy would get that
walked exactly like the clip but for its stance. The constants: the window's
own means (no oscillation over a stride), the training clips' means over the
harness's windows of the training clips (`step_targets.py`), and a policy's
means from `gait/gait_breakdown.json`.

  python results/stance_floor.py ../shared/data/lafan1_g1_walk [--policy psm_steps_2039]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from nominal_trial import clip_windows, training_clips
from step_targets import STANCE, stance

from mjlab_psm.constants import GAIT_NAMES
from mjlab_psm.eval.dtw import dtw
from mjlab_psm.robots import G1
from mjlab_psm.scripts.eval import HELD_OUT
from mjlab_psm.style.config import PsmStyleCfg

BREAKDOWN = Path(__file__).parent / "gait" / "gait_breakdown.json"


def gaits(clips: Path, names) -> list[np.ndarray]:
  """(T, 8) gait descriptors of each harness window of the clips `names`."""
  n = len(G1.upper_body_joints)
  return [
    np.asarray(s.reference)[:, n:]
    for name in names
    for s in clip_windows(clips, name, None)
  ]


def floor(windows: list[np.ndarray], means: dict[str, float] | None) -> float:
  """Mean gait DTW of the windows against themselves with the stance held at
  `means` (None: each window's own means)."""
  sigma = np.array([PsmStyleCfg().gait_sigma[d] for d in GAIT_NAMES])
  cols = [GAIT_NAMES.index(d) for d in STANCE]
  scores = []
  for g in windows:
    held = g.copy()
    held[:, cols] = g[:, cols].mean(0) if means is None else [means[d] for d in STANCE]
    scores.append(dtw(held, g, sigma))
  return float(np.mean(scores))


def main() -> None:
  ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  ap.add_argument("clips", type=Path)
  ap.add_argument(
    "--policy", default="psm_steps_2039", help="a gait_breakdown.json policy"
  )
  args = ap.parse_args()
  held_out = gaits(args.clips, HELD_OUT)
  training = stance(args.clips, training_clips(args.clips))[:, 1:].mean(0)
  policy = json.loads(BREAKDOWN.read_text())[args.policy]["mean"]
  rows = {
    "the window's own means": None,
    "the training clips' means": dict(zip(STANCE, training, strict=True)),
    f"{args.policy}'s means": {d: policy[d] for d in STANCE},
  }
  print(f"held-out windows: {len(held_out)}\n")
  print("| stance held at | step width (m) | foot yaw L / R (rad) | gait DTW |")
  print("| --- | --- | --- | --- |")
  for label, held in rows.items():
    values = (
      "own | own"
      if held is None
      else (
        f"{held['step_width']:.3f} | {held['left_foot_yaw']:+.3f} / "
        f"{held['right_foot_yaw']:+.3f}"
      )
    )
    print(f"| {label} | {values} | {floor(held_out, held):.3f} |")


if __name__ == "__main__":
  main()
