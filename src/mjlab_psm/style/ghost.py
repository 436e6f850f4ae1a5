"""The style target as a ghost robot, beside the robot in `mjlab play`.

`StyleGhost` is a command term of its own that reads a task's StyleState
and draws, through mjlab's debug visualizer (native viewer, Viser, and
`play --video`), a translucent copy of the robot: root and legs as the robot
has them, the upper-body joints at StyleState's target (`command[:, :17]`
for the G1, the forecast the next step's `style_upper_body` reward compares
the pose with), `offset` beside it in the robot's yaw frame. Until a forecast
is valid (25 steps after a reset) an env's ghost is not drawn.

Off by default: `add_style_ghost(cfg)` adds the term to any config with PSM
terms, and `mjlab play TASK --style-ghost` does so for a play run
(`mjlab_psm.mjlab_cli`). StyleState itself is left as it is: the ghost only
reads its `command`, `buffers.forecast_valid`, `reads.upper_joint_ids` and
`layout`.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import mujoco
import numpy as np
import torch
from mjlab.entity import Entity
from mjlab.managers.command_manager import CommandTerm, CommandTermCfg
from mjlab.utils.lab_api.math import quat_apply, yaw_quat

from mjlab_psm.style.state import StyleState, StyleStateCfg

if TYPE_CHECKING:
  from mjlab.envs import ManagerBasedRlEnv, ManagerBasedRlEnvCfg
  from mjlab.viewer.debug_visualizer import DebugVisualizer

GHOST = "style_ghost"
"""Name of the ghost's command term."""


@dataclass(kw_only=True)
class StyleGhostCfg(CommandTermCfg):
  """Where the ghost reads its target and how it is drawn."""

  state_name: str
  """The StyleState command term whose target the ghost shows."""
  entity_name: str = "robot"
  resampling_time_range: tuple[float, float] = (1.0e9, 1.0e9)
  debug_vis: bool = True
  offset: tuple[float, float, float] = (0.0, 0.8, 0.0)
  """Ghost root minus robot root (m), in the robot's yaw frame (x forward,
  y left); zeros lay the ghost over the robot."""
  color: tuple[float, float, float, float] = (0.35, 0.55, 1.0, 0.45)
  """RGBA of the ghost's visual geoms."""

  def build(self, env: ManagerBasedRlEnv) -> StyleGhost:
    return StyleGhost(self, env)


class StyleGhost(CommandTerm):
  """The robot's pose with the upper body at the style target (module doc)."""

  cfg: StyleGhostCfg

  def __init__(self, cfg: StyleGhostCfg, env: ManagerBasedRlEnv):
    super().__init__(cfg, env)
    self.robot: Entity = env.scene[cfg.entity_name]
    self._state: StyleState | None = None
    self._model: mujoco.MjModel | None = None
    self._offset = torch.tensor(cfg.offset, device=self.device)

  @property
  def state(self) -> StyleState:
    """The StyleState term (the command manager exists only after its terms)."""
    if self._state is None:
      term = self._env.command_manager.get_term(self.cfg.state_name)
      if not isinstance(term, StyleState):
        raise TypeError(f"command term {self.cfg.state_name!r} is not a StyleState")
      self._state = term
    return self._state

  @property
  def command(self) -> torch.Tensor:
    """(N, J) the ghost's joint angles, the entity's joint order: the robot's,
    the upper body's replaced by the target where a forecast is valid."""
    state = self.state
    joint_pos = self.robot.data.joint_pos.clone()
    upper = state.reads.upper_joint_ids
    target = state.command[:, : state.layout.num_upper]
    valid = state.buffers.forecast_valid[:, None]
    joint_pos[:, upper] = torch.where(valid, target, joint_pos[:, upper])
    return joint_pos

  def qpos(self, env_id: int) -> np.ndarray:
    """(nq,) the ghost's pose in env `env_id`: the world's state with the
    robot's joints at `command` and its root moved by `offset`."""
    qpos = self._env.sim.data.qpos[env_id].clone()
    indexing = self.robot.indexing
    qpos[indexing.joint_q_adr] = self.command[env_id]
    quat = yaw_quat(self.robot.data.root_link_quat_w[env_id])
    qpos[indexing.free_joint_q_adr[:3]] += quat_apply(quat, self._offset)
    return qpos.cpu().numpy()

  def _ghost_model(self) -> mujoco.MjModel:
    """The sim's model with the visual geoms in the ghost's colour and the
    collision geoms hidden (alpha 0, which the viewers skip), as mjlab's
    tracking ghost has it."""
    if self._model is None:
      model = copy.deepcopy(self._env.sim.mj_model)
      collides = (model.geom_contype != 0) | (model.geom_conaffinity != 0)
      model.geom_rgba[collides, 3] = 0.0
      model.geom_rgba[~collides] = self.cfg.color
      self._model = model
    return self._model

  def _debug_vis_impl(self, visualizer: DebugVisualizer) -> None:
    valid = self.state.buffers.forecast_valid
    for i in visualizer.get_env_indices(self.num_envs):
      if bool(valid[i]):
        visualizer.add_ghost_mesh(
          self.qpos(i), model=self._ghost_model(), label=f"{GHOST}_{i}"
        )

  def _update_metrics(self) -> None:
    """No metrics: the state's errors are StyleState's."""

  def _resample_command(self, env_ids: torch.Tensor) -> None:
    """Nothing to sample: the ghost follows the state."""

  def _update_command(self, env_ids: torch.Tensor | None) -> None:
    """Nothing to advance: `command` reads the state when asked."""


def add_style_ghost(cfg: ManagerBasedRlEnvCfg, **options) -> None:
  """Add the ghost (`StyleGhostCfg`, with `options`) to a config with PSM
  terms: its one StyleState command term, found by type."""
  states = [n for n, c in cfg.commands.items() if isinstance(c, StyleStateCfg)]
  if len(states) != 1:
    raise ValueError(
      f"the style ghost needs one PSM style state (StyleStateCfg) among the "
      f"command terms, found {len(states)}: {', '.join(cfg.commands) or 'none'}"
    )
  entity = cfg.commands[states[0]].entity_name
  cfg.commands[GHOST] = StyleGhostCfg(
    state_name=states[0], entity_name=entity, **options
  )


def with_style_ghost(
  load: Callable[..., ManagerBasedRlEnvCfg],
) -> Callable[..., ManagerBasedRlEnvCfg]:
  """`load` (mjlab's `load_env_cfg(task, play)`) adding the ghost to every
  config it returns (`add_style_ghost`)."""

  def load_with_ghost(task: str, play: bool = False) -> ManagerBasedRlEnvCfg:
    cfg = load(task, play=play)
    add_style_ghost(cfg)
    return cfg

  return load_with_ghost
