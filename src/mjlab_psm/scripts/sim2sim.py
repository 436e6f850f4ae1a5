"""`mjlab-psm sim2sim`: exported ONNX policies in plain MuJoCo, beside `mjlab-psm eval`."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Literal

import tyro

from mjlab_psm.deploy.config import Sim2SimCfg
from mjlab_psm.inputs import (
  check_at_least,
  check_clips,
  check_out_dir,
  check_positive,
  load_mujoco_gl,
)
from mjlab_psm.scripts.eval import HELD_OUT


@dataclass
class Sim2Sim:
  """Run exported ONNX policies in plain MuJoCo (mj_step): the deploy check.

  Only the ONNX file describes the policy (joints, PD gains, default pose,
  action scale, observation terms); the robot is mjlab's G1 in the task's
  scene. With --clips it runs eval's schedules and pushes and measures them as
  `mjlab-psm eval` does; without, one constant --command. docs/deploy.md is
  the deployment contract."""

  policy: tyro.conf.UseAppendAction[tuple[str, ...]]
  """[NAME=]PATH of an exported ONNX policy (without NAME, the file stem names it); repeat for several."""
  out: Path
  """Output directory: metrics.json, report.md and, with --video, MP4s and filmstrips."""
  clips: Path | None = None
  """Run eval's schedules: the walking windows of these clips (a directory or one clip file) and eval's scripted schedules; without it, one constant --command."""
  clip_names: tuple[str, ...] = HELD_OUT
  """Clip names (file stems) in --clips to use (the held-out clips); empty: all."""
  kind: Literal["forward", "lateral", "turn", "accel_decel"] | None = None
  """Only the schedules of this kind; none given: every kind."""
  max_windows: int | None = None
  """At most this many windows per clip; none given: all."""
  scripted: bool = True
  """With --clips, also run eval's scripted schedules (forward, lateral, turns, accel-decel)."""
  command: tuple[float, float, float] = (0.5, 0.0, 0.0)
  """Without --clips: the command (vx m/s, vy m/s, wz rad/s, yaw frame), reached by a ramp over the warm-up."""
  duration_s: float = 10.0
  """Length of every schedule after the 1 s warm-up."""
  pushes: bool = True
  """Also run every schedule under eval's push schedule (pushes of --push-impulse and a kick), and the push envelope (--envelope)."""
  push_impulse: float = 40.0
  """Impulse (N s) of the scheduled pushes (1.2 m/s on the G1)."""
  envelope: Literal["full", "small", "none"] = "full"
  """Push envelope with --pushes: 8 directions x 5 impulses, 2 x 2, or none."""
  seeds: int = 1
  """Replicas of every trajectory: without --noise they are identical."""
  settings: Annotated[Sim2SimCfg, tyro.conf.arg(name="")] = field(
    default_factory=Sim2SimCfg
  )
  eval_metrics: tyro.conf.UseAppendAction[tuple[str, ...]] = ()
  """An `mjlab-psm eval` metrics.json to set beside the MuJoCo figures: PATH (its policies matched by name) or NAME=PATH[:ENTRY] (its policy ENTRY, default NAME, beside policy NAME); repeat for several."""
  video: bool = False
  """Render the first schedule's trials (nominal and disturbed) beside its clip: MP4 and filmstrip (needs MUJOCO_GL=egl or osmesa without a display)."""
  viewer: bool = False
  """Show every trajectory in MuJoCo's passive viewer as it runs, in real time (needs a display)."""


def run(cfg: Sim2Sim) -> None:
  """Refuse bad input before anything is built or written (the policy files
  too, which reading imports no mjlab), then run and report."""
  check_out_dir("--out", cfg.out)
  if cfg.clips is not None:
    check_clips("--clips", cfg.clips)
  check_at_least("--seeds", cfg.seeds, 1)
  check_positive("--duration-s", cfg.duration_s)
  check_at_least("--max-windows", cfg.max_windows, 1)
  if cfg.viewer:
    from mjlab_psm.deploy.viewer import check_display

    check_display()
  if cfg.video:
    load_mujoco_gl("--video: ")
  from mjlab_psm.deploy.contract import load_policies

  _run(cfg, load_policies(cfg.policy))


def _run(cfg: Sim2Sim, policies: dict) -> None:
  from mjlab_psm.deploy import report
  from mjlab_psm.deploy import run as sim2sim
  from mjlab_psm.eval.config import RenderCfg
  from mjlab_psm.eval.protocol import ProtocolCfg
  from mjlab_psm.eval.run import load_schedules

  sources = report.eval_sources(cfg.eval_metrics, list(policies))
  if cfg.video:
    from mjlab_psm.eval.video import check_gl as check_renderer

    check_renderer()
  protocol = ProtocolCfg(
    duration_s=cfg.duration_s,
    seeds=cfg.seeds,
    push_impulse=cfg.push_impulse,
    envelope=cfg.envelope if cfg.pushes else "none",
  )
  if cfg.clips is not None:
    schedules = load_schedules(
      cfg.clips, cfg.clip_names, cfg.duration_s, cfg.max_windows, cfg.scripted
    )
  else:
    schedules = [sim2sim.command_schedule(cfg.command, cfg.duration_s)]
  if cfg.kind is not None:
    schedules = [s for s in schedules if s.kind == cfg.kind]
    if not schedules:
      raise ValueError(f"--kind {cfg.kind}: no schedule of that kind here")
  plants = sim2sim.build_plants(policies, cfg.settings)
  runs = [
    sim2sim.run_policy(
      name,
      contract,
      plants[name],
      schedules,
      protocol,
      cfg.settings,
      cfg.pushes,
      cfg.viewer,
    )
    for name, contract in policies.items()
  ]
  metrics = sim2sim.metrics(runs, protocol, cfg.settings)
  report.eval_beside(sources, metrics)
  paths = report.write_report(metrics, cfg.out)
  if cfg.video:
    from mjlab_psm.deploy.video import write_videos

    paths += write_videos(runs, schedules[0], cfg.out, RenderCfg(), protocol)
  print(report.markdown(metrics))
  print("wrote " + ", ".join(str(p) for p in paths))
