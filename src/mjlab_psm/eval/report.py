"""The evaluation's report: metrics.json, report.md (tables) and the figures.

metrics.json is `EvalResults.to_json()` (`eval.results`): {"protocol":
settings, "policies": {name: entry}}; every metric is {"mean", "std", "n"} (null where nothing was
measured), over trajectories and replicas, except rates, whose mean and std
are over replicas of each replica's rate, with "count" (of all "n") and
"ci95" (Wilson 95 % interval, %) pooled over replicas. A tracking policy
(TASK@CLIP) runs its clip's windows only (`protocol` module doc), so its entry
has no scripted scenarios and fewer trajectories. An entry holds:
- upper_body_dtw, gait_dtw: nominal clip trajectories that did not fall;
- velocity_rmse (m/s, planar), yaw_rate_rmse and steering_rmse (the yaw
  rate smoothed over a gait cycle against the command: steering without the
  sway; absent in metrics written before it): nominal trajectories, idem;
- naturalness (`mjlab_psm.eval.naturalness.NATURALNESS`: step frequency,
  step length, double support, shoulder swing and arm-leg phase per arm):
  nominal clip trajectories that did not fall; clip_naturalness: the source
  clips on the same windows, one value per such trajectory;
- fall_rate (%): disturbed trajectories; nominal_fall_rate: nominal ones;
- t_vel (s), post_disturbance_velocity_error: disturbance events, with the
  counts of events reached, recovered, censored and fell;
- per_scenario, per_clip (the same figures per source clip, where a tracking
  policy meets the velocity policies on the same windows), per_disturbance,
  envelope (survival % over direction x impulse) and every trajectory's row;
- task, clip (the tracked clip's stem, null for a velocity task; stems joined
  by "+" for a method of per-clip tracking policies) and policy (file paths
  joined by " + " for those).
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path

from mjlab_psm.eval.figures import naturalness_sources, write_figures
from mjlab_psm.eval.naturalness import NATURALNESS
from mjlab_psm.eval.results import (
  EvalResults,
  GroupResult,
  PolicyResult,
  RateStat,
  Stat,
)

TRACKING_NOTE = (
  " Tracking policies (TASK@CLIP) follow their clip, not a velocity schedule: "
  "they run that clip's windows only, with the clip's twist as the command their "
  "velocity error is measured against, and take the envelope pushes along the clip."
)
"""Added to the report's preamble when it has a tracking policy."""


def write_report(results: EvalResults, out: Path) -> list[Path]:
  """metrics.json, report.md and the figures; returns the paths written."""
  out.mkdir(parents=True, exist_ok=True)
  path = out / "metrics.json"
  tmp = path.with_suffix(".json.tmp")
  tmp.write_text(json.dumps(results.to_json(), indent=1, allow_nan=False))
  os.replace(tmp, path)
  figures = write_figures(results.policies, out)
  md = out / "report.md"
  md.write_text(markdown(results, [f.name for f in figures]))
  return [path, md, *figures]


def read_results(path: Path) -> EvalResults:
  """A metrics.json back as `EvalResults`."""
  return EvalResults.from_json(json.loads(Path(path).read_text()))


def _breakdown(pol: dict[str, PolicyResult], field: str, keys: list[str]):
  """(key, policy, entry) of `field` ("per_scenario", "per_clip",
  "per_disturbance"), key by key, skipping policies that have no entry for a key."""
  for key in keys:
    for name, e in pol.items():
      if x := getattr(e, field).get(key):
        yield key, name, x


def _pm(s: Stat | None, digits: int = 3) -> str:
  if s is None or s.mean is None:
    return "n/a"
  if s.std is None:
    return f"{s.mean:.{digits}f}"
  return f"{s.mean:.{digits}f} ± {s.std:.{digits}f}"


def _rate(s: RateStat) -> str:
  """A rate's replica mean +- std, then its pooled count and Wilson 95 % CI."""
  if s.mean is None:
    return "n/a"
  low, high = s.ci95
  return f"{_pm(s, 1)} ({s.count}/{s.n}; {low:.1f}-{high:.1f})"


def _versions_line(protocol: dict) -> list[str]:
  """The preamble's package versions (none in metrics written before they were
  recorded)."""
  versions = protocol.get("versions")
  if not versions:
    return []
  found = ", ".join(f"{k} {v}" for k, v in versions.items() if v)
  return [f"Packages: {found}.", ""]


def _group_rows(pol: dict[str, PolicyResult], field: str) -> list[str]:
  """Table rows of a "per_scenario" or "per_clip" breakdown, key by key."""
  keys = sorted({k for e in pol.values() for k in getattr(e, field)})
  rows = []
  for k, name, x in _breakdown(pol, field, keys):
    x: GroupResult
    rows.append(
      f"| {k} | {name} | {x.trajectories} | {_pm(x.upper_body_dtw)} "
      f"| {_pm(x.gait_dtw)} | {_pm(x.velocity_rmse)} "
      f"| {_pm(x.nominal_fall_rate, 1)} | {_pm(x.fall_rate, 1)} |"
    )
  return rows


NATURALNESS_DIGITS = (2, 3, 3, 3, 3, 1, 1)
"""Digits of the naturalness table's columns, in `NATURALNESS` order."""


