"""Plot what the upper-body DTW figures summarise: the policies' arms on one
held-out clip window, beside the clip's own.

Every policy runs the window's nominal trial of the evaluation protocol (the
clip's velocity schedule after the 1 s warm-up, no pushes; a tracking policy
follows its clip over the same frames), one env on the CPU, and a few arm
joints are drawn against the retargeted clip over the first seconds; for a
PSM policy also its style target (the predictor's forecast from the robot's
own leg history and command, which its reward matches).

  python results/plot_arm_swing.py ../shared/data/lafan1_g1_walk \
    --policy vanilla=G1-Velocity-Vanilla:results/policies/vanilla.pt \
    --policy psm=G1-Velocity-PSM:results/policies/psm.pt \
    --policy tracking=G1-Tracking@walk1_subject2:results/policies/tracking_walk1_subject2.pt \
    --out results/arm_swing_walk1_subject2.png
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.eval import EvalEnv, PolicySpec, ProtocolCfg, load_policy, run_rollouts
from mjlab_psm.eval.env import eval_env_cfg
from mjlab_psm.eval.protocol import plan
from mjlab_psm.eval.rollout import Rollouts
from mjlab_psm.eval.run import load_schedules
from mjlab_psm.robots import G1
from mjlab_psm.style.state import StyleState

JOINTS = (
  "left_shoulder_pitch_joint",
  "right_shoulder_pitch_joint",
  "left_elbow_joint",
  "waist_yaw_joint",
)
STATE = "psm"  # the StyleState command term of the PSM tasks


NOMINAL = replace(ProtocolCfg(), seeds=1, envelope="none")
"""The harness's protocol reduced to what a nominal trial needs."""


def forward_windows(clips: Path, clip: str) -> list:
  """The harness's forward clip windows (10 s schedules) of one clip."""
  schedules = load_schedules(clips, [clip], 10.0, None, False)
  return [s for s in schedules if s.kind == "forward"]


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


def arm_track(
  spec: PolicySpec, schedule, cfg: ProtocolCfg
) -> tuple[np.ndarray, np.ndarray | None]:
  """(T, J) joint angles (robot-spec order) of `spec`'s nominal trial of
  `schedule`, and (T, 17) the style target its task's `StyleState` set at
  each step (None without one), warm-up left out."""
  rollouts, targets, _ = nominal_rollout(
    spec, schedule, cfg, lambda s: s.command[0, : s.layout.num_upper].clone()
  )
  if rollouts.fell[0]:
    print(f"{spec.name}: fell at step {rollouts.fall_step[0]}")
  warm, steps = round(cfg.warmup_s * CONTROL_FPS), rollouts.joint_pos.shape[1]
  # The target in force at a step is the one its previous update set: all
  # but the last update's, the reset's first.
  target = np.stack([t.numpy() for t in targets[-steps - 1 : -1]]) if targets else None
  return rollouts.joint_pos[0, warm:], None if target is None else target[warm:]


def main() -> None:
  ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  ap.add_argument("clips", type=Path, help="directory of clips (or one clip file)")
  ap.add_argument("--clip", default="walk1_subject2", help="clip stem")
  ap.add_argument("--window", type=int, default=0, help="which forward window")
  ap.add_argument("--policy", action="append", required=True, help="as in eval")
  ap.add_argument("--seconds", type=float, default=5.0)
  ap.add_argument("--out", type=Path, required=True)
  args = ap.parse_args()

  schedules = forward_windows(args.clips, args.clip)
  if not 0 <= args.window < len(schedules):
    raise SystemExit(
      f"--window {args.window}: {args.clip} has {len(schedules)} forward windows"
    )
  schedule = schedules[args.window]
  upper = G1.upper_body_joints
  steps = round(args.seconds * CONTROL_FPS)
  t = np.arange(steps) / CONTROL_FPS
  tracks, targets = {}, {}
  for text in args.policy:
    spec = PolicySpec.parse(text)
    q, target = arm_track(spec, schedule, NOMINAL)
    tracks[spec.name] = q[:steps]
    if target is not None:
      targets[spec.name] = target[:steps]

  fig, axes = plt.subplots(len(JOINTS), 1, figsize=(8, 2.0 * len(JOINTS)), sharex=True)
  for ax, joint in zip(axes, JOINTS, strict=True):
    ref = schedule.reference[:steps, upper.index(joint)]
    ax.plot(t[: len(ref)], ref, "k--", lw=2, label=f"clip ({args.clip})")
    for i, (name, q) in enumerate(tracks.items()):
      color = f"C{i}"
      q = q[:, G1.joint_names.index(joint)]
      ax.plot(t[: len(q)], q, color=color, lw=1.4, label=name)
      if name in targets:
        target = targets[name][:, upper.index(joint)]
        ax.plot(t[: len(target)], target, ":", color=color, lw=1.4,
                label=f"{name}'s style target")  # fmt: skip
    ax.set_ylabel(f"{joint.removesuffix('_joint')}\n(rad)", fontsize=8)
    ax.grid(alpha=0.3)
  axes[0].legend(fontsize=7, ncol=3, loc="upper right")
  axes[0].set_title(
    f"{schedule.name}: {schedule.source}, nominal trial (no pushes)", fontsize=9
  )
  axes[-1].set_xlabel("time after the 1 s warm-up (s)")
  fig.tight_layout()
  args.out.parent.mkdir(parents=True, exist_ok=True)
  fig.savefig(args.out, dpi=120)
  print(f"wrote {args.out}")


if __name__ == "__main__":
  main()
