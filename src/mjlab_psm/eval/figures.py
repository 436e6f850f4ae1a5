"""The report's figures, from the policies' results (`eval.results`).

- style_velocity.png: upper-body and gait DTW per clip scenario (log scale)
  above the velocity RMSE per scenario;
- per_clip.png: the same style and velocity figures and the disturbed fall
  rate per source clip, where a tracking policy (its clip only) meets the
  velocity policies on the same windows;
- disturbances.png: fall rate and T_vel per disturbance type;
- push_envelope.png: survival over push direction x impulse, one panel per
  policy on one colour scale (a tracking policy's pushes land along its clip);
- naturalness.png: the gait-naturalness metrics of each policy beside the
  source clips' on the same windows (`naturalness_sources`; clips in grey),
  one panel per metric in its units.
Bars are means; whiskers one standard deviation (the lower one stops at 0:
every figure here is non-negative), or for rates their Wilson 95 % interval.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import FuncFormatter  # noqa: E402

from mjlab_psm.eval.results import PolicyResult, Stat  # noqa: E402

COLORS = plt.get_cmap("tab10").colors
CLIP_COLORS = ("0.45", "0.7", "0.25", "0.85")
"""Greys of the source-clip bars beside the policies' colours."""


def write_figures(policies: dict[str, PolicyResult], out: Path) -> list[Path]:
  """Write the PNGs into `out`; returns their paths (the envelope only if run)."""
  paths = [_style_velocity(policies, out / "style_velocity.png")]
  if any(p.per_clip for p in policies.values()):
    paths.append(_per_clip(policies, out / "per_clip.png"))
  paths.append(_disturbances(policies, out / "disturbances.png"))
  if all(p.envelope is not None for p in policies.values()):
    paths.append(_envelope(policies, out / "push_envelope.png"))
  if any(p.naturalness is not None for p in policies.values()):
    paths.append(_naturalness(policies, out / "naturalness.png"))
  return paths


def naturalness_sources(
  policies: dict[str, PolicyResult],
) -> dict[str, dict[str, Stat]]:
  """Label -> naturalness figures: every policy's, then the source clips' on
  its windows: "source clips" alone where all policies ran the same windows
  (equal figures), else one "source clips (NAMES)" per set of policies with
  equal figures."""
  mine = {n: e for n, e in policies.items() if e.naturalness is not None}
  out = {n: e.naturalness for n, e in mine.items()}
  groups: list[tuple[dict, list[str]]] = []
  for name, e in mine.items():
    same = next((g for g in groups if g[0] == e.clip_naturalness), None)
    if same is None:
      groups.append((e.clip_naturalness, [name]))
    else:
      same[1].append(name)
  for stats, names in groups:
    label = "source clips" + ("" if len(groups) == 1 else f" ({', '.join(names)})")
    out[label] = stats
  return out


def _bars(
  ax,
  groups: list[str],
  policies: dict,
  get,
  log: bool = False,
  value_fmt: str | None = None,
  colors: Sequence | None = None,
):
  """Grouped bars of get(policy entry, group) -> a `Stat` (a `RateStat`'s whiskers
  span its ci95, others one std) or None ("n/a"). `value_fmt`
  also prints each mean above its bar; `colors`, one per policy, replace the
  default cycle."""
  width = 0.8 / max(len(policies), 1)
  any_positive = False
  for k, (name, entry) in enumerate(policies.items()):
    x = np.arange(len(groups)) + (k - (len(policies) - 1) / 2) * width
    stats = [get(entry, g) or Stat(None, None, 0) for g in groups]
    mean = np.array([np.nan if s.mean is None else s.mean for s in stats])
    std = np.array([0.0 if s.std is None else s.std for s in stats])
    any_positive |= bool(np.any(mean[np.isfinite(mean)] > 0))
    below, above = std.copy(), std.copy()
    for i, s in enumerate(stats):
      if getattr(s, "ci95", None) is not None:
        below[i], above[i] = mean[i] - s.ci95[0], s.ci95[1] - mean[i]
    below = np.minimum(below, (0.95 if log else 1.0) * mean)
    color = colors[k] if colors else COLORS[k % len(COLORS)]
    bars = ax.bar(
      x,
      mean,
      width,
      yerr=np.stack([np.nan_to_num(below), np.maximum(above, 0.0)]),
      capsize=2,
      color=color,
      label=name,
    )
    if value_fmt:
      labels = ["" if np.isnan(m) else value_fmt.format(m) for m in mean]
      ax.bar_label(bars, labels=labels, fontsize=7, padding=2)
    for xi in x[np.isnan(mean)]:
      ax.annotate(
        "n/a",
        (xi, 0),
        xycoords=("data", "axes fraction"),
        xytext=(0, 3),
        textcoords="offset points",
        ha="center",
        fontsize=7,
        color=color,
      )
  ax.set_xticks(np.arange(len(groups)), [g.replace("/", "\n") for g in groups])
  ax.set_xlim(-0.5, len(groups) - 0.5)
  if log and any_positive:  # a log axis needs a positive value (all n/a: none)
    ax.set_yscale("log")
    low, high = ax.get_ylim()
    # Over a decade or more, label only the 2s and 5s between the powers of ten.
    sparse = high / low > 10
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.yaxis.set_minor_formatter(
      FuncFormatter(
        lambda v, _: f"{v:g}" if not sparse or f"{v:.0e}"[0] in "25" else ""
      )
    )
    ax.tick_params(axis="y", which="minor", labelsize=7)
  ax.grid(axis="y", alpha=0.3, which="both")
  ax.set_axisbelow(True)


