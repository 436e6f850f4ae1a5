"""Whether a policy's yaw-rate error is steering or the gait's own sway.

  python results/yaw_tracking.py OUT_DIR NAME=TASK:PATH [NAME=TASK:PATH ...]
    [--clips ../shared/data/lafan1_g1_walk]

The harness's yaw-rate RMSE compares the root's instantaneous yaw rate with the
command, and a human pelvis turns back and forth with every step. On the
harness's nominal held-out clip windows (one replica, seed 0) this splits each
trajectory's yaw-rate error into its part over a gait cycle (the measured rate
smoothed as the clips' commands are, `eval.metrics.steering_rate`, minus the
command: steering) and the sway about it (measured minus smoothed), and gives
the heading error that the steering part leaves after the window, per window
kind and over all. The clips' own roots beside them give the human's sway: the
clip against its unclamped command (the task's limits clamp the command that
the policy follows, to 0.7 rad/s, and the held-out clips turn at up to 3.4),
so only its sway compares with a policy's.

It also prices steering in each yaw kernel, at the task's weight and std of
mjlab's `track_angular_velocity` (its yaw part): the kernel's rate per second
on the trajectory as it is, and with its steering made perfect and its sway
kept (the rate's smoothed part replaced by the command), for the
instantaneous rate (`track_angular_velocity`) and for the rate's mean over
the trailing window of `track_turn_rate` (from the reset on, as the term
keeps it). What perfect steering gains in each is what PPO can find by
turning as commanded. Writes
OUT_DIR/yaw_tracking.json (policies of an earlier run there kept, one of the
same name replaced) and OUT_DIR/yaw_tracking.png (one window's yaw rates).
"""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from mjlab.tasks.registry import load_env_cfg  # noqa: E402
from nominal_trial import (  # noqa: E402
  earlier_results,
  nominal_rollouts,
  policies_args,
  warmup_steps,
  window_segment,
)

from mjlab_psm.constants import CONTROL_FPS  # noqa: E402
from mjlab_psm.eval.metrics import rmse, steering_rate  # noqa: E402
from mjlab_psm.eval.policies import PolicySpec  # noqa: E402
from mjlab_psm.eval.schedules import Schedule  # noqa: E402
from mjlab_psm.features.offline import root_twist  # noqa: E402

PARTS = ("total", "steering", "sway")
KERNELS = ("instant", "windowed")
"""The yaw-rate kernels priced: mjlab's instantaneous one and `track_turn_rate`."""
PLOTTED = "walk1_subject2"
"""The clip whose first window the figure shows."""


def split(rate: np.ndarray, command: np.ndarray) -> dict[str, float]:
  """RMSE (rad/s) of `rate - command` and of its steering and sway parts, the
  heading error (deg) the window ends with, and the turn gain (the smoothed
  rate's least-squares slope on the command: below 1 turns too little)."""
  slow = steering_rate(rate)
  parts = {"total": rate - command, "steering": slow - command, "sway": rate - slow}
  out = {k: rmse(v) for k, v in parts.items()}
  out["heading_deg"] = float(np.degrees(abs(np.sum(rate - command)) / CONTROL_FPS))
  out["turn_gain"] = float(slow @ command / max(command @ command, 1e-9))
  return out


def yaw_kernel(task: str) -> tuple[float, float, int]:
  """The task's yaw-rate kernel: weight and std of `track_angular_velocity`,
  and `track_turn_rate`'s window (steps)."""
  rewards = load_env_cfg(task).rewards
  yaw, turn = rewards["track_angular_velocity"], rewards["track_turn_rate"]
  return yaw.weight, yaw.params["std"], round(turn.params["window_s"] * CONTROL_FPS)


def trailing_mean(x: np.ndarray, window: int) -> np.ndarray:
  """Mean of x over the trailing `window` frames, over fewer from the start."""
  total = np.concatenate([[0.0], np.cumsum(x)])
  t = np.arange(1, len(x) + 1)
  first = np.maximum(t - window, 0)
  return (total[t] - total[first]) / (t - first)


def steering_worth(
  rate: np.ndarray, command: np.ndarray, kernel: tuple[float, float, int], warm: int
) -> dict[str, float]:
  """Each kernel's rate (/s) after `warm` frames, as flown and with perfect
  steering (the rate's smoothed part replaced by the command, its sway kept)."""
  weight, std, window = kernel
  steered = command + rate - steering_rate(rate)
  out = {}
  for name, r in (("", rate), ("_steered", steered)):
    error = command - r
    for kind, e in (("instant", error), ("windowed", trailing_mean(error, window))):
      out[kind + name] = float(weight * np.mean(np.exp(-(e[warm:] ** 2) / std**2)))
  return out


