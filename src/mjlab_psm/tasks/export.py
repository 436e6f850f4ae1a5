"""ONNX export of a trained checkpoint, off the machine that trained it.

The runners export at every save, but a checkpoint carried back from the GPU
arrives alone: this builds the task's play env (one env, CPU), loads the
checkpoint through the task's runner and writes the same ONNX file with the
same metadata (for PSM, without the training-only style command).
"""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path

import torch
from mjlab.envs import ManagerBasedRlEnv
from mjlab.rl import MjlabOnPolicyRunner, RslRlVecEnvWrapper
from mjlab.rl.exporter_utils import attach_metadata_to_onnx, get_base_metadata
from mjlab.tasks.registry import list_tasks, load_env_cfg, load_rl_cfg, load_runner_cls

from mjlab_psm.tasks.tracking.clip import tracks_clip, use_clip
from mjlab_psm.tasks.velocity.rl import drop_training_only_commands


def slim_checkpoint(checkpoint: Path, out: Path) -> Path:
  """`checkpoint` without Adam's moments (a third of the size, small enough to
  publish): it still resumes, with fresh moments and the adapted learning rate
  kept, and still loads for evaluation and export."""
  state = torch.load(checkpoint, map_location="cpu", weights_only=False)
  optimizer = state.get("optimizer_state_dict")
  if optimizer is None or "param_groups" not in optimizer:
    raise ValueError(f"{checkpoint}: not an rsl-rl checkpoint (no optimizer state)")
  state["optimizer_state_dict"] = {
    "state": {},
    "param_groups": optimizer["param_groups"],
  }
  out.parent.mkdir(parents=True, exist_ok=True)
  torch.save(state, out)
  return out


def actor_runner(
  task: str, vec: RslRlVecEnvWrapper, checkpoint: Path, device: str
) -> MjlabOnPolicyRunner:
  """`task`'s runner on `vec` with `checkpoint`'s actor loaded (mapped to
  `device`): what inference and export need, whatever device trained it."""
  runner_cls = load_runner_cls(task) or MjlabOnPolicyRunner
  runner = runner_cls(vec, asdict(load_rl_cfg(task)), device=device)
  runner.load(
    str(checkpoint), load_cfg={"actor": True}, strict=True, map_location=device
  )
  return runner


def export_onnx(
  task: str, checkpoint: Path, out: Path, motion_file: Path | None = None
) -> Path:
  """Write `checkpoint`'s policy for `task` to `out` (.onnx); returns `out`."""
  if task not in list_tasks():
    raise ValueError(f"unknown task {task!r}; known: {', '.join(sorted(list_tasks()))}")
  if not checkpoint.is_file():
    raise FileNotFoundError(f"{checkpoint}: no such checkpoint")
  if out.suffix != ".onnx":
    raise ValueError(f"{out}: the output must end in .onnx")
  env_cfg = load_env_cfg(task, play=True)
  env_cfg.scene.num_envs = 1
  if tracks_clip(env_cfg) and motion_file is None:
    raise ValueError(f"task {task!r} tracks a clip: give its --motion-file")
  if motion_file is not None:
    use_clip(env_cfg, task, motion_file)
  env = ManagerBasedRlEnv(cfg=env_cfg, device="cpu")
  try:
    vec = RslRlVecEnvWrapper(env, clip_actions=load_rl_cfg(task).clip_actions)
    runner = actor_runner(task, vec, checkpoint, "cpu")
    out.parent.mkdir(parents=True, exist_ok=True)
    runner.export_policy_to_onnx(str(out.parent), out.name)
    attach_metadata_to_onnx(str(out), get_base_metadata(env, checkpoint.stem))
    drop_training_only_commands(out)
  finally:
    env.close()
  return out