def _group_stat(groups: dict, group: str, key: str) -> Stat | None:
  """Figure `key` of a breakdown's `group` (None where the policy has none)."""
  entry = groups.get(group)
  return None if entry is None else getattr(entry, key)


def _style_velocity(policies: dict[str, PolicyResult], path: Path) -> Path:
  scenarios = sorted({s for p in policies.values() for s in p.per_scenario})
  clips = [s for s in scenarios if s.startswith("clip/")]
  fig, axes = plt.subplots(3, 1, figsize=(max(6.0, 1.3 * len(scenarios) + 2), 9))
  for ax, key, label in (
    (axes[0], "upper_body_dtw", "upper-body DTW"),
    (axes[1], "gait_dtw", "gait DTW"),
  ):
    _bars(
      ax,
      clips,
      policies,
      lambda e, g, key=key: _group_stat(e.per_scenario, g, key),
      log=True,
    )
    ax.set_ylabel(f"{label}\n(sigma-normalised, log)")
    if not clips:
      ax.text(
        0.5, 0.5, "no clip schedules", ha="center", va="center", transform=ax.transAxes
      )
  _bars(
    axes[2],
    scenarios,
    policies,
    lambda e, g: _group_stat(e.per_scenario, g, "velocity_rmse"),
  )
  axes[2].set_ylabel("velocity RMSE (m/s)")
  axes[0].set_title(
    "Style (clip schedules only) and velocity tracking, nominal rollouts"
  )
  axes[0].legend(loc="upper right", fontsize=8)
  fig.tight_layout()
  fig.savefig(path, dpi=120)
  plt.close(fig)
  return path


def _per_clip(policies: dict[str, PolicyResult], path: Path) -> Path:
  clips = sorted({c for p in policies.values() for c in p.per_clip})
  panels = (
    ("upper_body_dtw", "upper-body DTW (log)", True),
    ("gait_dtw", "gait DTW (log)", True),
    ("velocity_rmse", "velocity RMSE (m/s)", False),
    ("fall_rate", "disturbed falls (%, 95 % interval)", False),
  )
  width = max(3.2, 0.9 * len(clips) + 1.6)
  fig, axes = plt.subplots(1, len(panels), figsize=(width * len(panels), 3.6))
  for ax, (key, label, log) in zip(axes, panels, strict=True):
    _bars(
      ax,
      clips,
      policies,
      lambda e, g, key=key: _group_stat(e.per_clip, g, key),
      log=log,
      value_fmt="{:.2g}" if key == "fall_rate" else None,  # a 0 reads as 0
    )
    ax.set_title(label, fontsize=9)
    if key == "fall_rate":
      _scale_rates(ax)
  handles, labels = axes[0].get_legend_handles_labels()
  fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8)
  fig.suptitle("Per source clip: nominal rollouts (falls: disturbed)", fontsize=10)
  fig.tight_layout(rect=(0, 0.08, 1, 1))
  fig.savefig(path, dpi=120)
  plt.close(fig)
  return path


def _disturbances(policies: dict[str, PolicyResult], path: Path) -> Path:
  kinds = list(dict.fromkeys(k for p in policies.values() for k in p.per_disturbance))
  groups = ["all"] + kinds

  def entry(e: PolicyResult, g: str):
    """The policy's (`PolicyResult`) or one kind's (`DisturbanceResult`) falls
    and recovery."""
    return e if g == "all" else e.per_disturbance.get(g)

  fig, axes = plt.subplots(2, 1, figsize=(max(6.0, 1.4 * len(groups) + 2), 7.0))
  _bars(
    axes[0],
    groups,
    policies,
    lambda e, g: getattr(entry(e, g), "fall_rate", None),
    value_fmt="{:.2g}",
  )
  axes[0].set_ylabel("fall rate (%)")
  _scale_rates(axes[0])
  _bars(
    axes[1],
    groups,
    policies,
    lambda e, g: None if entry(e, g) is None else entry(e, g).recovery.t_vel,
  )
  axes[1].set_ylabel("T_vel (s), recovered events")
  axes[1].set_ylim(0, 1.3 * _whisker_top(axes[1]))  # room for the labels
  width = 0.8 / max(len(policies), 1)
  for k, e in enumerate(policies.values()):
    for i, g in enumerate(groups):
      d = entry(e, g)
      if d and d.recovery.disturbances:
        axes[1].annotate(
          f"{d.recovery.recovered}/{d.recovery.disturbances}",
          (i + (k - (len(policies) - 1) / 2) * width, 1),
          xycoords=("data", "axes fraction"),
          xytext=(0, -3),
          textcoords="offset points",
          ha="center",
          va="top",
          rotation=90,
          fontsize=6,
        )
  axes[0].legend(loc="upper right", fontsize=8)
  axes[0].set_title(
    "Falls ('all': share of disturbed rollouts; whiskers: Wilson 95 % interval)"
  )
  axes[1].set_title("Recovery time (labels: recovered / events)")
  fig.tight_layout()
  fig.savefig(path, dpi=120)
  plt.close(fig)
  return path


