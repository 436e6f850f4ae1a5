"""PSM's per-env state, updated every control step whatever the reward weights.

mjlab never calls a reward term whose weight is 0, so state kept inside a
reward would freeze during the locomotion-only phase of the curriculum. The
state therefore lives in a command term: the command manager advances it after
every step (after done envs were reset and a fresh forward pass) and resets it
with its env. Its `command` is the style target for the *next* step.

Per step it rolls the 25-step history of lower-body state and the contact
window, measures the target vector (upper-body joints, gait descriptors) with
the same feature code used on clips, integrates the velocity command into the
18 command cues, and queries the frozen predictor once for all envs. It also
holds the stride and period of the latest touchdown (`features.touchdowns`, the
travel direction being the commanded one), which the step rewards read.

The parts: named buffers (`buffers`), simulator reads (`reads`), the pure step
functions (`update`), CUDA graphs (`cuda_graph`), episode metrics (`metrics`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial
from typing import TYPE_CHECKING, Literal

import torch
from mjlab.entity import Entity
from mjlab.managers.command_manager import CommandTerm, CommandTermCfg

from mjlab_psm.constants import CONTROL_FPS, HORIZON
from mjlab_psm.features.gait import ContactRule
from mjlab_psm.features.layout import FeatureLayout
from mjlab_psm.features.pose import BodyPose
from mjlab_psm.features.touchdowns import (
  StepState,
  lead_along,
  step_events,
  travel_direction,
)
from mjlab_psm.robots import ROBOTS
from mjlab_psm.style.buffers import MatchBuffers, StyleBuffers
from mjlab_psm.style.cuda_graph import GraphedStep
from mjlab_psm.style.metrics import episode_metrics
from mjlab_psm.style.predictor_io import load_style_predictor
from mjlab_psm.style.provenance import predictor_record
from mjlab_psm.style.reads import PoseReads
from mjlab_psm.style.update import FeatureUpdate, ForecastUpdate, StepFunctions

if TYPE_CHECKING:
  from mjlab.envs import ManagerBasedRlEnv


TWIST = "twist"
"""Name of mjlab's velocity command term, which the predictor is conditioned on."""


@dataclass(kw_only=True)
class StyleStateCfg(CommandTermCfg):
  """Where PSM's per-env state and the frozen predictor live."""

  resampling_time_range: tuple[float, float] = (1.0e9, 1.0e9)
  entity_name: str = "robot"
  twist_command_name: str = TWIST
  """The velocity command term the predictor is conditioned on."""
  predictor_path: str = ""
  """Predictor file (`export_predictor`'s); empty: the bundled G1 predictor."""
  robot: str = "unitree_g1"
  """Key of the robot spec in `mjlab_psm.robots.ROBOTS`."""
  forecast_step: int = 0
  """Which forecast step (0 = the next control step) is the style target."""
  predictor_dtype: Literal["float32", "float16"] = "float32"
  """Precision of the predictor query: float16 runs cuDNN's faster GRU at a small
  forecast error (both in benchmarks/README.md); state, rewards and the
  finiteness checks stay float32."""
  contact: ContactRule = field(default_factory=ContactRule)
  compile: bool = False
  """Run the per-step feature code, the checks after the predictor query and
  the gait match through `torch.compile` (fused kernels: the GPU step is
  launch-bound). The predictor call is not compiled; with `cuda_graph`, the
  graphs record the compiled kernels. Timings: benchmarks/README.md."""
  cuda_graph: bool | None = None
  """Replay the per-step update of all envs (simulator reads, features,
  predictor query, online errors, buffer writes), the gait match and the
  `style_upper_body` reward from CUDA graphs, recorded at their first call:
  one launch each where eager code issues hundreds; a reset's update (some
  envs) stays eager. None: on CUDA devices, off elsewhere; True refuses a
  CPU device. The graphs equal the eager code (`benchmarks/psm_cuda_graph_check.py`)
  and cut PSM's iteration-time overhead (benchmarks/README.md)."""

  def build(self, env: ManagerBasedRlEnv) -> StyleState:
    return StyleState(self, env)


