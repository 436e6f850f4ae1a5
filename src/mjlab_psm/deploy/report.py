"""sim2sim's metrics.json and report.md: each policy in MuJoCo beside it in mjlab.

metrics.json is {"protocol": settings, "policies": {name: entry}}. An entry
holds the headline figures as plain numbers (`headline`: fall_rate and
nominal_fall_rate in %, velocity_rmse in m/s, yaw_rate_rmse in rad/s, the DTW
figures, envelope_survival in % averaged over the envelope's cells,
naturalness and the source clips' naturalness by metric (None where not
measured), falls: {group: [fell, trajectories]}, and fell: the nominal and
disturbed trajectories that fell), "mujoco": eval's whole entry of the
MuJoCo trials (`mjlab_psm.eval.report` says what each field holds) and,
where `mjlab-psm eval` metrics were given, "eval": a list, one per source in
the order given, of the same headline of its entry for the policy, with its
source, its replicas, the groups whose trials differ from sim2sim's
(`differing_groups`: their figures do not compare one to one) and the shared
trials that fell in one simulator only (`fell_in_one`).
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mjlab_psm.deploy.contract import DeployError
from mjlab_psm.eval.naturalness import NATURALNESS
from mjlab_psm.eval.report import NATURALNESS_DIGITS

HEADLINE = (
  "fall_rate",
  "nominal_fall_rate",
  "velocity_rmse",
  "yaw_rate_rmse",
  "upper_body_dtw",
  "gait_dtw",
  "t_vel",
)
"""Summary figures of eval's entry that the headline keeps, as numbers."""
GROUPS = ("nominal", "disturbed", "envelope")


def headline(entry: dict) -> dict:
  """The plain-number figures of one eval-style entry (module doc)."""
  out = {k: entry[k]["mean"] for k in HEADLINE}
  cells = [v for row in (entry["envelope"] or {}).get("survival", []) for v in row]
  cells = [v for v in cells if v is not None]
  out["envelope_survival"] = float(np.mean(cells)) if cells else None
  for key in ("naturalness", "clip_naturalness"):
    stats = entry.get(key)
    out[key] = {k: stats[k]["mean"] for k in NATURALNESS} if stats else None
  rows = entry["trajectories"]
  out["falls"] = {
    g: [sum(r["fell"] for r in rows if r["group"] == g), _count(rows, g)]
    for g in GROUPS
    if _count(rows, g)
  }
  out["fell"] = [
    f"{r['group']} {r['name']} (replica {r['replica']}, {r['fall_time_s']:.1f} s)"
    for r in rows
    if r["fell"] and r["group"] != "envelope"
  ]
  return out


def _count(rows: list[dict], group: str) -> int:
  return sum(r["group"] == group for r in rows)


CLIP_WINDOWS = "nominal clip windows"
"""The nominal trials on clip windows: what style DTW and naturalness are
measured on, so what those figures need shared."""


def trial_names(entry: dict) -> dict[str, set[str]]:
  """group (and `CLIP_WINDOWS`) -> the names of an entry's trajectories in it:
  what two runs must share for that group's figures to compare."""
  rows = entry["trajectories"]
  out = {g: {r["name"] for r in rows if r["group"] == g} for g in GROUPS}
  out[CLIP_WINDOWS] = {r["name"] for r in rows if r["group"] == "nominal" and r["clip"]}
  return out


def differing_groups(theirs: dict, mine: dict) -> list[str]:
  """The groups (and `CLIP_WINDOWS`) whose trials differ between two entries."""
  a, b = trial_names(theirs), trial_names(mine)
  return [g for g in a if a[g] != b[g]]


@dataclass(frozen=True)
class EvalSource:
  """An `mjlab-psm eval` entry (or, with `entry` None, every entry of a file,
  matched by name) to set beside sim2sim's policy `name`."""

  path: Path
  entries: dict
  name: str | None
  entry: str | None


