"""The evaluation's results as dataclasses, turned into metrics.json at the edge.

`EvalResults` holds the protocol's settings and one `PolicyResult` per method:
its summaries, breakdowns per scenario, clip and disturbance, the push envelope
and one `Trajectory` per rollout. `to_json` writes the format `eval/report.py`
describes, key for key; `from_json` reads it back (metrics written before a
field existed lack it: naturalness, steering, package versions).
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any

JSON = dict[str, Any]


@dataclass(frozen=True)
class Stat:
  """Mean and sample std over the finite values (None where there are none)."""

  mean: float | None
  std: float | None
  n: int

  def to_json(self) -> JSON:
    return {"mean": self.mean, "std": self.std, "n": self.n}

  @staticmethod
  def from_json(d: JSON) -> Stat:
    return Stat(d["mean"], d["std"], d["n"])


@dataclass(frozen=True)
class RateStat(Stat):
  """A rate (%): mean and std over replicas, the pooled count of `n` and its
  Wilson 95 % interval (%)."""

  count: int = 0
  ci95: tuple[float, float] | None = None

  def to_json(self) -> JSON:
    ci95 = None if self.ci95 is None else list(self.ci95)
    return {**super().to_json(), "count": self.count, "ci95": ci95}

  @staticmethod
  def from_json(d: JSON) -> RateStat:
    ci95 = None if d["ci95"] is None else tuple(d["ci95"])
    return RateStat(d["mean"], d["std"], d["n"], d["count"], ci95)


def _stats_json(stats: dict[str, Stat] | None) -> JSON | None:
  return None if stats is None else {k: s.to_json() for k, s in stats.items()}


def _stats(d: JSON | None) -> dict[str, Stat] | None:
  return None if d is None else {k: Stat.from_json(s) for k, s in d.items()}


@dataclass
class Trajectory:
  """One rollout: what it was, whether it fell, and what was measured on it
  (None: not measured, left out of the JSON)."""

  group: str
  """'nominal', 'disturbed' or 'envelope'."""
  name: str
  scenario: str
  clip: str | None
  replica: int
  fell: bool
  fall_time_s: float | None
  velocity_rmse: float | None = None
  yaw_rate_rmse: float | None = None
  steering_rmse: float | None = None
  upper_body_dtw: float | None = None
  gait_dtw: float | None = None
  naturalness: dict[str, float | None] | None = None
  clip_naturalness: dict[str, float | None] | None = None
  """The source clip's naturalness over the same window."""

  ALWAYS = ("group", "name", "scenario", "clip", "replica", "fell", "fall_time_s")
  """The fields every row has; the others appear where measured."""

  def to_json(self) -> JSON:
    out = {k: getattr(self, k) for k in self.ALWAYS}
    for f in fields(self):
      value = getattr(self, f.name)
      if f.name not in self.ALWAYS and value is not None:
        out[f.name] = value
    return out

  @staticmethod
  def from_json(d: JSON) -> Trajectory:
    return Trajectory(**d)


@dataclass(frozen=True)
class RecoveryEvent:
  """One disturbance of a disturbed rollout and how the robot came out of it."""

  kind: str
  replica: int
  outcome: str
  """'recovered', 'censored' (window ended first) or 'fell'."""
  t_vel: float
  """Seconds to recover; NaN unless recovered."""
  post_error: float
  """Mean planar velocity error (m/s) after the event; NaN if it fell."""


@dataclass
class RecoverySummary:
  """T_vel and the post-disturbance error over events, and their outcomes."""

  t_vel: Stat
  post_disturbance_velocity_error: Stat
  disturbances: int
  recovered: int
  censored: int
  fell: int

  def to_json(self) -> JSON:
    return {
      "t_vel": self.t_vel.to_json(),
      "post_disturbance_velocity_error": self.post_disturbance_velocity_error.to_json(),
      "disturbances": self.disturbances,
      "recovered": self.recovered,
      "censored": self.censored,
      "fell": self.fell,
    }

  @staticmethod
  def from_json(d: JSON) -> RecoverySummary:
    return RecoverySummary(
      Stat.from_json(d["t_vel"]),
      Stat.from_json(d["post_disturbance_velocity_error"]),
      d["disturbances"],
      d["recovered"],
      d["censored"],
      d["fell"],
    )


@dataclass
class DisturbanceResult:
  """The events of one disturbance kind."""

  fall_rate: RateStat
  recovery: RecoverySummary

  def to_json(self) -> JSON:
    return {"fall_rate": self.fall_rate.to_json(), **self.recovery.to_json()}

  @staticmethod
  def from_json(d: JSON) -> DisturbanceResult:
    return DisturbanceResult(
      RateStat.from_json(d["fall_rate"]), RecoverySummary.from_json(d)
    )


@dataclass
class GroupResult:
  """Nominal figures and both fall rates of the trajectories of one scenario or
  one source clip."""

  trajectories: int
  upper_body_dtw: Stat
  gait_dtw: Stat
  velocity_rmse: Stat
  nominal_fall_rate: RateStat
  fall_rate: RateStat

  def to_json(self) -> JSON:
    return {
      "trajectories": self.trajectories,
      "upper_body_dtw": self.upper_body_dtw.to_json(),
      "gait_dtw": self.gait_dtw.to_json(),
      "velocity_rmse": self.velocity_rmse.to_json(),
      "nominal_fall_rate": self.nominal_fall_rate.to_json(),
      "fall_rate": self.fall_rate.to_json(),
    }

  @staticmethod
  def from_json(d: JSON) -> GroupResult:
    return GroupResult(
      d["trajectories"],
      Stat.from_json(d["upper_body_dtw"]),
      Stat.from_json(d["gait_dtw"]),
      Stat.from_json(d["velocity_rmse"]),
      RateStat.from_json(d["nominal_fall_rate"]),
      RateStat.from_json(d["fall_rate"]),
    )


