"""Reward balance: does a velocity task's reward pay the clips' gait more than a policy's?

Every clip window (`clip_schedules`) is replayed kinematically in the task
(`ClipReplay`: pose, joint velocities, kinematics, sensors; no physics) with
the velocity command set to the window's schedule, the style state advanced
as in an env step, and every reward term evaluated as mjlab's reward manager
does: weight x value, a rate per second. A policy, if given, runs the
harness's nominal trial of each window in the same task (the 1 s warm-up
left out, frames from a fall on dropped). A term that pays the clip much
less than the policy holds the policy's gait away from the human one.

Terms of the action (`ACTION_TERMS`) have no replay value: they are left out
of both totals and reported for the policy alone. Contact terms (slip,
landing, swing height) are only as good as a kinematic replay's contacts (no
ground forces). The replay starts `preroll_s` before each window (as far as
its clip allows) so that the style state has a full history when the window
starts.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.eval.env import EvalEnv, EvalError, tracks_clip
from mjlab_psm.eval.policies import PolicySpec, load_policy
from mjlab_psm.eval.protocol import ProtocolCfg, plan
from mjlab_psm.eval.replay import ClipReplay
from mjlab_psm.eval.rollout import run_rollouts
from mjlab_psm.eval.schedules import KINDS, Schedule, clip_schedules
from mjlab_psm.motion.clearance import ClearanceCfg, clear_self_contacts
from mjlab_psm.motion.clip import Clip
from mjlab_psm.motion.load import load_clips
from mjlab_psm.motion.resample import resample
from mjlab_psm.robots import G1, RobotSpec

ACTION_TERMS = ("action_rate_l2", "action_acc_l2")
"""Reward terms of the action alone, which a kinematic replay cannot have."""


@dataclass(frozen=True)
class TermRates:
  """Per-window mean of every reward term (weight x value per second)."""

  terms: tuple[str, ...]
  rates: np.ndarray
  """(W, K) one row per window, `terms` order."""
  fell: np.ndarray
  """(W,) whether the trajectory fell (always False for a replay)."""


def _step_rewards(env) -> torch.Tensor:
  """(N, K) weight x value of each term at the manager's last `compute`.

  mjlab keeps these per env only in the manager's `_step_reward` (its
  `get_active_iterable_terms` reads one env of it at a time)."""
  return env.reward_manager._step_reward.clone()


def replay_rates(
  task: str,
  schedules: Sequence[Schedule],
  clips: dict[str, Clip],
  device: str = "cpu",
  preroll_s: float = 1.0,
  robot: RobotSpec = G1,
  predictor: Path | None = None,
  reward_weights: Mapping[str, float] | None = None,
) -> TermRates:
  """Every reward term's rate on the clips' own motion, one env per window.

  `clips` maps a schedule's `clip` to that clip at the control rate (the
  frames its `start_frame` counts)."""
  names = sorted({s.clip for s in schedules})
  env = EvalEnv(
    task,
    len(schedules),
    device,
    0,
    robot,
    predictor=predictor,
    reward_weights=reward_weights,
  )
  try:
    mj = env.env
    mj.reset()
    rep = ClipReplay(mj, [clips[n] for n in names], robot)
    pre = round(preroll_s * CONTROL_FPS)
    steps = len(schedules[0].twist)
    frames, twists = [], []
    for s in schedules:
      if len(s.twist) != steps:
        raise EvalError("reward balance needs windows of one length")
      first = max(s.start_frame - pre, 0)
      k = np.arange(first, s.start_frame + steps)
      # Pad the pre-roll at a clip's start by holding its first frame.
      k = np.concatenate([np.full(pre - (s.start_frame - first), first), k])
      frames.append(k + rep.first_frame(names.index(s.clip)))
      twists.append(np.concatenate([np.repeat(s.twist[:1], pre, 0), s.twist]))
    frames = torch.as_tensor(np.stack(frames), device=mj.device)
    twists = torch.as_tensor(np.stack(twists), dtype=torch.float32, device=mj.device)
    rows = []
    for k in tqdm(range(pre + steps), desc="replay", unit="step"):
      rep.write(frames[:, k])
      mj.sim.sense()
      mj.scene.update(dt=mj.step_dt)
      env.set_command(twists[:, k])
      mj.common_step_counter += 1  # as env.step does: per-step caches refresh
      mj.reward_manager.compute(dt=mj.step_dt)
      if k >= pre:
        rows.append(_step_rewards(mj))
      mj.command_manager.compute(dt=mj.step_dt)  # the style state's history
    terms = tuple(mj.reward_manager.active_terms)
  finally:
    env.close()
  rates = torch.stack(rows).mean(0).cpu().numpy().astype(np.float64)
  return TermRates(terms, rates, np.zeros(len(schedules), dtype=bool))


def policy_rates(
  spec: PolicySpec,
  schedules: Sequence[Schedule],
  device: str = "cpu",
  protocol: ProtocolCfg | None = None,
  predictor: Path | None = None,
  reward_weights: Mapping[str, float] | None = None,
  stochastic: bool = False,
  seed: int = 0,
) -> TermRates:
  """Every reward term's rate on a policy's nominal trials of the windows, in
  its task (`spec.task`); `stochastic` samples its actions as training does,
  from torch's generator as the env's `seed` leaves it."""
  cfg = replace(protocol or ProtocolCfg(), seeds=1, envelope="none")
  env = EvalEnv(
    spec.task,
    len(schedules),
    device,
    seed,
    predictor=predictor,
    reward_weights=reward_weights,
  )
  try:
    trials = [t for t in plan(schedules, cfg, env.limits) if t.group == "nominal"]
    policy = load_policy(spec, env, stochastic=stochastic)
    manager, rows = env.env.reward_manager, []
    compute = manager.compute

    def recorded(dt: float) -> torch.Tensor:
      out = compute(dt)
      rows.append(_step_rewards(env.env))
      return out

    manager.compute = recorded
    rollouts = run_rollouts(env, policy, [t.spec for t in trials], progress="policy")
    terms = tuple(manager.active_terms)
  finally:
    env.close()
  warm = round(cfg.warmup_s * CONTROL_FPS)
  steps = torch.stack(rows)[warm:].cpu().numpy().astype(np.float64)  # (T, W, K)
  t = np.arange(steps.shape[0])[:, None]
  fall = np.where(rollouts.fell, rollouts.fall_step - warm, steps.shape[0])
  keep = (t < fall[None, :]).astype(np.float64)  # (T, W)
  count = keep.sum(0)
  rates = (steps * keep[..., None]).sum(0) / np.maximum(count, 1)[:, None]
  rates[count == 0] = np.nan
  return TermRates(terms, rates, rollouts.fell.copy())


def check_velocity_task(task: str) -> None:
  """Refuse, with the reason, a task whose command a clip's schedule cannot set."""
  if tracks_clip(task):  # and refuses an unknown task
    raise EvalError(
      f"task {task!r} tracks a clip; reward-balance prices velocity tasks, whose "
      "command a clip's schedule can set"
    )


