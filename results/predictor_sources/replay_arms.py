"""The upper-body reward on the clips' own arms against arms held at the
default pose, under a predictor: which the reward pays more, and per joint why.

Each walking segment of the clips (its first 10 s, segments of 4 s or more)
is replayed kinematically in G1-Velocity-PSM (one env, Warp's CPU backend),
its own twist as the command, twice: with the clip's arms, and with the upper
body frozen at the robot's default pose; the legs and the forecast are the
same in both (the predictor reads no arm). Per segment the mean `style_upper_body`
value (r_up, weight 1), per joint the mean (q - target)^2 / sigma^2 that
r_up = exp(-mean over joints) is made of, and kernels over trailing 1 s
windows that r_up could use instead (`window_kernels`), the task's
`style_arm_swing` term, and per joint the 1 s swing (std) of the clip and of
the forecast: which pays a human's arm swing more than none.

  python results/predictor_sources/replay_arms.py ../shared/data/lafan1_g1_walk \
    --clip-names walk1_subject2 walk3_subject2 [--predictor FILE] [--json OUT]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import torch
from mjlab.envs import ManagerBasedRlEnv
from mjlab.tasks.registry import load_env_cfg

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.eval.replay import ClipReplay
from mjlab_psm.features.offline import command_twist
from mjlab_psm.motion import WalkingFilterCfg, load_clips, walking_segments
from mjlab_psm.robots import G1
from mjlab_psm.style.config import use_predictor
from mjlab_psm.style.kernels import joint_sigmas

TASK = "G1-Velocity-PSM"
MODES = ("clip", "frozen")
AMPLITUDE_SIGMA = 0.1
"""Kernel width (rad) of the swing-amplitude difference in `window_kernels`."""
KERNELS = ("swing", "posture", "amplitude", "style_arm_swing")
"""`window_kernels`, then the task's `style_arm_swing` term."""


def window_kernels(q: torch.Tensor, target: torch.Tensor, sigma: torch.Tensor) -> dict:
  """Mean over trailing 1 s windows of kernels r_up could use instead
  (exp of minus the joints' mean squared, sigma-scaled difference): of the
  latest angle minus the window mean (`swing`), of the window means
  (`posture`), and of the window std (`amplitude`, sigma AMPLITUDE_SIGMA)."""
  w = round(CONTROL_FPS)
  qw, tw = q.unfold(0, w, 1), target.unfold(0, w, 1)  # (T - w + 1, J, w)

  def kernel(diff: torch.Tensor, scale) -> float:
    return float(torch.exp(-((diff / scale) ** 2).mean(-1)).mean())

  swing = (qw[..., -1] - qw.mean(-1)) - (tw[..., -1] - tw.mean(-1))
  return {
    "swing": kernel(swing, sigma),
    "posture": kernel(qw.mean(-1) - tw.mean(-1), sigma),
    "amplitude": kernel(qw.std(-1) - tw.std(-1), AMPLITUDE_SIGMA),
  }


def swing_stds(q: torch.Tensor, target: torch.Tensor) -> dict[str, np.ndarray]:
  """Per joint the mean std over trailing 1 s windows of the angles and of
  the targets: how much each swings."""
  w = round(CONTROL_FPS)
  return {
    "angle": q.unfold(0, w, 1).std(-1).mean(0).numpy(),
    "target": target.unfold(0, w, 1).std(-1).mean(0).numpy(),
  }


def replay(env, seg, frozen: bool) -> tuple[float, np.ndarray, dict, dict]:
  """Mean r_up over the segment's valid steps, per joint the mean
  (q - target)^2 / sigma^2, the `window_kernels` and `style_arm_swing`'s
  mean over its full windows, and the `swing_stds`."""
  state = env.command_manager.get_term("psm")
  term = env.reward_manager.get_term_cfg("style_upper_body")
  arm_swing = env.reward_manager.get_term_cfg("style_arm_swing")
  command = env.command_manager.get_term(state.cfg.twist_command_name).vel_command_b
  upper = list(state.layout.upper_body_joint_ids)
  names = list(state.layout.target_names[: len(upper)])
  sigma = torch.tensor(joint_sigmas(term.params["sigma"], names))
  default = state.robot.data.default_joint_pos[0, state.reads.joint_ids]
  rep, twist = ClipReplay(env, seg, G1), command_twist(seg)
  state.reset(torch.arange(1))
  arm_swing.func.reset()
  rewards, swings, qs, targets = [], [], [], []
  for t in range(seg.num_frames):
    q = rep.joint_pos[t].clone()
    if frozen:
      q[upper] = default[upper]
    rep.write(t, joint_pos=q)
    if state.buffers.forecast_valid[0]:
      rewards.append(term.func(env, **term.params)[0].item())
      swing = arm_swing.func(env, **arm_swing.params)[0].item()
      if arm_swing.func.filled[0] >= arm_swing.func.window:
        swings.append(swing)
      qs.append(q[upper].clone())
      targets.append(state.command[0, : len(upper)].clone())
    command[:] = twist[t]
    state.compute(dt=env.step_dt)
  q, target = torch.stack(qs), torch.stack(targets)
  errors = (((q - target) / sigma) ** 2).mean(0).numpy()
  kernels = window_kernels(q, target, sigma) | {
    "style_arm_swing": float(np.mean(swings))
  }
  return float(np.mean(rewards)), errors, kernels, swing_stds(q, target)