def _scale_rates(ax) -> None:
  """Fall rates of a few per cent are the result: scale the axis to them (and
  their labels, printed above the whiskers), not to 100 %."""
  ax.set_ylim(0, min(105.0, max(10.0, 1.25 * _whisker_top(ax))))


def _whisker_top(ax) -> float:
  """The highest bar top or upper whisker on `ax` (1 where nothing is drawn)."""
  tops = [b.get_height() for b in ax.patches]
  tops += [y for line in ax.lines for y in np.atleast_1d(line.get_ydata())]
  tops = [float(t) for t in tops if np.isfinite(t)]
  return max(tops, default=0.0) or 1.0


def _envelope(policies: dict[str, PolicyResult], path: Path) -> Path:
  n = len(policies)
  fig, axes = plt.subplots(
    1, n, figsize=(3.6 * n + 1.4, 3.8), squeeze=False, layout="constrained"
  )
  image = None
  for k, (ax, (name, entry)) in enumerate(zip(axes[0], policies.items(), strict=True)):
    env = entry.envelope
    grid = np.asarray(env.survival, dtype=np.float64).T  # None (no trial): NaN
    image = ax.imshow(
      grid, origin="lower", cmap="RdYlGn", vmin=0, vmax=100, aspect="auto"
    )
    ax.set_xticks(
      range(len(env.directions_deg)), [f"{d:g}" for d in env.directions_deg]
    )
    ax.set_yticks(range(len(env.impulses_ns)), [f"{j:g}" for j in env.impulses_ns])
    ax.set_xlabel("direction (deg; 0 fwd, 90 left)")
    if k == 0:
      ax.set_ylabel("impulse (N s)")
    ax.set_title(name)
    for (j, i), v in np.ndenumerate(grid):
      color = "white" if v < 20 or v > 80 else "black"
      ax.text(i, j, f"{v:.0f}", ha="center", va="center", fontsize=9, color=color)
  fig.colorbar(image, ax=axes[0].tolist(), label="survival (%)")
  fig.suptitle("Push envelope while walking forward (tracking: along the clip)")
  fig.savefig(path, dpi=120)
  plt.close(fig)
  return path


NATURALNESS_PANELS = (
  ("step frequency (Hz per foot)", {"": "step_frequency"}),
  ("step length at touchdown (m)", {"": "step_length"}),
  ("double support (fraction)", {"": "double_support"}),
  (
    "shoulder-pitch swing (rad, p95 - p5)",
    {"left": "shoulder_swing_left", "right": "shoulder_swing_right"},
  ),
  (
    "shoulder to opposite hip phase (deg)",
    {"left": "arm_leg_phase_left", "right": "arm_leg_phase_right"},
  ),
)
"""(title, {x label: metric}) of naturalness.png's panels, every `NATURALNESS`."""


def _naturalness(policies: dict[str, PolicyResult], path: Path) -> Path:
  sources = naturalness_sources(policies)
  names = list(policies)
  clips = [s for s in sources if s not in policies]
  colors = [
    COLORS[names.index(s) % len(COLORS)]
    if s in policies
    else CLIP_COLORS[clips.index(s) % len(CLIP_COLORS)]
    for s in sources
  ]
  widths = [1.2 * len(metrics) + 1.6 for _, metrics in NATURALNESS_PANELS]
  fig, axes = plt.subplots(
    1,
    len(NATURALNESS_PANELS),
    figsize=(sum(widths) + 0.4 * len(sources), 3.8),
    gridspec_kw={"width_ratios": widths},
  )
  for ax, (title, metrics) in zip(axes, NATURALNESS_PANELS, strict=True):
    _bars(
      ax,
      list(metrics),
      sources,
      lambda e, g, metrics=metrics: e.get(metrics[g]),
      value_fmt="{:.3g}",
      colors=colors,
    )
    ax.set_title(title, fontsize=9)
    if "phase" in title:
      ax.set_ylim(0, 200)
      ax.set_yticks([0, 45, 90, 135, 180])
  handles, labels = axes[0].get_legend_handles_labels()
  fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8)
  fig.suptitle(
    "Gait naturalness, nominal clip windows: policies beside the source clips "
    "(phase 0: arm in phase with the opposite leg)",
    fontsize=10,
  )
  fig.tight_layout(rect=(0, 0.1, 1, 1))
  fig.savefig(path, dpi=120)
  plt.close(fig)
  return path
