"""Fit `HumanSwing`: the clips' shoulder swing (1 s std of the shoulder pitch)
as a line in commanded speed.

Every frame of the training clips' walking segments (the held-out subject
left out) a full second into its segment gives the std of each shoulder's
pitch over the trailing second (the window `style_arm_swing` takes online)
and the commanded planar speed (`command_twist`, the command the predictor is
trained on). The two sides' mean (the target is mirror-symmetric), its median
per 0.1 m/s, is fitted by a line over 0.2-1.2 m/s; the held-out clips are
printed beside the fit, and `--plot` draws both with the fit and the
defaults of `HumanSwing`.

  python results/arm_swing_targets.py ../shared/data/lafan1_g1_walk \
    --plot results/predictor_sources/arm_swing_targets.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.features.offline import command_twist
from mjlab_psm.motion import load_clips
from mjlab_psm.motion.resample import resample
from mjlab_psm.motion.walking import WalkingFilterCfg, walking_segments
from mjlab_psm.robots import G1
from mjlab_psm.scripts.eval import HELD_OUT
from mjlab_psm.style.rewards import HumanSwing


def swings(clips, window_s: float = HumanSwing().window_s) -> np.ndarray:
  """(F, 3) commanded speed, left and right shoulder-pitch std over the
  trailing window, per frame a full window into its segment."""
  joints = [G1.joint_names.index(n) for n in HumanSwing().joints]
  w, rows = round(window_s * CONTROL_FPS), []
  for clip in clips:
    for seg in walking_segments(resample(clip, CONTROL_FPS), WalkingFilterCfg(), G1):
      if seg.num_frames < w:
        continue
      q = torch.as_tensor(np.asarray(seg.joint_pos)[:, joints])
      std = q.unfold(0, w, 1).std(-1)  # (T - w + 1, 2)
      speed = torch.linalg.norm(command_twist(seg)[w - 1 :, :2], dim=-1)
      rows.append(torch.cat([speed[:, None], std], -1))
  return torch.cat(rows).numpy()


def binned(f: np.ndarray, width: float = 0.1, least: int = 50) -> np.ndarray:
  """(B, 2) bin centre and median of the two sides' mean std per speed bin."""
  both, out = f[:, 1:].mean(1), []
  for lo in np.arange(0.0, f[:, 0].max(), width):
    m = (f[:, 0] >= lo) & (f[:, 0] < lo + width)
    if m.sum() >= least:
      out.append((lo + width / 2, np.median(both[m])))
  return np.array(out)


def main() -> None:
  ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  ap.add_argument("clips", type=Path)
  ap.add_argument("--plot", type=Path, default=None)
  args = ap.parse_args()
  frames = swings(load_clips(args.clips, exclude=HELD_OUT))
  train = binned(frames)
  lo, hi = HumanSwing().speed_range
  fit = train[(train[:, 0] > lo) & (train[:, 0] < hi)]
  line = np.polyfit(fit[:, 0], fit[:, 1], 1)
  print("| speed (m/s) | training: shoulder-pitch std, mean of sides (rad) |")
  print("| --- | --- |")
  for v, s in train:
    print(f"| {v:.2f} | {s:.3f} |")
  print(f"\namplitude = {line[1]:.3f} + {line[0]:.3f} v")
  print(f"defaults: {HumanSwing()}")
  swing, held_out = HumanSwing(), {}
  for name in HELD_OUT:
    f = swings(load_clips(args.clips, names=(name,)))
    held_out[name] = binned(f)
    f = f[f[:, 0] > lo]
    target = swing.target(torch.as_tensor(f[:, 0]))
    print(
      f"{name}: {len(f)} frames at {np.median(f[:, 0]):.2f} m/s; std left "
      f"{np.median(f[:, 1]):.3f}, right {np.median(f[:, 2]):.3f} (target "
      f"{target.median():.3f})"
    )
  if args.plot is not None:
    plot(args.plot, train, held_out, swing)


def plot(out: Path, train: np.ndarray, held_out: dict, swing: HumanSwing) -> None:
  """Bin medians of the training and held-out clips beside `swing`'s line."""
  import matplotlib

  matplotlib.use("Agg")
  import matplotlib.pyplot as plt

  fig, ax = plt.subplots(figsize=(6, 3.6))
  ax.plot(train[:, 0], train[:, 1], "o", color="0.3", label="training subjects")
  for (name, b), marker in zip(held_out.items(), "s^", strict=False):
    ax.plot(b[:, 0], b[:, 1], marker, label=f"{name} (held out)")
  v = np.linspace(swing.speed_range[0], train[-1, 0], 80)  # flat past the range
  ax.plot(v, swing.target(torch.as_tensor(v)).numpy(), "k-", label="HumanSwing target")
  ax.set_xlabel("commanded planar speed (m/s)")
  ax.set_ylabel("shoulder-pitch std over 1 s (rad)")
  ax.set_title("the clips' arm swing by speed (median per 0.1 m/s)", fontsize=10)
  ax.grid(alpha=0.3)
  ax.legend(fontsize=8)
  fig.tight_layout()
  fig.savefig(out, dpi=120)
  plt.close(fig)
  print(f"wrote {out}")


if __name__ == "__main__":
  main()
