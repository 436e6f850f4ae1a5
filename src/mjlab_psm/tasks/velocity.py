"""G1-Velocity-PSM and G1-Velocity-Vanilla: one locomotion MDP, style or not."""

from __future__ import annotations

from mjlab.envs import ManagerBasedRlEnvCfg

from mjlab_psm.tasks.locomotion import (
  GAIT_SHAPING_TERMS,
  UPPER_SHAPING_TERMS,
  g1_locomotion_env_cfg,
)
from mjlab_psm.tasks.style import PsmStyleCfg, add_psm_style


def g1_vanilla_env_cfg(play: bool = False) -> ManagerBasedRlEnvCfg:
  return g1_locomotion_env_cfg(play=play)


def g1_psm_env_cfg(play: bool = False) -> ManagerBasedRlEnvCfg:
  cfg = g1_locomotion_env_cfg(play=play)
  add_psm_style(
    cfg,
    PsmStyleCfg(
      upper_shaping_terms=UPPER_SHAPING_TERMS, gait_shaping_terms=GAIT_SHAPING_TERMS
    ),
  )
  if play:
    cfg.curriculum.pop("style", None)
  return cfg
