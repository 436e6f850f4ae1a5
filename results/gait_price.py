"""What r_loco charges a human gait: each reward term on a held-out clip
replayed kinematically, beside the policies walking the same window.

The clip's window (the harness's first forward window of `--clip`) is
written into G1-Velocity-PSM's robot frame by frame (`ClipReplay`: pose,
joint velocities, forward kinematics, sensors; no physics), with the twist
command set to the window's schedule, and every reward term is evaluated as
mjlab's reward manager does (weight x value, per second). The policies run
the harness's nominal trial of the same window in the same task (Vanilla's
policy too: the two tasks share the observation interface), and the table
gives each term's mean over the window's 10 s. A term that pays the clip much
less than the policies is one that holds the policies' gait away from the
human one; the style rows below them are what PSM's matching rewards pay for
it (the style target there is the forecast on the clip's own legs). Terms of
the action (action rate) are left out of the replay, and contact terms (slip,
landing, swing height) are only as good as the replay's contacts (no ground
forces).

  python results/gait_price.py ../shared/data/lafan1_g1_walk \
    --policy vanilla=results/policies/vanilla.pt --policy psm=results/policies/psm.pt
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch
from forecast_inputs import window_segment
from plot_arm_swing import NOMINAL, forward_windows, nominal_rollout

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.eval import PolicySpec, ProtocolCfg
from mjlab_psm.eval.env import EvalEnv
from mjlab_psm.eval.replay import ClipReplay
from mjlab_psm.robots import G1

TASK = "G1-Velocity-PSM"
ACTION_TERMS = ("action_rate_l2",)


def step_rewards(env) -> dict[str, float]:
  """{term: weight x value} of env 0's last reward computation."""
  return {n: v[0] for n, v in env.reward_manager.get_active_iterable_terms(0)}


def replay_rewards(schedule, steps: int) -> list[dict[str, float]]:
  """Per-step rewards of the clip's own motion over the window."""
  start, seg = window_segment(schedule, steps)
  first = schedule.start_frame - start
  env = EvalEnv(TASK, 1, "cpu", 0)
  try:
    env.env.reset()
    rep, mj = ClipReplay(env.env, seg, G1), env.env
    twist = torch.as_tensor(schedule.twist, dtype=torch.float32)
    rows = []
    for k in range(steps):
      rep.write(first + k)
      mj.sim.sense()
      mj.scene.update(dt=mj.step_dt)
      env.set_command(twist[k : k + 1])
      mj.common_step_counter += 1  # as env.step does: per-step caches refresh
      mj.reward_manager.compute(dt=mj.step_dt)
      rows.append(step_rewards(mj))
      mj.command_manager.compute(dt=mj.step_dt)  # the style state's history
    return rows
  finally:
    env.close()


def policy_rewards(policy: str, schedule, cfg: ProtocolCfg) -> list[dict]:
  """Per-step rewards of a policy's nominal trial, warm-up left out."""
  spec = PolicySpec.parse(f"p={TASK}:{policy}")
  rollouts, records, _ = nominal_rollout(
    spec, schedule, cfg, lambda s: step_rewards(s._env)
  )
  if rollouts.fell[0]:
    raise SystemExit(f"{policy}: fell at step {rollouts.fall_step[0]}")
  steps, warm = rollouts.joint_pos.shape[1], round(cfg.warmup_s * CONTROL_FPS)
  return records[-steps:][warm:]


def main() -> None:
  ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  ap.add_argument("clips", type=Path)
  ap.add_argument("--clip", default="walk1_subject2")
  ap.add_argument("--policy", action="append", required=True, help="NAME=CHECKPOINT")
  args = ap.parse_args()

  schedule = forward_windows(args.clips, args.clip)[0]
  columns = {}
  for item in args.policy:
    name, path = item.split("=", 1)
    columns[name] = policy_rewards(path, schedule, NOMINAL)
  steps = min(len(c) for c in columns.values())
  columns = {"clip (replay)": replay_rewards(schedule, steps), **columns}
  # r_loco first, then what the style terms pay for the same motion (the
  # replay's style target is the forecast on the clip's own legs).
  terms = sorted(columns["clip (replay)"][0], key=lambda t: t.startswith("style_"))
  print(f"{schedule.name}, {steps} steps; mean weight x value per second\n")
  print("| term | " + " | ".join(columns) + " |")
  print("| --- |" + " --- |" * len(columns))
  for term in terms:
    means = [np.mean([r[term] for r in rows[:steps]]) for rows in columns.values()]
    if term in ACTION_TERMS:
      means[0] = np.nan
    print(f"| {term} | " + " | ".join(f"{m:.3f}" for m in means) + " |")


if __name__ == "__main__":
  main()
