"""`mjlab-psm eval`: run the protocol for each policy, then write its report.

Schedules from the clips (`schedules`), one rollout batch per policy and
method (`rollout`), what is measured on them (`measure`), and the files of
`report`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path

from mjlab_psm.eval.env import EvalEnv, EvalError, eval_env_cfg
from mjlab_psm.eval.measure import measure
from mjlab_psm.eval.metrics import StyleSigmas
from mjlab_psm.eval.policies import PolicySpec, load_policy
from mjlab_psm.eval.protocol import ProtocolCfg, Trial, plan
from mjlab_psm.eval.report import markdown, write_report
from mjlab_psm.eval.results import EvalResults
from mjlab_psm.eval.rollout import Rollouts, run_rollouts
from mjlab_psm.eval.schedules import Schedule, clip_schedules, scripted_schedules
from mjlab_psm.motion.load import load_clips


def load_schedules(
  clips: Path,
  names: Sequence[str],
  duration_s: float,
  max_windows: int | None,
  scripted: bool,
) -> list[Schedule]:
  """Clip windows of `clips` (a file, or the named stems of a directory) and,
  if `scripted`, the scripted schedules."""
  # One file is the clip to use, whatever `names` (the CLI's default) says.
  loaded = load_clips(clips, names=() if clips.is_file() else names)
  out = clip_schedules(loaded, duration_s, max_windows)
  if not out:
    raise EvalError(
      f"no walking segment of {duration_s:g} s in {', '.join(c.name for c in loaded)}"
    )
  return out + (scripted_schedules(duration_s) if scripted else [])


def evaluate(
  policies: Sequence[str],
  schedules: Sequence[Schedule],
  cfg: ProtocolCfg,
  device: str = "cpu",
  num_envs: int = 64,
  seed: int = 0,
  progress: bool = True,
) -> EvalResults:
  """The results of every `NAME=[TASK[@CLIP]:]PATH` policy (metrics.json's content).

  A NAME given for several tracking policies of one task, one per clip, is
  one method: its entry pools their trajectories (each on its own clip).
  """
  methods = _methods([PolicySpec.parse(p) for p in policies])
  # Every policy's schedules first: a missing clip is refused before any rollout.
  planned = {
    name: [(spec, _schedules_for(spec, schedules)) for spec in group]
    for name, group in methods.items()
  }
  _check_policies_load([p for group in planned.values() for p in group], device, seed)
  sigmas = StyleSigmas.from_style()
  out = {}
  for name, group in methods.items():
    runs = [
      _run(spec, mine, cfg, device, num_envs, seed, progress)
      for spec, mine in planned[name]
    ]
    trials = [t for mine, _ in runs for t in mine]
    rollouts = Rollouts.concat([r for _, r in runs])
    clips = [s.clip for s in group if s.clip]
    out[name] = measure(trials, rollouts, cfg, sigmas).named(
      task=group[0].task,
      clip="+".join(clips) or None,
      policy=" + ".join(str(s.path) if s.path else "zero" for s in group),
    )
  protocol = {**asdict(cfg), "device": device, "seed": seed, "versions": _versions()}
  return EvalResults(protocol, out)


VERSIONED = (
  "mjlab-psm",
  "mjlab",
  "mujoco",
  "mujoco-warp",
  "warp-lang",
  "torch",
  "numpy",
  "onnxruntime",
)
"""Packages whose versions metrics.json records."""


def _versions() -> dict[str, str | None]:
  """Installed versions of what the rollouts depend on: the harness repeats
  itself digit for digit in one environment (packages and machine), not across
  them (results/README.md, "Evaluation": outcomes near a threshold flip)."""
  from importlib.metadata import PackageNotFoundError, version

  out: dict[str, str | None] = {}
  for package in VERSIONED:
    try:
      out[package] = version(package)
    except PackageNotFoundError:
      out[package] = None
  return out


def _check_policies_load(
  planned: list[tuple[PolicySpec, list[Schedule]]], device: str, seed: int
) -> None:
  """Load every policy into a one-env copy of its task before any rollout, so
  that a wrong file or task stops the run in seconds, not after the rollouts
  of the policies before it (one env per task and clip)."""
  by_env: dict[tuple, list[PolicySpec]] = {}
  for spec, mine in planned:
    by_env.setdefault((spec.task, _clip_file(spec, mine)), []).append(spec)
  for (task, clip), specs in by_env.items():
    env = EvalEnv(task, 1, device, seed, clip=clip)
    try:
      for spec in specs:
        load_policy(spec, env)
    finally:
      env.close()


def _methods(specs: Sequence[PolicySpec]) -> dict[str, list[PolicySpec]]:
  """Specs by name, in order; a name repeats only for per-clip trackers."""
  methods: dict[str, list[PolicySpec]] = {}
  for spec in specs:
    methods.setdefault(spec.name, []).append(spec)
  for name, group in methods.items():
    clips = [s.clip for s in group]
    if len(group) > 1 and (
      None in clips or len({s.task for s in group}) > 1 or len(set(clips)) < len(clips)
    ):
      given = ", ".join(f"{s.task}@{s.clip}" if s.clip else s.task for s in group)
      raise EvalError(
        f"policy name {name!r} given {len(group)} times ({given}): a name may "
        "repeat only for tracking policies of one task, each on its own clip"
      )
  return methods


def _run(
  spec: PolicySpec,
  mine: list[Schedule],
  cfg: ProtocolCfg,
  device: str,
  num_envs: int,
  seed: int,
  progress: bool,
) -> tuple[list[Trial], Rollouts]:
  """The trials of `spec` on its schedules, and its rollouts of them."""
  clip = _clip_file(spec, mine)
  # The plan needs the task's command limits, the env its number of trials.
  trials = plan(mine, cfg, eval_env_cfg(spec.task, 1, seed, clip)[1])
  env = None
  try:
    env = EvalEnv(spec.task, min(num_envs, len(trials)), device, seed, clip=clip)
    policy = load_policy(spec, env, warn=False)  # warned by the check before
    label = spec.name + (f"@{spec.clip}" if spec.clip else "")
    rollouts = run_rollouts(
      env,
      policy,
      [t.spec for t in trials],
      seed,
      cfg.fall_height,
      progress=label if progress else None,
    )
  finally:
    if env is not None:
      env.close()
  return trials, rollouts


def _clip_file(spec: PolicySpec, mine: list[Schedule]) -> Path | None:
  """The clip file a tracking policy plays; None for a velocity policy."""
  return mine[0].clip_file if spec.clip else None


def _schedules_for(spec: PolicySpec, schedules: Sequence[Schedule]) -> list[Schedule]:
  """All schedules for a velocity policy; the windows of its clip for a tracking one."""
  if spec.clip is None:
    return list(schedules)
  mine = [s for s in schedules if s.clip == spec.clip]
  if not mine:
    known = sorted({s.clip for s in schedules if s.clip})
    raise EvalError(
      f"policy {spec.name!r}: no window of a clip {spec.clip!r} to track; clips "
      f"evaluated (--clips, --clip-names): {', '.join(known) or 'none'}"
    )
  files = {s.clip_file for s in mine}
  if None in files or len(files) != 1:
    raise EvalError(
      f"policy {spec.name!r}: clip {spec.clip!r} is not one file: "
      f"{', '.join(sorted(map(str, files)))}"
    )
  return mine


def run_report(
  policies: Sequence[str],
  clips: Path,
  out: Path,
  cfg: ProtocolCfg,
  clip_names: Sequence[str] = (),
  max_windows: int | None = None,
  scripted: bool = True,
  device: str = "cpu",
  num_envs: int = 64,
  seed: int = 0,
  progress: bool = True,
) -> list[Path]:
  """Schedules, rollouts, metrics and report in one call (the CLI's).

  Refuses bad arguments before any rollout: an empty report would replace
  the metrics in `out`, and a bad `out` would surface after the rollouts."""
  if not policies:
    raise EvalError("no --policy given: nothing to evaluate")
  if cfg.seeds < 1 or num_envs < 1:
    raise EvalError(f"--seeds and --num-envs must be >= 1, got {cfg.seeds}, {num_envs}")
  if out.exists() and not out.is_dir():
    raise EvalError(f"--out {out}: exists and is not a directory")
  if not clips.exists():
    raise FileNotFoundError(f"--clips {clips}: no such file or directory")
  for p in policies:
    PolicySpec.parse(p)
  schedules = load_schedules(clips, clip_names, cfg.duration_s, max_windows, scripted)
  metrics = evaluate(policies, schedules, cfg, device, num_envs, seed, progress)
  paths = write_report(metrics, out)
  print(markdown(metrics, []))
  print("wrote " + ", ".join(str(p) for p in paths))
  return paths