def balance_windows(
  source: Path,
  names: Sequence[str],
  duration_s: float,
  max_windows: int | None,
  kinds: Sequence[str] = (),
  clearance: float | None = None,
) -> tuple[dict[str, Clip], list[Schedule]]:
  """The clips of `source` (a directory, only `names` if given, or one clip)
  at the control rate by name, cleared of self-contacts by `clearance` (m)
  if given, and their walking windows of `kinds` (all if empty)."""
  bad = sorted(set(kinds) - set(KINDS))
  if bad:
    raise ValueError(f"--kinds: unknown {bad}; known: {', '.join(KINDS)}")
  clips = load_clips(source, names=() if source.is_file() else tuple(names))
  if clearance is not None:
    cfg = ClearanceCfg(clearance=clearance)
    clips = [clear_self_contacts(c, G1, cfg)[0] for c in clips]
  schedules = clip_schedules(clips, duration_s, max_windows)
  if kinds:
    schedules = [s for s in schedules if s.kind in kinds]
  if not schedules:
    raise EvalError(
      f"no {'/'.join(kinds) or 'walking'} window of {duration_s:g} s in "
      f"{', '.join(c.name for c in clips)}"
    )
  return {c.name: resample(c, CONTROL_FPS) for c in clips}, schedules


def balance(
  task: str,
  schedules: Sequence[Schedule],
  clips: dict[str, Clip],
  policy: PolicySpec | None = None,
  device: str = "cpu",
  predictor: Path | None = None,
  reward_weights: Mapping[str, float] | None = None,
) -> dict:
  """The reward balance as a JSON-able dict (module doc): per window, and
  pooled over every window, each kind of window and each clip. The policy
  (of `task`) runs first, so that a file of another task stops it at once.
  `reward_weights` sets terms' full-strength weights by name, so that a
  reward can be priced before it is trained."""
  check_velocity_task(task)
  if policy is not None and policy.task != task:
    raise EvalError(f"policy of task {policy.task!r} given to price {task!r}")
  if not schedules:
    raise EvalError("reward balance: no clip windows to replay")
  run = None
  if policy is not None:
    run = policy_rates(
      policy, schedules, device, predictor=predictor, reward_weights=reward_weights
    )
  replay = replay_rates(
    task, schedules, clips, device, predictor=predictor, reward_weights=reward_weights
  )
  groups = {"all": np.ones(len(schedules), dtype=bool)}
  for kind in KINDS:
    groups[kind] = np.array([s.kind == kind for s in schedules])
  for name in sorted({s.clip for s in schedules}):
    groups[name] = np.array([s.clip == name for s in schedules])
  return {
    "task": task,
    "policy": None if policy is None else str(policy.path),
    "predictor": None if predictor is None else str(predictor),
    "reward_weights": dict(reward_weights or {}),
    "excluded_terms": [t for t in replay.terms if t in ACTION_TERMS],
    "windows": [
      {
        "name": s.name,
        "kind": s.kind,
        "clip": s.clip,
        "clip_rates": _rates(replay, [i]),
        **({} if run is None else {"policy_rates": _rates(run, [i])}),
        **({} if run is None else {"policy_fell": bool(run.fell[i])}),
      }
      for i, s in enumerate(schedules)
    ],
    "groups": {
      name: _group(replay, run, np.flatnonzero(mask))
      for name, mask in groups.items()
      if mask.any()
    },
  }