class StyleState(CommandTerm):
  cfg: StyleStateCfg

  def __init__(self, cfg: StyleStateCfg, env: ManagerBasedRlEnv):
    super().__init__(cfg, env)
    if abs(1.0 / env.step_dt - CONTROL_FPS) > 1e-6:
      raise ValueError(
        f"PSM assumes {CONTROL_FPS:g} Hz control, got {1 / env.step_dt:g} Hz"
      )
    if not 0 <= cfg.forecast_step < HORIZON:
      raise ValueError(
        f"forecast_step must be in [0, {HORIZON}), got {cfg.forecast_step}"
      )
    on_cuda = str(self.device).startswith("cuda")
    if cfg.cuda_graph and not on_cuda:
      raise ValueError(
        f"StyleStateCfg.cuda_graph needs a CUDA device, not {self.device}"
      )
    self.graphed = on_cuda if cfg.cuda_graph is None else cfg.cuda_graph
    """Whether the per-step calls replay CUDA graphs (`cfg.cuda_graph` resolved)."""
    spec = ROBOTS[cfg.robot]
    self.layout = FeatureLayout.from_robot(spec)
    self.robot: Entity = env.scene[cfg.entity_name]
    self.reads = PoseReads(self.robot, spec, self.device)
    self._predictor_dtype = getattr(torch, cfg.predictor_dtype)
    self.predictor = load_style_predictor(
      cfg.predictor_path, self.layout, self.device
    ).to(self._predictor_dtype)
    self.predictor_record = predictor_record(cfg.predictor_path)
    """The predictor's file name and SHA-256, which checkpoints keep (`provenance`)."""
    self.buffers = StyleBuffers.zeros(
      self.num_envs, self.layout, cfg.contact.duty_window, self.device
    )
    self.match = MatchBuffers.zeros(self.num_envs, self.layout, self.device)
    self.gait_sigma = torch.full(
      (len(self.layout.target_names),), torch.inf, device=self.device
    )
    """Kernel width per target column, set by the `style_gait` terms (inf: none)."""
    self._matched_at = -1
    self.all_envs = StepFunctions.bind(self.layout, cfg.contact, cfg.compile)
    """The step functions of the all-env per-step call (compiled with `cfg.compile`)."""
    self.some_envs = StepFunctions.bind(self.layout, cfg.contact, False)
    """The step functions of a reset's update (some envs), never compiled: no
    recompiling per batch size."""
    self._write_all: Callable[[], None] = partial(self._write_update, None)
    self._write_gait: Callable[[], None] = self._write_gait_rewards
    if self.graphed:
      # The twist command is the one tensor read whose storage this project
      # does not keep in place.
      self._write_all = GraphedStep(
        self._write_all, self.buffers.tensors(), self._twist_source
      )
      self._write_gait = GraphedStep(self._write_gait, self.match.tensors())

  @property
  def command(self) -> torch.Tensor:
    """(N, 25) the forecast target for the current step."""
    return self.buffers.forecast[:, self.cfg.forecast_step]

  def measure(self) -> torch.Tensor:
    """Target vector (N, 25) of the current state, without advancing the state.

    Reward terms run before the state advances, so they measure the present
    from the current pose plus the stored contact window.
    """
    return self.all_envs.measure(*self._present())[0]

  def gait_rewards(self) -> torch.Tensor:
    """(N, 25) exp(-((b - bhat) / sigma)^2) of the present against the style
    target, for every column a `style_gait` term registered a sigma for.

    Computed once per env step for all gait rewards (the GPU step is
    launch-bound: one measurement, one kernel, one mask), zero where no
    forecast is valid or the error is NaN; those NaN are counted here.
    """
    if self._matched_at != self._env.common_step_counter:
      self._write_gait()
      self._matched_at = self._env.common_step_counter
    return self.match.gait_rewards

  def _write_gait_rewards(self) -> None:
    rewards, nan_count = self.all_envs.match(
      self._present(), self.command, self.buffers.forecast_valid, self.gait_sigma
    )
    self.match.gait_rewards.copy_(rewards)
    self.match.nonfinite_rewards += nan_count

  def _present(self) -> tuple:
    """`measure_now`'s arguments for the current pose of all envs."""
    b = self.buffers
    return self.reads(self._env.sim, ...), b.contacts, b.prev_foot_pos, b.steps

  def reset(self, env_ids: torch.Tensor | slice | None) -> dict[str, float]:
    extras = super().reset(env_ids)
    return extras | episode_metrics(self.buffers, self.match, env_ids)

  def compute(self, dt: float | torch.Tensor, env_ids: torch.Tensor | None = None):
    """Advance the state. It has no timer to resample on (resets clear it), so
    the base class's timer check, a device-to-host sync per step, is skipped."""
    del dt
    self._update_metrics()
    self._update_command(env_ids)

  def _update_command(self, env_ids: torch.Tensor | None) -> None:
    if env_ids is None:
      self._write_all()
    else:
      self._write_update(env_ids)

  def _twist_source(self) -> tuple[torch.Tensor]:
    return (self._env.command_manager.get_command(self.cfg.twist_command_name),)

  def _write_update(self, env_ids: torch.Tensor | None) -> None:
    """Advance the buffers of `env_ids` (None: all) in place."""
    # `x[...]` is one alias op where `x[:]` takes a slice and a stride op.
    ids = ... if env_ids is None else env_ids
    b, pose = self.buffers, self.reads(self._env.sim, ids)
    d = self.robot.data
    cmd = self._env.command_manager.get_command(self.cfg.twist_command_name)
    # The per-step call (all envs) may run compiled or graphed; a scoped one
    # runs eagerly: no recompiling or recording per batch size.
    fns = self.all_envs if env_ids is None else self.some_envs
    first = b.steps[ids] == 0
    advance_args = (
      pose,
      d.root_link_lin_vel_w[ids],
      d.root_link_ang_vel_w[ids],
      cmd[ids, :3],
      b.history[ids],
      b.contacts[ids],
      b.prev_foot_pos[ids],
      b.steps[ids],
    )
    new, done = self._step(fns, advance_args, self.command[ids], b.forecast_valid[ids])
    b.history[ids] = new.history
    b.measured[ids] = new.measured
    b.contacts[ids] = new.contacts
    b.cues[ids] = new.cues
    b.steps[ids] = done.steps
    b.forecast[ids] = done.forecast
    b.forecast_valid[ids] = done.forecast_valid
    b.prev_foot_pos[ids] = pose.foot_pos_w
    b.err_sum[ids] += done.error_row
    b.err_steps[ids] += done.error_seen
    b.nonfinite_count += done.nonfinite
    self._advance_steps(ids, pose, cmd[ids], first)

  def _advance_steps(self, ids, pose: BodyPose, cmd: torch.Tensor, first: torch.Tensor):
    """Touchdowns of this step into `step_state`, in place. At an env's first
    step after a reset its feet have no earlier flag: nothing lands."""
    held, window = self.buffers.step_state, self.buffers.contacts[ids]
    before = torch.where(first[:, None], window[:, -1], window[:, -2])
    lead = lead_along(pose.root_quat, pose.foot_pos_w, travel_direction(cmd))
    state = StepState(*(buf[ids] for buf in held))
    new = step_events(state, before, window[:, -1], lead, CONTROL_FPS)
    for buf, value in zip(held, new, strict=True):
      buf[ids] = value

  def _step(
    self,
    fns: StepFunctions,
    advance_args: tuple,
    target: torch.Tensor,
    valid: torch.Tensor,
  ) -> tuple[FeatureUpdate, ForecastUpdate]:
    """One control step, pure (so that it may be graphed): `fns.advance`, one
    batched predictor query on its history and cues, and `fns.finish` on the
    query's output (`target` and `valid`: the last forecast, to score)."""
    new = fns.advance(*advance_args)
    with torch.no_grad():
      dt = self._predictor_dtype
      out = self.predictor(new.history.to(dt), new.cues.to(dt))
    steps = advance_args[-1]
    done = fns.finish(new.measured, target, valid, steps, out, new.history, new.cues)
    return new, done

  def _update_metrics(self) -> None:
    """Errors are accumulated where the measurement happens (`_update_command`)."""

  def _resample_command(self, env_ids: torch.Tensor) -> None:
    """Called on reset (the timer never expires): forget the episode."""
    self.buffers.forget(env_ids)
