from mjlab.tasks.registry import register_mjlab_task

from mjlab_psm.tasks.velocity.config.g1.env_cfgs import (
  g1_psm_env_cfg,
  g1_vanilla_env_cfg,
)
from mjlab_psm.tasks.velocity.config.g1.rl_cfg import g1_ppo_runner_cfg
from mjlab_psm.tasks.velocity.rl import PsmOnPolicyRunner, SavesWhenStopped

register_mjlab_task(
  task_id="G1-Velocity-PSM",
  env_cfg=g1_psm_env_cfg(),
  play_env_cfg=g1_psm_env_cfg(play=True),
  rl_cfg=g1_ppo_runner_cfg("g1_velocity_psm"),
  runner_cls=PsmOnPolicyRunner,
)

register_mjlab_task(
  task_id="G1-Velocity-Vanilla",
  env_cfg=g1_vanilla_env_cfg(),
  play_env_cfg=g1_vanilla_env_cfg(play=True),
  rl_cfg=g1_ppo_runner_cfg("g1_velocity_vanilla"),
  runner_cls=SavesWhenStopped,
)
