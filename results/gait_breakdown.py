"""Which gait descriptors keep a policy's gait DTW from the clips'.

  python results/gait_breakdown.py OUT_DIR NAME=TASK:PATH [NAME=TASK:PATH ...]
    [--clips ../shared/data/lafan1_g1_walk]

Runs the harness's nominal clip windows of the held-out clips (one replica,
`mjlab_psm.eval`'s schedules, seed 0) and splits every trajectory's gait DTW
(`mjlab_psm.eval.dtw`: the mean sigma-scaled squared error along the best
8-channel alignment) into its descriptors' shares along that same alignment:
the shares add up to the gait DTW. Also gives each descriptor's own 1-D DTW,
its mean over the window and the gait naturalness (`mjlab_psm.eval.naturalness`),
policy beside clip; so it also follows a run's checkpoints on one cheap
protocol. Writes OUT_DIR/gait_breakdown.json (the policies of an earlier
run there kept, a policy of the same name replaced) and
OUT_DIR/gait_breakdown.png (stacked shares per policy).
"""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib
import numpy as np
from dtaidistance import dtw_ndim

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from nominal_trial import (  # noqa: E402
  earlier_results,
  nominal_rollouts,
  policies_args,
  warmup_steps,
)

from mjlab_psm.constants import GAIT_NAMES  # noqa: E402
from mjlab_psm.eval.dtw import dtw, scale_channels  # noqa: E402
from mjlab_psm.eval.metrics import StyleSigmas, target_features  # noqa: E402
from mjlab_psm.eval.naturalness import NATURALNESS, naturalness  # noqa: E402
from mjlab_psm.eval.policies import PolicySpec  # noqa: E402


def shares(a: np.ndarray, b: np.ndarray, sigma: np.ndarray) -> np.ndarray:
  """(C,) each channel's part of DTW(a, b) along the joint best path."""
  sa, sb = scale_channels(a, sigma), scale_channels(b, sigma)
  path, _ = dtw_ndim.warping_path(sa, sb, include_distance=True)
  i, j = np.array(path).T
  return np.square(sa[i] - sb[j]).sum(0) / max(len(a), len(b))


def rollout(spec: PolicySpec, clips: Path) -> list[dict]:
  """Per nominal clip trajectory that did not fall: shares, 1-D DTWs, means."""
  _, trials, r = nominal_rollouts(spec, clips)
  sigma = StyleSigmas.from_style().gait
  features = target_features(r)
  contact = r.contact()
  warm = warmup_steps()
  rows = []
  for n, t in enumerate(trials):
    if r.fell[n]:
      continue
    frames = slice(warm, int(r.length[n]))
    mine = features[n, frames, -len(GAIT_NAMES) :]
    clip = t.reference[:, -len(GAIT_NAMES) :]
    natural = naturalness(
      r.joint_pos[n, frames], contact[n, frames], features[n, frames]
    )
    clip_natural = naturalness(t.reference_joint_pos, t.reference_contact, t.reference)
    rows.append(
      {
        "window": t.name,
        "gait_dtw": dtw(mine, clip, sigma),
        "share": shares(mine, clip, sigma).tolist(),
        "own_dtw": [dtw(mine[:, [c]], clip[:, [c]], sigma[[c]]) for c in range(8)],
        "mean": mine.mean(0).tolist(),
        "clip_mean": clip.mean(0).tolist(),
        "naturalness": [natural[k] for k in NATURALNESS],
        "clip_naturalness": [clip_natural[k] for k in NATURALNESS],
      }
    )
  return rows


def summary(rows: list[dict]) -> dict:
  def avg(key: str) -> list[float]:
    return np.nanmean(np.array([r[key] for r in rows], dtype=float), axis=0).tolist()

  return {
    "trajectories": len(rows),
    "gait_dtw": float(np.mean([r["gait_dtw"] for r in rows])),
    **{
      k: dict(zip(GAIT_NAMES, avg(k), strict=True))
      for k in ("share", "own_dtw", "mean", "clip_mean")
    },
    **{
      k: dict(zip(NATURALNESS, avg(k), strict=True))
      for k in ("naturalness", "clip_naturalness")
    },
  }


def plot(out: Path, result: dict) -> None:
  names = list(result)
  fig, ax = plt.subplots(figsize=(2.4 + 0.75 * len(names), 4.6))
  bottom = np.zeros(len(names))
  colours = plt.get_cmap("tab10").colors
  for c, g in enumerate(GAIT_NAMES):
    part = np.array([result[n]["share"][g] for n in names])
    ax.bar(names, part, bottom=bottom, label=g, color=colours[c])
    bottom += part
  if "vanilla" in result:
    goal = result["vanilla"]["gait_dtw"] / 3
    ax.axhline(goal, color="k", ls="--", lw=1, label="1/3 of vanilla's")
  ax.tick_params(axis="x", labelrotation=35)
  ax.set_ylabel("gait DTW, split by descriptor")
  ax.set_title("Held-out clip windows: where the gait DTW comes from")
  ax.legend(fontsize=7, loc="upper right")
  fig.tight_layout()
  fig.savefig(out / "gait_breakdown.png", dpi=110)


def main() -> None:
  args, specs = policies_args(__doc__)
  saved = args.out / "gait_breakdown.json"
  result = earlier_results(saved)
  for spec in specs:
    rows = rollout(spec, args.clips)
    if not rows:
      raise SystemExit(f"{spec.name} fell in every window: no gait to break down")
    result[spec.name] = summary(rows)
  args.out.mkdir(parents=True, exist_ok=True)
  saved.write_text(json.dumps(result, indent=1))
  plot(args.out, result)
  for spec in specs:
    s = result[spec.name]
    top = sorted(s["share"].items(), key=lambda kv: -kv[1])
    print(
      spec.name,
      f"gait DTW {s['gait_dtw']:.3f}:",
      ", ".join(f"{k} {v:.3f}" for k, v in top),
    )


if __name__ == "__main__":
  main()
