"""`mjlab-psm render`: videos of policies beside the clip on one clip window."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Literal

import tyro

from mjlab_psm.eval.config import RenderCfg
from mjlab_psm.inputs import (
  check_clips,
  check_out_dir,
  check_policy_args,
  check_positive,
  load_mujoco_gl,
  use_device,
)
from mjlab_psm.scripts.eval import HELD_OUT


@dataclass
class Render:
  """Videos of policies beside the clip on one clip window, rendered headless."""

  policy: tyro.conf.UseAppendAction[tuple[str, ...]]
  """NAME=[TASK[@CLIP]:]PATH (.pt, .onnx or 'zero'), as in `eval`: each is rolled out on the window's velocity schedule (its nominal trial in `eval`) and rendered in its own panel beside the clip's kinematic replay."""
  clips: Path
  """Directory of clips (or one clip file) whose walking gives the windows."""
  out: Path
  """Output directory: <window>.mp4, <window>_filmstrip.png (one row per robot) and, with --gif, <window>.gif."""
  clip_names: tuple[str, ...] = HELD_OUT
  """Clip names (file stems) in --clips to use; empty: all."""
  window: str | None = None
  """The window to render by name (as in `eval`'s metrics.json trajectories, for the same --duration-s); default: the first window of --kind."""
  kind: Literal["forward", "lateral", "turn", "accel_decel"] = "forward"
  """The kind of window to render when --window is not given."""
  duration_s: float = 10.0
  """Length of the windows (after the 1 s warm-up, which is not shown)."""
  pushes: bool = False
  """Roll out the disturbed trial instead (eval's push schedule), the pushes marked."""
  push_impulse: float = 40.0
  """Impulse (N s) of the scheduled pushes."""
  device: Literal["cpu", "cuda"] = "cpu"
  """Where the policies run: 'cpu' or 'cuda' (GPU 0); rendering is OpenGL's (MUJOCO_GL=egl, mjlab's default on Linux, or osmesa)."""
  seed: int = 0
  """Seed of the envs' randomisation and resets."""
  render: Annotated[RenderCfg, tyro.conf.OmitArgPrefixes] = field(
    default_factory=RenderCfg
  )


def run(args: Render) -> None:
  device = use_device(args.device)
  check_policy_args("--policy", args.policy)
  check_clips("--clips", args.clips)
  check_out_dir("--out", args.out)
  check_positive("--duration-s", args.duration_s)
  args.render.check()
  load_mujoco_gl()
  from mjlab_psm.eval.config import ProtocolCfg
  from mjlab_psm.eval.render import render_window

  protocol = ProtocolCfg(duration_s=args.duration_s, push_impulse=args.push_impulse)
  paths = render_window(
    args.policy,
    args.clips,
    args.out,
    args.render,
    protocol,
    clip_names=args.clip_names,
    window=args.window,
    kind=args.kind,
    pushes=args.pushes,
    device=device,
    seed=args.seed,
  )
  print("wrote " + ", ".join(str(p) for p in paths))