def eval_sources(items: Sequence[str], names: Sequence[str]) -> list[EvalSource]:
  """The eval metrics (PATH or NAME=PATH[:ENTRY] items) to set beside the
  policies `names`, each file read and checked."""
  out = []
  for item in items:
    name, sep, rest = item.partition("=")
    if not sep:
      out.append(EvalSource(Path(item), load_eval(Path(item)), None, None))
      continue
    if name not in names:
      raise DeployError(f"--eval-metrics {item}: no --policy named {name!r}")
    path, _, entry = rest.rpartition(":") if ":" in rest else (rest, "", name)
    entries = load_eval(Path(path))
    if entry not in entries:
      raise DeployError(
        f"--eval-metrics {item}: {path} has no policy {entry!r} "
        f"(it has {', '.join(entries)})"
      )
    out.append(EvalSource(Path(path), entries, name, entry))
  return out


def load_eval(path: Path) -> dict:
  """The policy entries of an `mjlab-psm eval` metrics.json."""
  if not path.is_file():
    raise FileNotFoundError(f"--eval-metrics {path}: no such file")
  data = json.loads(path.read_text())
  if "policies" not in data:
    raise DeployError(f"--eval-metrics {path}: not an `mjlab-psm eval` metrics.json")
  return data["policies"]


def eval_beside(sources: Sequence[EvalSource], metrics: dict) -> None:
  """Put each source's entries beside the policies of `metrics`, in place, in
  the order given (a policy may have several)."""
  policies = metrics["policies"]
  for src in sources:
    if src.name is None:
      pairs = [(n, n) for n in policies if n in src.entries]
    else:
      pairs = [(src.name, src.entry)]
    for mine, theirs in pairs:
      e = src.entries[theirs]
      policies[mine].setdefault("eval", []).append(
        {
          "source": f"{src.path}#{theirs}",
          "policy": e.get("policy"),
          "replicas": 1 + max(r["replica"] for r in e["trajectories"]),
          "differing_groups": differing_groups(e, policies[mine]["mujoco"]),
          "fell_in_one": fell_in_one(e, policies[mine]["mujoco"]),
          **headline(e),
        }
      )


def write_report(metrics: dict, out: Path) -> list[Path]:
  """metrics.json and report.md in `out`; returns their paths."""
  out.mkdir(parents=True, exist_ok=True)
  path = out / "metrics.json"
  tmp = path.with_suffix(".json.tmp")
  tmp.write_text(json.dumps(metrics, indent=1, allow_nan=False))
  os.replace(tmp, path)
  md = out / "report.md"
  md.write_text(markdown(metrics))
  return [path, md]


def _num(x: float | None, digits: int = 3) -> str:
  return "n/a" if x is None else f"{x:.{digits}f}"


def _mark(h: dict, group: str) -> str:
  """'*' after a figure of `group` where eval ran other trials there."""
  return "*" if group in h.get("differing_groups", ()) else ""


def _falls(h: dict, group: str, rate: str) -> str:
  if group not in h["falls"]:
    return "n/a"
  fell, n = h["falls"][group]
  return f"{_num(h[rate], 1)} ({fell}/{n}){_mark(h, group)}"


def _sides(entry: dict) -> list[tuple[str, dict]]:
  """(simulator label, headline) rows of one policy: mjlab's first, numbered
  by source where given."""
  evals = entry.get("eval", [])
  rows = [
    (f"mjlab (eval{f' {i + 1}' if len(evals) > 1 else ''})", e)
    for i, e in enumerate(evals)
  ]
  return rows + [("MuJoCo (sim2sim)", entry)]


def fell_in_one(theirs: dict, mine: dict) -> dict[str, list[str]]:
  """Nominal and disturbed trials (group name) run by both entries that fell
  in any replica of one and in none of the other."""
  out = {"mjlab_only": [], "mujoco_only": []}
  fell = [
    {(r["group"], r["name"]): False for r in e["trajectories"]} for e in (theirs, mine)
  ]
  for f, e in zip(fell, (theirs, mine), strict=True):
    for r in e["trajectories"]:
      f[(r["group"], r["name"])] |= r["fell"]
  for key in sorted(set(fell[0]) & set(fell[1])):
    if key[0] != "envelope" and fell[0][key] != fell[1][key]:
      out["mjlab_only" if fell[0][key] else "mujoco_only"].append(" ".join(key))
  return out