def clip_rate(schedule: Schedule) -> np.ndarray:
  """The clip's own root yaw rate over the schedule's window (50 Hz)."""
  steps = len(schedule.twist)
  start, seg = window_segment(schedule, steps)
  first = schedule.start_frame - start
  rate = root_twist(seg)[:, 2].numpy().astype(np.float64)
  return rate[first : first + steps]


def measure(spec: PolicySpec, clips: Path) -> tuple[dict, dict]:
  """Per-window splits of the policy and of the clips, and the plotted traces."""
  schedules, trials, r = nominal_rollouts(spec, clips)
  warm, kernel = warmup_steps(), yaw_kernel(spec.task)
  mine, human, traces = [], [], {}
  for n, (s, t) in enumerate(zip(schedules, trials, strict=True)):
    if r.fell[n]:
      continue
    frames = slice(warm, int(r.length[n]))
    command = r.command[n, frames, 2].astype(np.float64)
    rate = r.twist[n, frames, 2].astype(np.float64)
    own = clip_rate(s)[: len(rate)]
    length = int(r.length[n])
    worth = steering_worth(
      r.twist[n, :length, 2].astype(np.float64),
      r.command[n, :length, 2].astype(np.float64),
      kernel,
      warm,
    )
    mine.append({"kind": s.kind, **split(rate, command), **worth})
    human.append({"kind": s.kind, **split(own, s.twist[: len(own), 2])})
    if s.clip == PLOTTED and not traces:
      traces = {"window": t.name, "command": command, "clip": own, "policy": rate}
  if not mine:
    raise SystemExit(f"{spec.name} fell in every window: no yaw rate to split")
  return {"policy": by_kind(mine), "clip": by_kind(human)}, traces


def by_kind(rows: list[dict]) -> dict[str, dict[str, float]]:
  """Each figure's mean over all windows ('all') and over each kind's."""
  groups = {"all": rows}
  for row in rows:
    groups.setdefault(row["kind"], []).append(row)
  keys = [k for k in rows[0] if k != "kind"]
  return {
    g: {"windows": len(rs), **{k: float(np.mean([r[k] for r in rs])) for k in keys}}
    for g, rs in groups.items()
  }


def plot(out: Path, traces: dict[str, dict]) -> None:
  fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
  first = next(iter(traces.values()))
  t = np.arange(len(first["command"])) / CONTROL_FPS
  for ax, smooth in zip(axes, (False, True), strict=True):
    shown = steering_rate if smooth else (lambda x: x)
    ax.plot(t, shown(first["clip"]), color="0.6", lw=1.2, label="clip (human)")
    for name, tr in traces.items():
      ax.plot(t[: len(tr["policy"])], shown(tr["policy"]), lw=1, label=name)
    ax.plot(t, first["command"], color="k", lw=2, label="command")
    ax.set_ylabel("yaw rate (rad/s)")
    ax.set_title(
      "over a gait cycle (steering)" if smooth else "instantaneous (sway and steering)"
    )
  axes[0].legend(fontsize=7, ncol=3, loc="upper right")
  axes[1].set_xlabel("time (s)")
  fig.suptitle(f"{first['window']}: root yaw rate against the command")
  fig.tight_layout()
  fig.savefig(out / "yaw_tracking.png", dpi=110)


def main() -> None:
  args, specs = policies_args(__doc__)
  saved = args.out / "yaw_tracking.json"
  result = earlier_results(saved)
  traces = {}
  for spec in specs:
    result[spec.name], traces[spec.name] = measure(spec, args.clips)
    if not traces[spec.name]:
      del traces[spec.name]
  args.out.mkdir(parents=True, exist_ok=True)
  saved.write_text(json.dumps(result, indent=1))
  if traces:
    plot(args.out, traces)
  print("yaw-rate RMSE (rad/s) total / steering / sway, turn gain, heading error")
  for name, res in result.items():
    for kind, s in res["policy"].items():
      sway = res["clip"][kind]["sway"]
      print(
        f"{name:14s} {kind:11s} {s['windows']:2d} windows:",
        " / ".join(f"{s[k]:.3f}" for k in PARTS),
        f"(clips' sway {sway:.3f}), gain {s['turn_gain']:.2f},",
        f"{s['heading_deg']:5.1f} deg; perfect steering gains",
        ", ".join(f"{k} {s[k + '_steered'] - s[k]:+.3f}/s" for k in KERNELS),
      )


if __name__ == "__main__":
  main()
