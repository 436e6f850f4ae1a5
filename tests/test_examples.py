"""The documented way to add PSM terms to one's own task works as written."""

import importlib.util
import sys
from pathlib import Path

import pytest
import torch

REPO = Path(__file__).resolve().parents[1]


def _load_example(name: str):
  spec = importlib.util.spec_from_file_location(name, REPO / "examples" / f"{name}.py")
  module = importlib.util.module_from_spec(spec)
  sys.modules[name] = module
  spec.loader.exec_module(module)
  return module


def test_style_for_your_task():
  from mjlab.envs import ManagerBasedRlEnv

  example = _load_example("style_for_your_task")
  cfg = example.my_styled_env_cfg()
  assert "psm" in cfg.commands and "style_upper_body" in cfg.rewards
  assert "style" not in cfg.observations["actor"].terms
  # The arms' posture pull is its own term, the one the curriculum fades.
  assert cfg.curriculum["style"].params["upper_shaping_terms"] == ("pose_upper",)
  legs = cfg.rewards["pose"].params["asset_cfg"].joint_names
  assert len(legs) == 12 and not any("shoulder" in j for j in legs)
  assert "shoulder" in str(cfg.rewards["pose_upper"].params)
  cfg.scene.num_envs = 2
  cfg.events.pop("push_robot", None)
  env = ManagerBasedRlEnv(cfg, device="cpu")
  env.reset()
  for _ in range(26):
    env.step(torch.zeros(2, env.action_manager.total_action_dim))
  state = env.command_manager.get_term("psm")
  assert state.buffers.forecast_valid.all()
  assert torch.isfinite(state.command).all() and state.command.abs().sum() > 0
  actor_dim = env.observation_manager.group_obs_dim["actor"]
  env.close()
  # Style terms leave the deployed interface alone: same actor obs as stock.
  from mjlab.tasks.velocity.config.g1.env_cfgs import unitree_g1_flat_env_cfg

  stock = unitree_g1_flat_env_cfg()
  assert set(stock.observations["actor"].terms) == set(cfg.observations["actor"].terms)
  assert actor_dim == (99,)


def test_add_psm_style_refuses_tasks_it_would_misread():
  """Rough terrain, a missing twist command or critic group: a clear error,
  not style terms that silently measure the wrong thing."""
  from mjlab.tasks.velocity.config.g1.env_cfgs import (
    unitree_g1_flat_env_cfg,
    unitree_g1_rough_env_cfg,
  )

  from mjlab_psm.style.config import PsmStyleCfg, add_psm_style

  with pytest.raises(ValueError, match="flat ground"):
    add_psm_style(unitree_g1_rough_env_cfg())
  with pytest.raises(ValueError, match="'velocity'"):
    add_psm_style(unitree_g1_flat_env_cfg(), PsmStyleCfg(twist_command_name="velocity"))
  cfg = unitree_g1_flat_env_cfg()
  del cfg.observations["critic"]
  with pytest.raises(ValueError, match="critic"):
    add_psm_style(cfg)
  with pytest.raises(ValueError, match="'pose_upper'"):
    add_psm_style(cfg, PsmStyleCfg(upper_shaping_terms=("pose_upper",)))
  add_psm_style(cfg, PsmStyleCfg(critic_sees_target=False))
  assert "style_upper_body" in cfg.rewards