def _naturalness_rows(pol: dict[str, PolicyResult]) -> list[str]:
  """The gait-naturalness section: policies beside the source clips (none in
  metrics written before it was measured)."""
  sources = naturalness_sources(pol)
  if not sources:
    return []
  lines = [
    "",
    "## Gait naturalness (nominal clip windows, beside the source clips on them)",
    "",
    "Touchdown: a rising edge of the kinematic contact flags. Step length: "
    "foot separation along the heading at touchdown. Double support: share of "
    "frames with both feet in contact. Swing: 95th - 5th percentile of the "
    "shoulder pitch less its slow trend. Phase: of each shoulder pitch to the "
    "opposite hip pitch, 0 in phase (as humans walk), 180 anti-phase.",
    "",
    "| source | n | step frequency (Hz per foot) | step length (m) "
    "| double support | shoulder swing L (rad) | shoulder swing R (rad) "
    "| arm-leg phase L (deg) | arm-leg phase R (deg) |",
    "| --- " * 9 + "|",
  ]
  for name, stats in sources.items():
    cells = [
      _pm(stats[k], d) for k, d in zip(NATURALNESS, NATURALNESS_DIGITS, strict=True)
    ]
    lines.append(
      f"| {name} | {stats['step_frequency'].n} | " + " | ".join(cells) + " |"
    )
  return lines


def markdown(results: EvalResults, figures: Sequence[str]) -> str:
  p = results.protocol
  pol = results.policies
  lines = [
    "# PSM evaluation",
    "",
    f"Schedules of {p['duration_s']:g} s after a {p['warmup_s']:g} s warm-up, "
    f"{p['seeds']} replica(s) each, device {p['device']}. DTW: sigma-normalised "
    "squared error per frame along the best alignment (1 = about one sigma), clip "
    "schedules only. Fall rate: disturbed rollouts (pushes of "
    f"{p['push_impulse']:g} N s and a kick). T_vel: time until the planar velocity "
    f"error stays below {p['recovery_eps']:g} m/s for {p['recovery_hold_s']:g} s. "
    "± is the sample std (n - 1); rates: mean ± std over replicas; in the "
    "overall and per-disturbance tables "
    "also (count/total; Wilson 95 % interval, %) over all rollouts or events."
    + (TRACKING_NOTE if any(e.clip for e in pol.values()) else ""),
    "",
    *_versions_line(p),
    "| policy | task | upper-body DTW | gait DTW | velocity RMSE (m/s) "
    "| fall rate (%) | nominal falls (%) | T_vel (s) | recovered / censored / fell |",
    "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
  ]
  for name, e in pol.items():
    task = e.task + (f"@{e.clip}" if e.clip else "")
    r = e.recovery
    lines.append(
      f"| {name} | {task} | {_pm(e.upper_body_dtw)} | {_pm(e.gait_dtw)} "
      f"| {_pm(e.velocity_rmse)} | {_rate(e.fall_rate)} "
      f"| {_rate(e.nominal_fall_rate)} | {_pm(r.t_vel, 2)} "
      f"| {r.recovered} / {r.censored} / {r.fell} |"
    )
  lines += [
    "",
    "## Per scenario (nominal; fall rate also disturbed)",
    "",
    "| scenario | policy | n | upper-body DTW | gait DTW | velocity RMSE (m/s) "
    "| nominal falls (%) | disturbed falls (%) |",
    "| --- | --- | --- | --- | --- | --- | --- | --- |",
  ]
  lines += _group_rows(pol, "per_scenario")
  if any(e.per_clip for e in pol.values()):
    lines += [
      "",
      "## Per clip (nominal; fall rate also disturbed)",
      "",
      "| clip | policy | n | upper-body DTW | gait DTW | velocity RMSE (m/s) "
      "| nominal falls (%) | disturbed falls (%) |",
      "| --- | --- | --- | --- | --- | --- | --- | --- |",
      *_group_rows(pol, "per_clip"),
    ]
  lines += _naturalness_rows(pol)
  lines += [
    "",
    "## Per disturbance",
    "",
    "| disturbance | policy | events | fall rate (%) | T_vel (s) "
    "| post-disturbance error (m/s) | recovered / censored / fell |",
    "| --- | --- | --- | --- | --- | --- | --- |",
  ]
  kinds = list(dict.fromkeys(k for e in pol.values() for k in e.per_disturbance))
  for k, name, x in _breakdown(pol, "per_disturbance", kinds):
    r = x.recovery
    lines.append(
      f"| {k} | {name} | {r.disturbances} | {_rate(x.fall_rate)} "
      f"| {_pm(r.t_vel, 2)} | {_pm(r.post_disturbance_velocity_error)} "
      f"| {r.recovered} / {r.censored} / {r.fell} |"
    )
  env = {n: e.envelope for n, e in pol.items() if e.envelope}
  if env:
    lines += [
      "",
      "## Push envelope (survival %, rows: impulse N s, columns: direction deg)",
    ]
    for name, grid in env.items():
      lines += ["", f"**{name}**", ""]
      lines.append(
        "| N s \\ deg | " + " | ".join(f"{d:g}" for d in grid.directions_deg) + " |"
      )
      lines.append("| --- " * (len(grid.directions_deg) + 1) + "|")
      for j, imp in enumerate(grid.impulses_ns):
        cells = (grid.survival[i][j] for i in range(len(grid.directions_deg)))
        row = ["n/a" if v is None else f"{v:.0f}" for v in cells]
        lines.append(f"| {imp:g} | " + " | ".join(row) + " |")
      if before := grid.fell_before_push:
        lines += ["", f"{before} trajectories fell before their push (left out)."]
  if figures:
    lines += ["", "## Figures", ""] + [f"![{f}]({f})" for f in figures]
  return "\n".join(lines) + "\n"
