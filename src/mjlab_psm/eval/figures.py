"""The report's figures, from metrics.json's per-policy entries.

- style_velocity.png: upper-body and gait DTW per clip scenario (log scale)
  above the velocity RMSE per scenario;
- disturbances.png: fall rate and T_vel per disturbance type;
- push_envelope.png: survival over push direction x impulse, one panel per
  policy on one colour scale.
Bars are means, whiskers one standard deviation.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

COLORS = plt.get_cmap("tab10").colors


def write_figures(policies: dict[str, dict], out: Path) -> list[Path]:
  """Write the PNGs into `out`; returns their paths (the envelope only if run)."""
  paths = [_style_velocity(policies, out / "style_velocity.png")]
  paths.append(_disturbances(policies, out / "disturbances.png"))
  if all(p["envelope"] is not None for p in policies.values()):
    paths.append(_envelope(policies, out / "push_envelope.png"))
  return paths


def _bars(ax, groups: list[str], policies: dict[str, dict], get, log: bool = False):
  """Grouped bars of get(policy entry, group) -> {"mean", "std"} (or None)."""
  width = 0.8 / max(len(policies), 1)
  x = np.arange(len(groups))
  for k, (name, entry) in enumerate(policies.items()):
    stats = [get(entry, g) or {} for g in groups]
    mean = np.array([np.nan if s.get("mean") is None else s["mean"] for s in stats])
    std = np.array([0.0 if s.get("std") is None else s["std"] for s in stats])
    lower = np.minimum(std, 0.95 * mean) if log else std
    ax.bar(
      x + (k - (len(policies) - 1) / 2) * width,
      mean,
      width,
      yerr=np.stack([np.nan_to_num(lower), std]),
      capsize=2,
      color=COLORS[k % len(COLORS)],
      label=name,
    )
  ax.set_xticks(x, [g.replace("/", "\n") for g in groups])
  if log:
    ax.set_yscale("log")
  ax.grid(axis="y", alpha=0.3, which="both")
  ax.set_axisbelow(True)


def _style_velocity(policies: dict[str, dict], path: Path) -> Path:
  scenarios = sorted({s for p in policies.values() for s in p["per_scenario"]})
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
      lambda e, g, key=key: e["per_scenario"].get(g, {}).get(key),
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
    lambda e, g: e["per_scenario"].get(g, {}).get("velocity_rmse"),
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


def _disturbances(policies: dict[str, dict], path: Path) -> Path:
  kinds = list(
    dict.fromkeys(k for p in policies.values() for k in p["per_disturbance"])
  )
  fig, axes = plt.subplots(1, 2, figsize=(max(8.0, 2.4 * len(kinds) + 2), 4.2))
  _bars(
    axes[0],
    kinds,
    policies,
    lambda e, g: e["per_disturbance"].get(g, {}).get("fall_rate"),
  )
  axes[0].set_ylabel("fall rate (%)")
  axes[0].set_ylim(0, 105)
  _bars(
    axes[1], kinds, policies, lambda e, g: e["per_disturbance"].get(g, {}).get("t_vel")
  )
  axes[1].set_ylabel("T_vel (s), recovered only")
  width = 0.8 / max(len(policies), 1)
  for k, entry in enumerate(policies.values()):
    for i, g in enumerate(kinds):
      d = entry["per_disturbance"].get(g)
      if d:
        x = i + (k - (len(policies) - 1) / 2) * width
        axes[1].annotate(
          f"{d['recovered']}/{d['disturbances']}",
          (x, 0),
          xytext=(0, 2),
          textcoords="offset points",
          ha="center",
          fontsize=7,
        )
  axes[0].legend(loc="upper right", fontsize=8)
  axes[0].set_title("Falls per disturbance")
  axes[1].set_title("Recovery time (labels: recovered / events)")
  fig.tight_layout()
  fig.savefig(path, dpi=120)
  plt.close(fig)
  return path


def _envelope(policies: dict[str, dict], path: Path) -> Path:
  n = len(policies)
  fig, axes = plt.subplots(1, n, figsize=(3.8 * n + 1.2, 3.6), squeeze=False)
  image = None
  for ax, (name, entry) in zip(axes[0], policies.items(), strict=True):
    env = entry["envelope"]
    grid = np.asarray(env["survival"]).T
    image = ax.imshow(
      grid, origin="lower", cmap="RdYlGn", vmin=0, vmax=100, aspect="auto"
    )
    ax.set_xticks(
      range(len(env["directions_deg"])), [f"{d:g}" for d in env["directions_deg"]]
    )
    ax.set_yticks(
      range(len(env["impulses_ns"])), [f"{j:g}" for j in env["impulses_ns"]]
    )
    ax.set_xlabel("push direction (deg, 0 = forward, 90 = left)")
    ax.set_ylabel("impulse (N s)")
    ax.set_title(name)
    for (j, i), v in np.ndenumerate(grid):
      ax.text(i, j, f"{v:.0f}", ha="center", va="center", fontsize=8)
  fig.colorbar(image, ax=axes[0].tolist(), label="survival (%)")
  fig.suptitle("Push envelope while walking forward", x=0.45)
  fig.savefig(path, dpi=120, bbox_inches="tight")
  plt.close(fig)
  return path
