"""One policy's nominal trials of the held-out clip windows, all at once or one
with its style state recorded every step: what the results scripts that look
inside a rollout share."""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.eval import EvalEnv, PolicySpec, ProtocolCfg, load_policy, run_rollouts
from mjlab_psm.eval.env import eval_env_cfg
from mjlab_psm.eval.protocol import Trial, plan
from mjlab_psm.eval.rollout import Rollouts
from mjlab_psm.eval.run import load_schedules
from mjlab_psm.eval.schedules import Schedule
from mjlab_psm.motion import WalkingFilterCfg, load_clip
from mjlab_psm.motion.resample import resample
from mjlab_psm.motion.walking import located_walking_segments
from mjlab_psm.robots import G1
from mjlab_psm.scripts.eval import HELD_OUT
from mjlab_psm.style.state import StyleState

STATE = "psm"  # the StyleState command term of the PSM tasks
NOMINAL = replace(ProtocolCfg(), seeds=1, envelope="none")
"""The harness's protocol reduced to what a nominal trial needs."""


def training_clips(clips: Path) -> list[str]:
  """The names of the CSV clips in `clips` that are not the held-out subject's."""
  return sorted(p.stem for p in clips.glob("*.csv") if p.stem not in HELD_OUT)


def clip_windows(clips: Path, clip: str, kind: str | None = "forward") -> list:
  """The harness's clip windows (10 s schedules) of one clip, of one kind or all."""
  schedules = load_schedules(clips, [clip], 10.0, None, False)
  return [s for s in schedules if kind is None or s.kind == kind]


def policies_args(doc: str) -> tuple[argparse.Namespace, list[PolicySpec]]:
  """The command line `OUT_DIR NAME=TASK:PATH ... [--clips DIR]` of the scripts
  that measure policies on the nominal windows, and its policies."""
  ap = argparse.ArgumentParser(description=doc.split("\n\n")[0])
  ap.add_argument("out", type=Path)
  ap.add_argument("policies", nargs="+", help="NAME=TASK:PATH")
  ap.add_argument("--clips", type=Path, default=Path("../shared/data/lafan1_g1_walk"))
  args = ap.parse_args()
  return args, [PolicySpec.parse(p) for p in args.policies]


def earlier_results(path: Path) -> dict:
  """What an earlier run wrote to `path`, per policy ({} if none): the scripts
  keep it and replace only the policies they measure again."""
  return json.loads(path.read_text()) if path.exists() else {}


def nominal_rollouts(
  spec: PolicySpec, clips: Path
) -> tuple[list[Schedule], list[Trial], Rollouts]:
  """`spec`'s nominal trials of every held-out clip window (one replica, seed
  0), in one batch of envs on the CPU, each beside its window's schedule."""
  schedules = load_schedules(clips, HELD_OUT, NOMINAL.duration_s, None, False)
  limits = eval_env_cfg(spec.task, 1, 0)[1]
  trials = [t for t in plan(schedules, NOMINAL, limits) if t.group == "nominal"]
  env = EvalEnv(spec.task, len(trials), "cpu", 0)
  try:
    policy = load_policy(spec, env, warn=False)
    specs = [t.spec for t in trials]
    rollouts = run_rollouts(env, policy, specs, 0, NOMINAL.fall_height, spec.name)
  finally:
    env.close()
  return schedules, trials, rollouts


def nominal_rollout(
  spec: PolicySpec, schedule, cfg: ProtocolCfg, record: Callable | None = None
) -> tuple[Rollouts, list, StyleState | None]:
  """`spec`'s nominal trial of `schedule` (one env on the CPU), and, where its
  task has a `StyleState`, `record(state)` after each of the state's updates
  (the reset before the first step updates it once more than the steps)."""
  clip = schedule.clip_file if spec.clip else None
  trial = next(
    t
    for t in plan([schedule], cfg, eval_env_cfg(spec.task, 1, 0, clip)[1])
    if t.group == "nominal"
  )
  env = EvalEnv(spec.task, 1, "cpu", 0, clip=clip)
  records, state = [], None
  if record is not None and STATE in env.env.command_manager.active_terms:
    state = env.env.command_manager.get_term(STATE)
    advance = state.compute

    def recorded(*args, **kwargs):
      advance(*args, **kwargs)
      records.append(record(state))

    state.compute = recorded
  try:
    rollouts = run_rollouts(env, load_policy(spec, env), [trial.spec])
  finally:
    env.close()
  return rollouts, records, state


def warmup_steps(cfg: ProtocolCfg = NOMINAL) -> int:
  """Control steps of the trial's warm-up, which the scripts leave out."""
  return round(cfg.warmup_s * CONTROL_FPS)


def window_segment(schedule, steps: int):
  """(first frame, segment) of the walking segment of the schedule's clip
  (50 Hz) that holds its window's `steps` frames."""
  clip = resample(load_clip(schedule.clip_file), CONTROL_FPS)
  for start, seg in located_walking_segments(clip, WalkingFilterCfg(), G1):
    if start <= schedule.start_frame <= start + seg.num_frames - steps:
      return start, seg
  raise SystemExit(f"{schedule.name}: no walking segment holds the window")
