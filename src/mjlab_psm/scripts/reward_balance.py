"""`mjlab-psm reward-balance`: a task's reward on the clips' gait beside a policy's."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Literal

from mjlab_psm.inputs import (
  check_at_least,
  check_clips,
  check_policy_file,
  check_positive,
  use_device,
)
from mjlab_psm.scripts import EMPTY_BY_DEFAULT
from mjlab_psm.scripts.eval import HELD_OUT


@dataclass
class RewardBalance:
  """Price the clips' gait in a task's reward, beside a policy's on the same windows."""

  clips: Path
  """A directory of clips (or one clip file) whose walking windows are replayed kinematically, each window's velocity schedule as the command."""
  task: str = "G1-Velocity-PSM"
  """A velocity task (registered); its play config's full-strength weights."""
  policy: Path | None = None
  """A checkpoint (.pt) or ONNX policy of the task to roll out on the same windows (its nominal trial): a positive total difference means the reward prefers the clips' gait."""
  clip_names: tuple[str, ...] = HELD_OUT
  """Clip names (file stems) in --clips to use (walk1_subject2 and walk3_subject2 are the held-out subject's); empty: all."""
  kinds: Annotated[tuple[str, ...], EMPTY_BY_DEFAULT] = ()
  """Window kinds to keep (forward, lateral, turn, accel_decel); empty: all."""
  cleared: bool = False
  """Clear the clips' arm self-contacts first (`data clear-contacts`)."""
  clearance: float = 0.01
  """With --cleared: distance (m) kept between the robot's collision geoms."""
  duration_s: float = 10.0
  """Length of every window."""
  max_windows: int | None = None
  """At most this many windows per clip; default: all."""
  predictor: Path | None = None
  """PSM tasks only: the predictor the style terms run; default: the bundled one (price a policy with the predictor it was trained on)."""
  reward_weight: Annotated[dict[str, float], EMPTY_BY_DEFAULT] = field(
    default_factory=dict
  )
  """Full-strength weights of reward terms by name, as `train --reward-weight` takes them (e.g. `style_arm_swing 1.0`): price a reward before training it."""
  device: Literal["cpu", "cuda"] = "cpu"
  """'cpu' or 'cuda' (GPU 0)."""
  out: Path | None = None
  """Write the result as JSON here."""


def run(args: RewardBalance) -> None:
  device = use_device(args.device)
  check_clips("--clips", args.clips)
  if args.policy is not None:
    check_policy_file("--policy", args.policy)
  check_positive("--duration-s", args.duration_s)
  check_positive("--clearance", args.clearance)
  check_at_least("--max-windows", args.max_windows, 1)
  if args.predictor is not None:
    from mjlab_psm.predictor import load_predictor

    load_predictor(args.predictor)
  from mjlab_psm.eval.balance import (
    balance,
    balance_windows,
    check_velocity_task,
    summary,
    table,
  )
  from mjlab_psm.eval.policies import PolicySpec

  check_velocity_task(args.task)
  if args.reward_weight:  # names checked before the slow work
    from mjlab.tasks.registry import load_env_cfg

    from mjlab_psm.tasks.weights import set_reward_weights

    set_reward_weights(
      load_env_cfg(args.task, play=True), args.task, args.reward_weight
    )
  policy = None
  if args.policy is not None:  # the task and file checked before the slow work
    policy = PolicySpec.parse(f"policy={args.task}:{args.policy}")
  clips, schedules = balance_windows(
    args.clips,
    args.clip_names,
    args.duration_s,
    args.max_windows,
    args.kinds,
    args.clearance if args.cleared else None,
  )
  result = balance(
    args.task, schedules, clips, policy, device, args.predictor, args.reward_weight
  )
  result["clips"] = list(clips)
  result["cleared"] = args.clearance if args.cleared else None
  print(table(result))
  print()
  print(summary(result))
  if args.out is not None:
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1))
    print(f"wrote {args.out}")
