"""Add PSM style rewards to your own mjlab velocity task in a few lines.

Here "your task" is mjlab's stock G1 flat velocity task; any velocity task with
a G1 robot named "robot" and a twist command named "twist" works the same way.

    python examples/style_for_your_task.py            # builds it and steps 2 envs on CPU
    mjlab train My-G1-Flat-With-Style ...             # once register() has run

`mjlab train` imports only the packages registered under the `mjlab.tasks`
entry point: call `register()` from your package's entry-point module (as
mjlab_psm.tasks does for its own tasks), not from a script.

The stock task's posture term `pose` covers every joint and would pull the
arms back to the default pose against the style reward: `split_posture` gives
the upper body its own term, which the style curriculum fades.
"""

from mjlab.tasks.registry import register_mjlab_task
from mjlab.tasks.velocity.config.g1.env_cfgs import unitree_g1_flat_env_cfg
from mjlab.tasks.velocity.config.g1.rl_cfg import unitree_g1_ppo_runner_cfg
from mjlab.tasks.velocity.rl import VelocityOnPolicyRunner

from mjlab_psm.style import PsmStyleCfg, add_psm_style
from mjlab_psm.tasks.velocity.config.g1.env_cfgs import (
  UPPER_SHAPING_TERMS,
  split_posture,
)


def my_styled_env_cfg(play: bool = False):
  cfg = unitree_g1_flat_env_cfg(play=play)
  split_posture(cfg)
  style = PsmStyleCfg(
    upper_weight=1.0, upper_iters=(200, 500), upper_shaping_terms=UPPER_SHAPING_TERMS
  )
  add_psm_style(cfg, style)
  return cfg


def register() -> None:
  register_mjlab_task(
    task_id="My-G1-Flat-With-Style",
    env_cfg=my_styled_env_cfg(),
    play_env_cfg=my_styled_env_cfg(play=True),
    rl_cfg=unitree_g1_ppo_runner_cfg(),
    runner_cls=VelocityOnPolicyRunner,
  )


if __name__ == "__main__":
  import os

  os.environ.setdefault("CUDA_VISIBLE_DEVICES", "")
  import torch
  from mjlab.envs import ManagerBasedRlEnv

  cfg = my_styled_env_cfg()
  cfg.scene.num_envs = 2
  env = ManagerBasedRlEnv(cfg, device="cpu")
  env.reset()
  for _ in range(30):
    env.step(torch.zeros(2, env.action_manager.total_action_dim))
  state = env.command_manager.get_term("psm")
  print("style target for env 0 (17 upper-body joints, 8 gait descriptors):")
  print(state.command[0])
