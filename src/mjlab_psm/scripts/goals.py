"""`mjlab-psm goals`: PSM policies against the project's goals, from `eval`'s metrics."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from mjlab_psm.inputs import InputError, check_file


@dataclass
class Goals:
  """Check PSM policies against the goals beside Vanilla, from eval's metrics."""

  metrics: Path
  """metrics.json of `mjlab-psm eval` holding the policies named in --pair (DTW, naturalness)."""
  pair: tuple[str, ...]
  """PSM:VANILLA policy names in --metrics, each PSM policy beside the Vanilla at its iterations, in training order (e.g. `psm:vanilla psm_it1500:vanilla_1500`); the first to pass cadence and step length is the iterations to human gait."""
  falls: Path | None = None
  """metrics.json of a run with more replicas (`eval --seeds 6`) to take the fall rates from; default: --metrics."""
  tracking: str | None = None
  """A Tracking policy's name: its falls against the first pair's Vanilla."""
  out: Path | None = None
  """Also write the verdicts as JSON here."""


def _pairs(pairs: tuple[str, ...]) -> list[tuple[str, str]]:
  if not pairs:
    raise InputError("--pair: give at least one PSM:VANILLA pair of policy names")
  out = []
  for text in pairs:
    psm, sep, vanilla = text.partition(":")
    if not sep or not psm or not vanilla:
      raise InputError(f"--pair {text!r}: expected PSM:VANILLA (two policy names)")
    out.append((psm, vanilla))
  return out


def _policies(flag: str, path: Path, names: set[str]):
  from mjlab_psm.eval.results import EvalResults

  check_file(flag, path)
  try:
    policies = EvalResults.from_json(json.loads(path.read_text())).policies
  except (json.JSONDecodeError, KeyError, TypeError) as e:
    raise InputError(
      f"{flag} {path}: not a metrics.json of `mjlab-psm eval` ({e})"
    ) from None
  missing = sorted(names - set(policies))
  if missing:
    known = ", ".join(policies)
    raise InputError(f"{flag} {path}: no policy {missing}; it holds: {known}")
  return policies


def run(args: Goals) -> None:
  from mjlab_psm.eval.goals import (
    goals_json,
    goals_table,
    tracking_goal,
    velocity_goals,
  )

  pairs = _pairs(args.pair)
  names = {n for pair in pairs for n in pair}
  fallers = names | ({args.tracking} if args.tracking else set())
  if args.falls is None:
    metrics = falls = _policies("--metrics", args.metrics, fallers)
  else:
    metrics = _policies("--metrics", args.metrics, names)
    falls = _policies("--falls", args.falls, fallers)
  columns = {
    psm: velocity_goals(
      metrics[psm], metrics[vanilla], falls[psm].fall_rate, falls[vanilla].fall_rate
    )
    for psm, vanilla in pairs
  }
  tracking = None
  if args.tracking:
    tracking = tracking_goal(
      falls[args.tracking].fall_rate, falls[pairs[0][1]].fall_rate
    )
  print(goals_table(columns, tracking))
  result = goals_json(columns, tracking)
  first = result["first_human_gait"]
  print(f"\niterations to human gait: {first or 'none of these'}")
  if args.out is not None:
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1))
    print(f"wrote {args.out}")
