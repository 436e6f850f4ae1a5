"""Which configs track a clip, and pointing them at one."""

from __future__ import annotations

from pathlib import Path

from mjlab.envs import ManagerBasedRlEnvCfg

MOTION = "motion"
"""Name mjlab's train and play scripts look for to treat a task as tracking."""


def tracks_clip(env_cfg: ManagerBasedRlEnvCfg) -> bool:
  """Whether the config has a motion command that plays a clip file."""
  return hasattr(env_cfg.commands.get(MOTION), "motion_file")


def use_clip(env_cfg: ManagerBasedRlEnvCfg, task: str, clip: Path) -> None:
  """Point a tracking config's motion command at `clip` (LAFAN1-G1 CSV,
  BONES-SEED CSV or npz); refuses a task without one and a missing file."""
  if not tracks_clip(env_cfg):
    raise ValueError(f"task {task!r} has no motion command: it tracks no clip")
  if not clip.is_file():
    raise FileNotFoundError(f"task {task!r}: no such clip {clip}")
  env_cfg.commands[MOTION].motion_file = str(clip.resolve())
