"""What a PSM policy gains by swinging its shoulders more: r_up against
`style_arm_swing` on its own nominal trials, the shoulders' swing scaled.

The policy's nominal trials of the held-out clip windows run once (one batch
of envs on the CPU), recording every step the upper body, the target r_up
reads and the commanded speed. Offline, the shoulders' pitch is scaled about
its centred 1 s mean by each factor k; the forecast reads no arm, so r_up's
target stays what it was and both rewards are recomputed exactly (the legs'
response to heavier swinging aside). The factor that maximises 1.5 r_up + w
r_swing is where the reward pulls the policy's swing.

  python results/swing_tradeoff.py ../shared/data/lafan1_g1_walk \
    --policy results/policies/in_progress/psm_sources_850.pt [--predictor FILE] [--json OUT]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import torch
from nominal_trial import NOMINAL, STATE, warmup_steps

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.eval import EvalEnv, PolicySpec, load_policy, run_rollouts
from mjlab_psm.eval.env import eval_env_cfg
from mjlab_psm.eval.protocol import plan
from mjlab_psm.eval.run import load_schedules
from mjlab_psm.scripts.eval import HELD_OUT
from mjlab_psm.style.kernels import joint_sigmas, pose_kernel
from mjlab_psm.style.rewards import HumanSwing

TASK = "G1-Velocity-PSM"
FACTORS = (0.5, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0)
WEIGHTS = (0.5, 1.0, 2.0)
"""Weights of `style_arm_swing` to price (r_up at its default 1.5)."""


def record_trials(
  policy: Path, clips: Path, predictor: Path | None
) -> dict[str, torch.Tensor]:
  """(T, N, ...) upper body, r_up's target, forecast validity and commanded
  speed of every nominal trial, each step, warm-up and falls dropped (NaN)."""
  schedules = load_schedules(clips, HELD_OUT, NOMINAL.duration_s, None, False)
  trials = [
    t
    for t in plan(schedules, NOMINAL, eval_env_cfg(TASK, 1, 0)[1])
    if t.group == "nominal"
  ]
  specs = [t.spec for t in trials]
  if len({s.steps for s in specs}) != 1:
    raise SystemExit("the trials differ in length: the batch order would not be theirs")
  env = EvalEnv(TASK, len(trials), "cpu", 0, predictor=predictor)
  state = env.env.command_manager.get_term(STATE)
  upper = state.reads.upper_joint_ids
  twist = env.env.command_manager.get_term(state.cfg.twist_command_name)
  rows, advance = [], state.compute

  def recorded(*args, **kwargs):  # before the update: what this step's r_up read
    rows.append(
      (
        state.robot.data.joint_pos[:, upper].clone(),
        state.command[:, : state.layout.num_upper].clone(),
        state.buffers.forecast_valid.clone(),
        torch.linalg.norm(twist.vel_command_b[:, :2], dim=-1),
      )
    )
    advance(*args, **kwargs)

  state.compute = recorded
  try:
    rollouts = run_rollouts(
      env, load_policy(PolicySpec.parse(f"p={TASK}:{policy}"), env), specs
    )
    names = [state.layout.target_names[i] for i in range(state.layout.num_upper)]
  finally:
    env.close()
  q, target, valid, speed = (torch.stack(x) for x in zip(*rows, strict=True))
  t = torch.arange(q.shape[0])[:, None]
  fall = torch.as_tensor(np.where(rollouts.fell, rollouts.fall_step, q.shape[0]))
  keep = (t >= warmup_steps()) & (t < fall[None]) & valid
  return {"q": q, "target": target, "keep": keep, "speed": speed, "names": names}


def scaled(q: torch.Tensor, joints: list[int], k: float) -> torch.Tensor:
  """`q` with `joints` scaled by `k` about their centred 1 s moving mean."""
  w = round(CONTROL_FPS)
  x = q[:, :, joints].permute(1, 2, 0)  # (N, J, T)
  mean = torch.nn.functional.avg_pool1d(x, w, 1, w // 2, count_include_pad=False)
  mean = mean[..., : x.shape[-1]]
  out = q.clone()
  out[:, :, joints] = (mean + k * (x - mean)).permute(2, 0, 1)
  return out


def rewards(rec: dict, k: float, sigma: dict, swing: HumanSwing, swing_sigma: float):
  """Mean r_up and r_swing over the kept steps with the shoulders scaled by k."""
  names = rec["names"]
  joints = [names.index(j) for j in swing.joints]
  q = scaled(rec["q"], joints, k)
  r_up = pose_kernel(q, rec["target"], torch.tensor(joint_sigmas(sigma, names)))
  w = round(swing.window_s * CONTROL_FPS)
  std = q[:, :, joints].unfold(0, w, 1).std(-1)  # (T - w + 1, N, J)
  r_swing = swing.reward(std, rec["speed"][w - 1 :], swing_sigma)
  keep = rec["keep"]
  return float(r_up[keep].mean()), float(r_swing[keep[w - 1 :]].mean())


def main() -> None:
  ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  ap.add_argument("clips", type=Path)
  ap.add_argument("--policy", type=Path, required=True)
  ap.add_argument(
    "--predictor",
    type=Path,
    default=None,
    help="the policy's; default: the bundled one",
  )
  ap.add_argument("--json", type=Path, default=None)
  args = ap.parse_args()
  from mjlab.tasks.registry import load_env_cfg

  cfg = load_env_cfg(TASK, play=True).rewards
  up, swing = cfg["style_upper_body"], cfg["style_arm_swing"]
  rec = record_trials(args.policy, args.clips, args.predictor)
  rows = {
    k: rewards(rec, k, up.params["sigma"], swing.params["swing"], swing.params["sigma"])
    for k in FACTORS
  }
  print(f"{args.policy}: shoulders' swing scaled by k, mean r_up and r_swing")
  for k, (r_up, r_swing) in rows.items():
    totals = ", ".join(
      f"w {w:g}: {up.weight * r_up + w * r_swing:.3f}" for w in WEIGHTS
    )
    print(
      f"  k {k:<4g} r_up {r_up:.3f}  r_swing {r_swing:.3f}  1.5 r_up + w r_swing: {totals}"
    )
  for w in WEIGHTS:
    best = max(rows, key=lambda k: up.weight * rows[k][0] + w * rows[k][1])
    print(f"  weight {w:g}: the reward is highest at k = {best:g}")
  if args.json is not None:
    out = {"policy": str(args.policy), "factors": {str(k): v for k, v in rows.items()}}
    args.json.write_text(json.dumps(out, indent=1))
    print(f"wrote {args.json}")


if __name__ == "__main__":
  main()
