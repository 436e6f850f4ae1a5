"""PPO settings: mjlab's stock G1 velocity runner, logging to TensorBoard.

rsl-rl-lib 5.4.2 crashes at logger start with wandb >= 0.29, and a user
without a W&B account should not need one: TensorBoard is the default
(`--agent.logger wandb` to switch).
"""

from __future__ import annotations

from mjlab.rl import RslRlOnPolicyRunnerCfg
from mjlab.tasks.velocity.config.g1.rl_cfg import unitree_g1_ppo_runner_cfg


def g1_ppo_runner_cfg(experiment_name: str) -> RslRlOnPolicyRunnerCfg:
  cfg = unitree_g1_ppo_runner_cfg()
  cfg.logger = "tensorboard"
  cfg.experiment_name = experiment_name
  cfg.upload_model = False
  return cfg
