"""The project's goals for a PSM policy beside Vanilla, read off `eval`'s metrics.

Each goal is a figure of the harness's output, a threshold and a verdict:
cadence and step length within a tolerance of the source clips' on the same
nominal windows, shoulder swing at least a share of theirs, gait and
upper-body DTW ratios to Vanilla's, the fall rate under pushes at most one
std (over replicas) above Vanilla's, and Tracking's falls a multiple of
Vanilla's (the paper's finding that tracking is brittle). Falls may come from
a run with more replicas than the DTW figures (results/README.md, "Status
against the goals").
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

from mjlab_psm.eval.results import PolicyResult, RateStat


@dataclass(frozen=True)
class GoalsCfg:
  """Thresholds of the goals."""

  within: float = 0.2
  """Cadence and step length: at most this relative distance from the clips'."""
  shoulder_swing: float = 0.7
  """Shoulder swing, each side: at least this share of the clips'."""
  gait_dtw_ratio: float = 3.0
  """Vanilla's gait DTW over PSM's: at least this."""
  upper_body_dtw_ratio: float = 1.6
  """Vanilla's upper-body DTW over PSM's: at least this."""
  tracking_falls_ratio: float = 3.0
  """Tracking's fall rate over Vanilla's: at least this."""


@dataclass(frozen=True)
class Verdict:
  """One goal of one policy: its figure as text, passed (None: not measured)
  and, when it failed, by how much."""

  key: str
  goal: str
  figure: str
  passed: bool | None
  short_by: str = ""


HUMAN_GAIT = ("step_frequency", "step_length")
"""The goals whose first pass over training marks "iterations to human gait"."""


def _to_clips(policy: PolicyResult, key: str) -> tuple[float, float] | None:
  """(the policy's mean, the clips' mean on the same windows) of a naturalness figure."""
  mine = (policy.naturalness or {}).get(key)
  clips = (policy.clip_naturalness or {}).get(key)
  if mine is None or clips is None or mine.mean is None or not clips.mean:
    return None
  return mine.mean, clips.mean


def _within(
  goal: str, key: str, unit: str, policy: PolicyResult, cfg: GoalsCfg
) -> Verdict:
  got = _to_clips(policy, key)
  if got is None:
    return Verdict(key, goal, "not measured", None)
  ratio = got[0] / got[1]
  off = abs(ratio - 1) - cfg.within
  figure = f"{got[0]:.3f} {unit} vs {got[1]:.3f}: {ratio:.3f}x"
  return Verdict(key, goal, figure, off <= 0, f"{off:.3f}" if off > 0 else "")


def _swing(policy: PolicyResult, cfg: GoalsCfg) -> Verdict:
  goal = f"shoulder swing >= {cfg.shoulder_swing:.0%} of the clips'"
  sides = [_to_clips(policy, f"shoulder_swing_{s}") for s in ("left", "right")]
  if None in sides:
    return Verdict("shoulder_swing", goal, "not measured", None)
  shares = [mine / clips for mine, clips in sides]
  short = cfg.shoulder_swing - min(shares)
  figure = " / ".join(f"{s:.0%}" for s in shares) + " (L / R)"
  return Verdict(
    "shoulder_swing", goal, figure, short <= 0, f"{short:.0%}" if short > 0 else ""
  )


def _dtw(
  goal: str, key: str, psm: PolicyResult, vanilla: PolicyResult, at_least: float
) -> Verdict:
  mine, theirs = getattr(psm, key).mean, getattr(vanilla, key).mean
  if mine is None or theirs is None or mine <= 0:
    return Verdict(key, goal, "not measured", None)
  ratio = theirs / mine
  figure = f"{mine:.3f} vs {theirs:.3f}: {ratio:.2f}x"
  short = at_least - ratio
  return Verdict(key, goal, figure, short <= 0, f"{short:.2f}x" if short > 0 else "")


def _rate(falls: RateStat) -> str:
  return f"{falls.mean:.1f} ± {falls.std or 0.0:.1f} % ({falls.count}/{falls.n})"


