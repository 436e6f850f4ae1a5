"""Start a PSM run from a Vanilla checkpoint of the shared locomotion phase.

Until the style curriculum starts (`PsmStyleCfg.upper_iters[0]`) G1-Velocity-PSM
and G1-Velocity-Vanilla are the same MDP with the same PPO settings; the only
structural difference is that PSM's critic also observes the style target
(`critic_sees_target`, appended as the critic's last term). A Vanilla
checkpoint from that phase therefore continues as a PSM run once the critic's
first layer is widened: the new input columns get zero weights (and zero Adam
moments), and their normaliser statistics start at mean 0, variance 1, so the
widened critic computes exactly the values the Vanilla critic did.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import torch
from mjlab.envs import ManagerBasedRlEnvCfg

from mjlab_psm.features.layout import FeatureLayout
from mjlab_psm.robots import ROBOTS
from mjlab_psm.style.config import STATE, STYLE_TARGET

_NORM = "obs_normalizer."
_FIRST = "mlp.0.weight"


def widen_critic(checkpoint: dict[str, Any], extra_inputs: int) -> dict[str, Any]:
  """A copy of an rsl-rl checkpoint whose critic takes `extra_inputs` more inputs."""
  if extra_inputs <= 0:
    raise ValueError(f"extra_inputs must be positive, got {extra_inputs}")
  for key in ("actor_state_dict", "critic_state_dict", "optimizer_state_dict"):
    if key not in checkpoint:
      raise ValueError(f"not an rsl-rl PPO checkpoint: no {key!r}")
  critic = dict(checkpoint["critic_state_dict"])
  if _FIRST not in critic:
    raise ValueError(f"critic has no {_FIRST!r}: not an MLP critic")
  weight = critic[_FIRST]
  critic[_FIRST] = torch.cat(
    [weight, weight.new_zeros(weight.shape[0], extra_inputs)], 1
  )
  for name, fill in (("_mean", 0.0), ("_var", 1.0), ("_std", 1.0)):
    key = _NORM + name
    if key in critic:
      stat = critic[key]
      critic[key] = torch.cat(
        [stat, stat.new_full((*stat.shape[:-1], extra_inputs), fill)], -1
      )

  optimizer = checkpoint["optimizer_state_dict"]
  index = _optimizer_index(checkpoint)
  state = {k: dict(v) for k, v in optimizer["state"].items()}
  # A slim checkpoint (`mjlab-psm export --slim-checkpoint`) has no moments.
  for moment in ("exp_avg", "exp_avg_sq") if state else ():
    m = state[index][moment]
    if m.shape != weight.shape:
      raise ValueError(
        f"optimizer entry {index} has shape {tuple(m.shape)}, expected the critic's "
        f"first layer {tuple(weight.shape)}: unexpected parameter order"
      )
    state[index][moment] = torch.cat([m, m.new_zeros(m.shape[0], extra_inputs)], 1)
  return {
    **checkpoint,
    "critic_state_dict": critic,
    "optimizer_state_dict": {**optimizer, "state": state},
  }


def _optimizer_index(checkpoint: dict[str, Any]) -> int:
  """Adam's index of the critic's first weight: PPO optimises the actor's
  parameters, then the critic's, each in state-dict order (buffers excluded)."""

  def params(sd: dict[str, Any]) -> list[str]:
    return [k for k in sd if not k.startswith(_NORM)]

  return len(params(checkpoint["actor_state_dict"])) + params(
    checkpoint["critic_state_dict"]
  ).index(_FIRST)


def stage_checkpoint(
  state: dict[str, Any],
  path: Path,
  experiment_dir: Path,
  widen_critic_by: int = 0,
  infos: dict[str, Any] | None = None,
) -> tuple[str, str]:
  """Lay checkpoint `state`, read on the CPU from `path`, out as a run mjlab
  can resume (so a GPU checkpoint resumes anywhere), with `infos` added to its
  own (a fork's predictor record); returns mjlab's (load_run, load_checkpoint)."""
  run = f"{'forked' if widen_critic_by else 'resumed'}_{path.parent.name}_{path.stem}"
  if widen_critic_by:
    state = widen_critic(state, widen_critic_by)
  if infos:  # a new dict: the caller's state stays as it was read
    state = {**state, "infos": {**(state.get("infos") or {}), **infos}}
  (experiment_dir / run).mkdir(parents=True, exist_ok=True)
  torch.save(state, experiment_dir / run / path.name)
  return f"^{re.escape(run)}$", f"^{re.escape(path.name)}$"


def style_target_inputs(env_cfg: ManagerBasedRlEnvCfg, task: str) -> int:
  """Critic inputs a PSM task adds to Vanilla's: the style target, if observed."""
  state = env_cfg.commands.get(STATE)
  if state is None or STYLE_TARGET not in env_cfg.observations["critic"].terms:
    raise ValueError(f"--fork-from: task {task!r}'s critic has no style target")
  return len(FeatureLayout.from_robot(ROBOTS[state.robot]).target_names)
