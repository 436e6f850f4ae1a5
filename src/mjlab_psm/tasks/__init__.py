"""mjlab task registration (loaded through the `mjlab.tasks` entry point)."""

# mjlab imports registered task packages (ours among them) when it first loads;
# loading it before our submodules keeps that from re-entering a half-imported one.
import mjlab  # noqa: F401, I001


from mjlab.tasks.registry import register_mjlab_task

from mjlab_psm.tasks.rl_cfg import g1_ppo_runner_cfg
from mjlab_psm.tasks.runner import PsmOnPolicyRunner, SavesWhenStopped
from mjlab_psm.tasks.tracking import TrackingOnPolicyRunner, g1_tracking_env_cfg
from mjlab_psm.tasks.velocity import g1_psm_env_cfg, g1_vanilla_env_cfg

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
