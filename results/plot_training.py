"""Training curves of the results/ runs from their TensorBoard logs.

  python results/plot_training.py OUT_DIR RUN=SOURCE [RUN=SOURCE ...]

A SOURCE is a folder of TensorBoard event files, searched recursively, or a
training_curves.csv written by this script before, for runs whose event
files are not at hand: CSV#NAME takes its rows of run NAME (default: RUN).
SOURCE,SOURCE,... joins a run kept in several places (a CSV's rows, then a
continuation's event files). Chunks of one run (resumed from each
other) are joined by iteration, a later chunk winning where they overlap.
Writes OUT_DIR/training_curves.csv (every point) and
OUT_DIR/training_curves.png (dotted: where a resumed chunk starts). A resumed
chunk starts from fresh resets, so for its first BIASED_ITERS iterations the
episode statistics average only episodes cut short (no full 20 s episode has
ended yet); the plot draws those iterations faintly instead of as a crash.
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from tensorboard.backend.event_processing.event_accumulator import (  # noqa: E402
  EventAccumulator,
)

TAGS = {
  "Train/mean_episode_length": "episode length (steps)",
  "Train/mean_reward": "mean episode return",
  "Metrics/psm/upper_body_rmse": "upper-body RMSE to the forecast (rad)",
  "Curriculum/style/lambda_upper": "style weight lambda_up",
  "Episode_Reward/style_stride": "stride reward (per episode)",
  "Episode_Reward/style_step_period": "step-period reward (per episode)",
}
EPISODE_TAGS = (
  "Train/mean_episode_length",
  "Train/mean_reward",
  "Episode_Reward/style_stride",
  "Episode_Reward/style_step_period",
)
BIASED_ITERS = 42
"""A 1000-step episode takes 1000 / 24 PPO iterations to end."""


def read_run(folder: Path) -> tuple[dict[str, dict[int, float]], list[int]]:
  """Series by tag, and the iterations at which resumed chunks start."""
  series: dict[str, dict[int, float]] = {tag: {} for tag in TAGS}
  starts: list[int] = []
  # events.out.tfevents.<unix start time>.<host>...: chronological order.
  files = sorted(
    folder.rglob("events.out.tfevents.*"), key=lambda p: int(p.name.split(".")[3])
  )
  for i, events in enumerate(files):
    acc = EventAccumulator(str(events), size_guidance={"scalars": 0})
    acc.Reload()
    for tag in TAGS:
      if tag in acc.Tags()["scalars"]:
        # A resumed chunk's first iteration averages only the episodes cut
        # short by its fresh reset: skip it (its next ~40 iterations still
        # under-count episode length; the plot marks where chunks start).
        points = acc.Scalars(tag)
        if i and points and tag == "Train/mean_episode_length":
          starts.append(points[0].step)
        series[tag].update({e.step: e.value for e in points[1 if i else 0 :]})
  return series, starts


def read_csv(path: Path, run: str) -> tuple[dict[str, dict[int, float]], list[int]]:
  """A run's series from an earlier training_curves.csv. Its chunk starts are
  where the episode length drops below half the previous iteration's: only a
  fresh reset of every env does that."""
  series: dict[str, dict[int, float]] = {tag: {} for tag in TAGS}
  with open(path, newline="") as f:
    for row in csv.DictReader(f):
      if row["run"] == run and row["tag"] in series:
        series[row["tag"]][int(row["iteration"])] = float(row["value"])
  if not any(series.values()):
    sys.exit(f"error: {path} has no rows of run {run!r}")
  length = sorted(series[EPISODE_TAGS[0]].items())
  pairs = zip(length, length[1:], strict=False)
  starts = [i for (_, a), (i, b) in pairs if a > 100 and b < a / 2]
  return series, starts


def read_source(
  name: str, source: str
) -> tuple[dict[str, dict[int, float]], list[int]]:
  path, _, run = source.partition("#")
  if path.endswith(".csv"):
    return read_csv(Path(path), run or name)
  return read_run(Path(path))


def read_sources(
  name: str, sources: str
) -> tuple[dict[str, dict[int, float]], list[int]]:
  """The run's series from each comma-separated source in turn, a later one
  winning where they overlap; each later source starts a chunk."""
  series: dict[str, dict[int, float]] = {tag: {} for tag in TAGS}
  starts: list[int] = []
  for i, source in enumerate(sources.split(",")):
    part, part_starts = read_source(name, source)
    length = part[EPISODE_TAGS[0]]
    if i and length:
      starts.append(min(length))
    starts += part_starts
    for tag, points in part.items():
      series[tag].update(points)
  return series, sorted(set(starts))


def main(out: Path, runs: dict[str, str]) -> None:
  data = {name: read_sources(name, src) for name, src in runs.items()}
  out.mkdir(parents=True, exist_ok=True)
  with open(out / "training_curves.csv", "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["run", "tag", "iteration", "value"])
    for name, (series, _) in data.items():
      for tag, points in series.items():
        for it in sorted(points):
          w.writerow([name, tag, it, f"{points[it]:.6g}"])
  fig, axes = plt.subplots(2, len(TAGS) // 2, figsize=(4.2 * len(TAGS) // 2, 6.6))
  for ax, (tag, label) in zip(axes.flat, TAGS.items(), strict=True):
    for k, (name, (series, starts)) in enumerate(data.items()):
      colour, style = f"C{k % 10}", "-" if k < 10 else "--"  # 10 colours
      points = series[tag]
      its = sorted(points)
      values = [points[i] for i in its]
      biased = [
        tag in EPISODE_TAGS and any(0 <= i - s < BIASED_ITERS for s in starts)
        for i in its
      ]
      if any(biased):
        ax.plot(its, values, lw=0.6, color=colour, ls=style, alpha=0.25)
      clean = [float("nan") if b else v for v, b in zip(values, biased, strict=True)]
      ax.plot(its, clean, label=name, lw=1.2, color=colour, ls=style)
      for it in starts if points else ():
        ax.axvline(it, color=colour, ls=":", lw=0.8)
    ax.set_xlabel("PPO iteration")
    ax.set_title(label, fontsize=9)
    ax.grid(alpha=0.3)
  fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="center right", fontsize=8)
  fig.tight_layout(rect=(0, 0, 0.9, 1))
  fig.savefig(out / "training_curves.png", dpi=130)
  print(f"wrote {out / 'training_curves.csv'}, {out / 'training_curves.png'}")


if __name__ == "__main__":
  if len(sys.argv) < 3:
    sys.exit(__doc__)
  runs = dict(arg.split("=", 1) for arg in sys.argv[2:])
  main(Path(sys.argv[1]), runs)