def main() -> None:
  ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  ap.add_argument("clips", type=Path)
  ap.add_argument("--clip-names", nargs="+", required=True)
  ap.add_argument(
    "--predictor", type=Path, default=None, help="default: the bundled one"
  )
  ap.add_argument("--json", type=Path, default=None)
  args = ap.parse_args()
  cfg = load_env_cfg(TASK, play=True)
  cfg.scene.num_envs = 1
  cfg.events.pop("push_robot", None)
  if args.predictor is not None:
    use_predictor(cfg, TASK, args.predictor)
  env = ManagerBasedRlEnv(cfg, device="cpu")
  env.reset()
  state = env.command_manager.get_term("psm")
  names = list(state.layout.target_names[: len(state.layout.upper_body_joint_ids)])
  segments, errors, stds = [], {m: [] for m in MODES}, []
  try:
    for clip in load_clips(args.clips, names=tuple(args.clip_names)):
      for k, seg in enumerate(walking_segments(clip, WalkingFilterCfg())):
        if seg.num_frames < round(4 * CONTROL_FPS):
          continue
        seg = seg.segment(0, min(seg.num_frames, round(10 * CONTROL_FPS)))
        row = {"clip": clip.name, "segment": k, "frames": seg.num_frames}
        for mode in MODES:
          row[mode], e, row[f"{mode}_kernels"], std = replay(env, seg, mode == "frozen")
          errors[mode].append(e)
          if mode == "clip":
            stds.append(std)
        segments.append(row)
        print(
          f"{clip.name} segment {k}: r_up clip {row['clip']:.3f}, frozen {row['frozen']:.3f}"
        )
  finally:
    env.close()
  result = {
    "predictor": str(args.predictor or state.predictor_record["file"]),
    "segments": segments,
    "mean": {m: float(np.mean([s[m] for s in segments])) for m in MODES},
    "clip_wins": int(sum(s["clip"] > s["frozen"] for s in segments)),
    "kernels": {
      k: {
        "mean": {
          m: float(np.mean([s[f"{m}_kernels"][k] for s in segments])) for m in MODES
        },
        "clip_wins": int(
          sum(s["clip_kernels"][k] > s["frozen_kernels"][k] for s in segments)
        ),
      }
      for k in KERNELS
    },
    "joint_error": {
      m: dict(zip(names, np.mean(errors[m], 0).round(3).tolist(), strict=True))
      for m in MODES
    },
    "swing_std": {
      k: dict(
        zip(names, np.mean([s[k] for s in stds], 0).round(4).tolist(), strict=True)
      )
      for k in ("angle", "target")
    },
  }
  print(
    f"{result['predictor']}: mean r_up clip {result['mean']['clip']:.3f}, frozen "
    f"{result['mean']['frozen']:.3f}; the clip wins {result['clip_wins']} of {len(segments)}"
  )
  for k, v in result["kernels"].items():
    print(
      f"  1 s {k} kernel: clip {v['mean']['clip']:.3f}, frozen "
      f"{v['mean']['frozen']:.3f}; the clip wins {v['clip_wins']}"
    )
  for j in names:
    e = [result["joint_error"][m][j] for m in MODES]
    print(f"  {j:28s} (q - target)^2 / sigma^2: clip {e[0]:.2f}, frozen {e[1]:.2f}")
  for j in names:
    a, t = (result["swing_std"][k][j] for k in ("angle", "target"))
    print(f"  {j:28s} 1 s swing std: clip {a:.3f}, forecast {t:.3f}")
  if args.json is not None:
    args.json.write_text(json.dumps(result, indent=1))
    print(f"wrote {args.json}")


if __name__ == "__main__":
  main()