@dataclass
class Envelope:
  """Survival (%) over push direction x impulse; None where no trial was left."""

  directions_deg: list[float]
  impulses_ns: list[float]
  survival: list[list[float | None]]
  """[direction][impulse]."""
  trials_per_cell: int
  fell_before_push: int
  """Trajectories that fell before their push (left out of their cell)."""

  def to_json(self) -> JSON:
    return {f.name: getattr(self, f.name) for f in fields(self)}

  @staticmethod
  def from_json(d: JSON) -> Envelope:
    return Envelope(**d)


@dataclass
class Measured:
  """What `eval.measure` measures of one policy's rollouts: a `PolicyResult`
  but for what names the policy."""

  upper_body_dtw: Stat
  gait_dtw: Stat
  velocity_rmse: Stat
  yaw_rate_rmse: Stat
  fall_rate: RateStat
  nominal_fall_rate: RateStat
  recovery: RecoverySummary
  per_scenario: dict[str, GroupResult]
  per_clip: dict[str, GroupResult]
  per_disturbance: dict[str, DisturbanceResult]
  envelope: Envelope | None
  trajectories: list[Trajectory]
  naturalness: dict[str, Stat] | None = None
  """None in metrics written before naturalness was measured."""
  clip_naturalness: dict[str, Stat] | None = None
  steering_rmse: Stat | None = None
  """The yaw rate over a gait cycle against the command (rad/s, nominal
  trajectories); None in metrics written before it was measured."""

  def named(self, task: str, clip: str | None, policy: str) -> PolicyResult:
    """The `PolicyResult` of the policy that was measured."""
    return PolicyResult(task=task, clip=clip, policy=policy, **vars(self))

  def to_json(self) -> JSON:
    """metrics.json's entry without the policy's names."""
    out = self.named("", None, "").to_json()
    return {k: v for k, v in out.items() if k not in ("task", "clip", "policy")}


@dataclass(kw_only=True)
class PolicyResult(Measured):
  """One method's entry of metrics.json (`eval/report.py` says what each is)."""

  task: str
  clip: str | None
  """The tracked clip's stem (stems joined by "+" for per-clip trackers);
  None for a velocity task."""
  policy: str
  """The policy file (files joined by " + " for per-clip trackers) or 'zero'."""

  def to_json(self) -> JSON:
    out = {
      "task": self.task,
      "clip": self.clip,
      "policy": self.policy,
      "upper_body_dtw": self.upper_body_dtw.to_json(),
      "gait_dtw": self.gait_dtw.to_json(),
      "velocity_rmse": self.velocity_rmse.to_json(),
      "yaw_rate_rmse": self.yaw_rate_rmse.to_json(),
      **(
        {"steering_rmse": self.steering_rmse.to_json()}
        if self.steering_rmse is not None
        else {}
      ),
      "fall_rate": self.fall_rate.to_json(),
      "nominal_fall_rate": self.nominal_fall_rate.to_json(),
      **self.recovery.to_json(),
    }
    if self.naturalness is not None:
      out["naturalness"] = _stats_json(self.naturalness)
      out["clip_naturalness"] = _stats_json(self.clip_naturalness)
    out["per_scenario"] = {k: g.to_json() for k, g in self.per_scenario.items()}
    out["per_clip"] = {k: g.to_json() for k, g in self.per_clip.items()}
    out["per_disturbance"] = {k: d.to_json() for k, d in self.per_disturbance.items()}
    out["envelope"] = None if self.envelope is None else self.envelope.to_json()
    out["trajectories"] = [t.to_json() for t in self.trajectories]
    return out

  @staticmethod
  def from_json(d: JSON) -> PolicyResult:
    envelope = d["envelope"]
    return PolicyResult(
      task=d["task"],
      clip=d.get("clip"),
      policy=d["policy"],
      upper_body_dtw=Stat.from_json(d["upper_body_dtw"]),
      gait_dtw=Stat.from_json(d["gait_dtw"]),
      velocity_rmse=Stat.from_json(d["velocity_rmse"]),
      yaw_rate_rmse=Stat.from_json(d["yaw_rate_rmse"]),
      steering_rmse=(
        Stat.from_json(d["steering_rmse"]) if "steering_rmse" in d else None
      ),
      fall_rate=RateStat.from_json(d["fall_rate"]),
      nominal_fall_rate=RateStat.from_json(d["nominal_fall_rate"]),
      recovery=RecoverySummary.from_json(d),
      per_scenario={k: GroupResult.from_json(g) for k, g in d["per_scenario"].items()},
      per_clip={k: GroupResult.from_json(g) for k, g in d.get("per_clip", {}).items()},
      per_disturbance={
        k: DisturbanceResult.from_json(x) for k, x in d["per_disturbance"].items()
      },
      envelope=None if envelope is None else Envelope.from_json(envelope),
      trajectories=[Trajectory.from_json(t) for t in d["trajectories"]],
      naturalness=_stats(d.get("naturalness")),
      clip_naturalness=_stats(d.get("clip_naturalness")),
    )


@dataclass
class EvalResults:
  """metrics.json: the protocol's settings (with device, seed and package
  versions) and every method's `PolicyResult`."""

  protocol: JSON
  policies: dict[str, PolicyResult] = field(default_factory=dict)

  def to_json(self) -> JSON:
    return {
      "protocol": self.protocol,
      "policies": {k: p.to_json() for k, p in self.policies.items()},
    }

  @staticmethod
  def from_json(d: JSON) -> EvalResults:
    policies = {k: PolicyResult.from_json(p) for k, p in d["policies"].items()}
    return EvalResults(d["protocol"], policies)