def _falls(psm: RateStat, vanilla: RateStat) -> Verdict:
  goal = "fall rate at most one std above Vanilla's"
  if psm.mean is None or vanilla.mean is None:
    return Verdict("falls", goal, "not measured", None)
  over = psm.mean - vanilla.mean - (vanilla.std or 0.0)
  figure = f"{_rate(psm)} vs {_rate(vanilla)}"
  by = f"{over:.1f} points" if over > 0 else ""
  return Verdict("falls", goal, figure, over <= 0, by)


def velocity_goals(
  psm: PolicyResult,
  vanilla: PolicyResult,
  psm_falls: RateStat | None = None,
  vanilla_falls: RateStat | None = None,
  cfg: GoalsCfg = GoalsCfg(),
) -> list[Verdict]:
  """A PSM policy's goals beside Vanilla's, falls from the given rates (a
  run with more replicas) or else from the policies' own."""
  pct = f"{cfg.within:.0%}"
  return [
    _within(f"cadence within {pct} of the clips'", "step_frequency", "Hz", psm, cfg),
    _within(f"step length within {pct} of the clips'", "step_length", "m", psm, cfg),
    _swing(psm, cfg),
    _dtw(
      f"gait DTW <= 1/{cfg.gait_dtw_ratio:g} of Vanilla's",
      "gait_dtw",
      psm,
      vanilla,
      cfg.gait_dtw_ratio,
    ),
    _dtw(
      f"upper-body DTW >= {cfg.upper_body_dtw_ratio:g}x better than Vanilla's",
      "upper_body_dtw",
      psm,
      vanilla,
      cfg.upper_body_dtw_ratio,
    ),
    _falls(psm_falls or psm.fall_rate, vanilla_falls or vanilla.fall_rate),
  ]


def tracking_goal(
  tracking: RateStat, vanilla: RateStat, cfg: GoalsCfg = GoalsCfg()
) -> Verdict:
  """Tracking's falls against Vanilla's: the baseline the paper finds brittle."""
  goal = f"Tracking's falls >= {cfg.tracking_falls_ratio:g}x Vanilla's"
  key = "tracking_falls"
  if tracking.mean is None or not vanilla.mean:
    return Verdict(key, goal, "not measured (Vanilla never fell)", None)
  ratio = tracking.mean / vanilla.mean
  figure = f"{_rate(tracking)} vs {_rate(vanilla)}: {ratio:.2f}x"
  short = cfg.tracking_falls_ratio - ratio
  return Verdict(key, goal, figure, short <= 0, f"{short:.2f}x" if short > 0 else "")


def first_human_gait(columns: dict[str, list[Verdict]]) -> str | None:
  """The first column (in training order) that passes cadence and step length."""
  for name, verdicts in columns.items():
    if all(v.passed for v in verdicts if v.key in HUMAN_GAIT):
      return name
  return None


def _cell(v: Verdict) -> str:
  if v.passed is None:
    return v.figure
  word = "**yes**" if v.passed else "no"
  return f"{v.figure}: {word}" + (f", by {v.short_by}" if v.short_by else "")


def goals_table(columns: dict[str, list[Verdict]], tracking: Verdict | None) -> str:
  """Markdown: one row a goal, one column a PSM policy; Tracking's row last."""
  names = list(columns)
  lines = [
    "| goal | " + " | ".join(names) + " |",
    "| --- |" + " --- |" * len(names),
  ]
  for i, goal in enumerate(v.goal for v in columns[names[0]]):
    lines.append(
      f"| {goal} | " + " | ".join(_cell(columns[n][i]) for n in names) + " |"
    )
  if tracking is not None:
    lines.append(f"| {tracking.goal} | {_cell(tracking)} |" + " |" * (len(names) - 1))
  return "\n".join(lines)


def goals_json(
  columns: dict[str, list[Verdict]], tracking: Verdict | None
) -> dict[str, object]:
  return {
    "policies": {n: [asdict(v) for v in vs] for n, vs in columns.items()},
    "tracking": asdict(tracking) if tracking is not None else None,
    "first_human_gait": first_human_gait(columns),
  }