def markdown(metrics: dict) -> str:
  p, pol = metrics["protocol"], metrics["policies"]
  lines = [
    "# sim2sim: exported policies in plain MuJoCo, beside mjlab",
    "",
    f"Each ONNX policy drives mjlab's G1 ({p['task']}'s scene and MuJoCo options) "
    f"in MuJoCo's C engine, {1 / p['timestep']:g} Hz physics, decimation "
    f"{p['decimation']}, its observations built from MjData as its metadata says"
    + (", corrupted by the task's training noise" if p["noise"] else "")
    + f". Schedules of {p['duration_s']:g} s after a {p['warmup_s']:g} s warm-up, "
    f"{p['seeds']} replica(s) each; disturbed: eval's pushes of "
    f"{p['push_impulse']:g} N s and a kick. Figures are `mjlab-psm eval`'s "
    "definitions (means over trajectories; rates: % with fell/total); "
    "mjlab's rows are `mjlab-psm eval`'s metrics of the same policy, its "
    "replicas differing in the play config's startup randomisation (foot "
    "friction, encoder bias, CoM).",
    "",
    "| policy | simulator | nominal falls (%) | disturbed falls (%) "
    "| envelope survival (%) | velocity RMSE (m/s) | yaw-rate RMSE (rad/s) "
    "| upper-body DTW | gait DTW |",
    "| --- " * 9 + "|",
  ]
  for name, entry in pol.items():
    for label, h in _sides(entry):
      n, c = _mark(h, "nominal"), _mark(h, CLIP_WINDOWS)
      lines.append(
        f"| {name} | {label} | {_falls(h, 'nominal', 'nominal_fall_rate')} "
        f"| {_falls(h, 'disturbed', 'fall_rate')} "
        f"| {_num(h['envelope_survival'], 1)}{_mark(h, 'envelope')} "
        f"| {_num(h['velocity_rmse'])}{n} | {_num(h['yaw_rate_rmse'])}{n} "
        f"| {_num(h['upper_body_dtw'])}{c} | {_num(h['gait_dtw'])}{c} |"
      )
  if any("eval" in e for e in pol.values()):
    lines += ["", "mjlab's figures come from:", ""]
  for name, entry in pol.items():
    for label, h in _sides(entry)[:-1]:
      other = ", ".join(h["differing_groups"])
      lines.append(
        f"- {name}, {label}: `{h['source']}` ({h['replicas']} replica(s))"
        + (f"; * other trials than sim2sim's in: {other}" if other else "")
      )
  lines += [
    "",
    "## Gait naturalness (nominal clip windows that did not fall)",
    "",
    "| policy | simulator | " + " | ".join(NATURALNESS) + " |",
    "| --- " * (len(NATURALNESS) + 2) + "|",
  ]
  digits = dict(zip(NATURALNESS, NATURALNESS_DIGITS, strict=True))
  clip = next(iter(pol.values()))["clip_naturalness"]
  rows = [("source clips", "", clip, "")] + [
    (name, label, h["naturalness"], _mark(h, CLIP_WINDOWS))
    for name, e in pol.items()
    for label, h in _sides(e)
  ]
  for name, label, nat, mark in rows:
    cells = " | ".join(
      _num(nat and nat[k], digits[k]) + (mark if nat else "") for k in NATURALNESS
    )
    lines.append(f"| {name} | {label} | {cells} |")
  lines += ["", "## Falls", ""]
  for name, entry in pol.items():
    for label, h in _sides(entry):
      lines.append(f"- {name}, {label}: {'; '.join(h['fell']) or 'none'}")
  for name, entry in pol.items():
    for label, h in _sides(entry)[:-1]:
      one = h["fell_in_one"]
      lines.append(
        f"- {name}: fell in {label} only: {', '.join(one['mjlab_only']) or 'none'}; "
        f"in MuJoCo only: {', '.join(one['mujoco_only']) or 'none'}"
      )
  versions = ", ".join(f"{k} {v}" for k, v in p["versions"].items() if v)
  lines += ["", f"Packages: {versions}."]
  return "\n".join(lines) + "\n"
