"""Videos of sim2sim trials, with eval's render code (`mjlab_psm.eval.render`).

`write_videos` renders one schedule's trials: the source clip replayed
kinematically (a clip window), then every policy's MuJoCo trajectory in its
own following-camera panel, one MP4 and filmstrip per group (nominal,
disturbed).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import fields
from pathlib import Path

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.deploy.run import PolicyRun
from mjlab_psm.eval.config import RenderCfg
from mjlab_psm.eval.protocol import ProtocolCfg
from mjlab_psm.eval.render import clip_panel, rollout_panel
from mjlab_psm.eval.rollout import Rollouts
from mjlab_psm.eval.schedules import Schedule
from mjlab_psm.eval.video import frame_count, render_frames, write_outputs
from mjlab_psm.motion.load import load_clip
from mjlab_psm.motion.resample import resample


def write_videos(
  runs: Sequence[PolicyRun],
  schedule: Schedule,
  out: Path,
  cfg: RenderCfg,
  protocol: ProtocolCfg,
) -> list[Path]:
  """<schedule>_<group>.mp4 and its filmstrip for each group the runs hold."""
  warm = round(protocol.warmup_s * CONTROL_FPS)
  steps = len(schedule.twist)
  paths = []
  for group in ("nominal", "disturbed"):
    picked = [
      (run, n)
      for run in runs
      for n, t in enumerate(run.trials)
      if (t.group, t.name, t.replica) == (group, schedule.name, 0)
    ]
    if not picked:
      continue
    panels = [
      rollout_panel(
        run.name,
        f"MuJoCo, {group}",
        run.plant.model,
        _row(run.rollouts, n),
        warm,
        steps,
        cfg,
        run.trials[n].spec.disturbances,
      )
      for run, n in picked
    ]
    if schedule.clip_file is not None:
      clip = resample(load_clip(schedule.clip_file), CONTROL_FPS)
      panels.insert(0, clip_panel(clip, schedule, runs[0].plant.model, cfg))
    stem = out / f"{schedule.name}_{group}"
    paths += write_outputs(
      render_frames(panels, cfg), stem, cfg, frame_count(steps, cfg)
    )
  return paths


def _row(r: Rollouts, n: int) -> Rollouts:
  return Rollouts(**{f.name: getattr(r, f.name)[n : n + 1] for f in fields(Rollouts)})