def _rates(r: TermRates, rows) -> dict[str, float | None]:
  """{term: mean rate over `rows`} (None where no row has a value)."""
  out = {}
  for j, term in enumerate(r.terms):
    x = r.rates[rows, j]
    x = x[np.isfinite(x)]
    out[term] = float(x.mean()) if x.size else None
  return out


def _total(rates: dict[str, float | None]) -> float | None:
  values = [v for t, v in rates.items() if t not in ACTION_TERMS]
  return None if any(v is None for v in values) else float(sum(values))


def _group(replay: TermRates, run: TermRates | None, rows: np.ndarray) -> dict:
  clip = _rates(replay, rows)
  out = {"windows": int(len(rows)), "clip_rates": clip, "clip_total": _total(clip)}
  if run is not None:
    pol = _rates(run, rows)
    out.update(
      policy_rates=pol,
      policy_total=_total(pol),
      policy_falls=int(run.fell[rows].sum()),
    )
    if out["clip_total"] is not None and out["policy_total"] is not None:
      out["difference"] = out["clip_total"] - out["policy_total"]
  return out


def table(result: dict, group: str = "all") -> str:
  """Markdown: each term's rate for the clip (and policy) in one group."""
  g = result["groups"][group]
  pol = g.get("policy_rates")
  head = "| term | clip (replay) |" + (" policy | clip - policy |" if pol else "")
  lines = [
    f"{group}: {g['windows']} windows; mean weight x value per second",
    "",
    head,
    "|" + " --- |" * (4 if pol else 2),
  ]

  def cell(v: float | None) -> str:
    return "n/a" if v is None else f"{v:.3f}"

  for term, c in g["clip_rates"].items():
    if term in ACTION_TERMS:
      c = None
    row = f"| {term} | {cell(c)} |"
    if pol:
      p = pol[term]
      diff = None if c is None or p is None else c - p
      row += f" {cell(p)} | {cell(diff)} |"
    lines.append(row)
  total = f"| **total** (no action terms) | {cell(g['clip_total'])} |"
  if pol:
    total += f" {cell(g['policy_total'])} | **{cell(g.get('difference'))}** |"
  lines.append(total)
  if pol and g["policy_falls"]:
    lines.append(f"\nThe policy fell in {g['policy_falls']} of {g['windows']} windows.")
  return "\n".join(lines)


def summary(result: dict) -> str:
  """Markdown: the totals of every group, one row each."""
  has_policy = result["policy"] is not None
  lines = [
    "| windows | n | clip total |"
    + (" policy total | clip - policy |" if has_policy else ""),
    "|" + " --- |" * (5 if has_policy else 3),
  ]
  for name, g in result["groups"].items():
    row = f"| {name} | {g['windows']} | {g['clip_total']:.3f} |"
    if has_policy:
      row += f" {g['policy_total']:.3f} | {g.get('difference', float('nan')):+.3f} |"
    lines.append(row)
  return "\n".join(lines)
