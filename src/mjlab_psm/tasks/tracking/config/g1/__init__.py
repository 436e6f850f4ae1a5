from mjlab.tasks.registry import register_mjlab_task

from mjlab_psm.tasks.tracking.config.g1.env_cfgs import g1_tracking_env_cfg
from mjlab_psm.tasks.tracking.rl import TrackingOnPolicyRunner
from mjlab_psm.tasks.velocity.config.g1.rl_cfg import g1_ppo_runner_cfg

register_mjlab_task(
  task_id="G1-Tracking",
  env_cfg=g1_tracking_env_cfg(),
  play_env_cfg=g1_tracking_env_cfg(play=True),
  rl_cfg=g1_ppo_runner_cfg("g1_tracking"),
  runner_cls=TrackingOnPolicyRunner,
)

register_mjlab_task(
  task_id="G1-Tracking-FullBody",
  env_cfg=g1_tracking_env_cfg(full_body=True),
  play_env_cfg=g1_tracking_env_cfg(play=True, full_body=True),
  rl_cfg=g1_ppo_runner_cfg("g1_tracking_full_body"),
  runner_cls=TrackingOnPolicyRunner,
)
