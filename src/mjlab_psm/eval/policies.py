"""Policies to evaluate: rsl-rl checkpoints, ONNX exports, or doing nothing.

A spec on the command line is `NAME=[TASK[@CLIP]:]WHAT`: WHAT is a `.pt`
checkpoint (loaded through the task's runner and `get_inference_policy`,
mapped to the evaluation device), a `.onnx` export (onnxruntime) or `zero`
(zero actions: the PD controllers hold the default pose). TASK defaults to
G1-Velocity-Vanilla. A tracking task (G1-Tracking) needs `@CLIP`, the stem of
the clip it tracks among the evaluated ones (e.g.
`G1-Tracking@walk1_subject2:model_500.pt`); a velocity task takes none. A
policy whose input size differs from the task's actor observation is refused,
naming the tasks it was likely trained on.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import onnxruntime as ort
import torch
import yaml
from mjlab.tasks.registry import list_tasks, load_env_cfg, load_rl_cfg
from tensordict import TensorDict

from mjlab_psm.eval.env import EvalEnv, EvalError, tracks_clip
from mjlab_psm.tasks.export import actor_runner

DEFAULT_TASK = "G1-Velocity-Vanilla"
ZERO = "zero"
Policy = Callable[[TensorDict], torch.Tensor]


@dataclass(frozen=True)
class PolicySpec:
  name: str
  task: str
  path: Path | None
  """Checkpoint or ONNX file; None for the zero policy."""
  clip: str | None = None
  """Stem of the clip a tracking task tracks; None for a velocity task."""

  @staticmethod
  def parse(text: str, default_task: str = DEFAULT_TASK) -> PolicySpec:
    name, sep, what = text.partition("=")
    if not sep or not name or not what:
      raise EvalError(
        f"policy {text!r}: expected NAME=[TASK[@CLIP]:]PATH or NAME=[TASK[@CLIP]:]zero"
      )
    task, clip = default_task, None
    head, sep, tail = what.partition(":")
    if sep and "/" not in head:
      task, _, at = head.partition("@")
      what, clip = tail, at or None
    tracking = tracks_clip(task)  # and refuses an unknown task
    if tracking and clip is None:
      raise EvalError(
        f"policy {name!r}: task {task!r} tracks a clip; name it, "
        f"{name}={task}@CLIP:{what} with CLIP the stem of a clip in --clips"
      )
    if clip is not None and not tracking:
      raise EvalError(
        f"policy {name!r}: task {task!r} follows velocity commands, not a clip; "
        f"drop '@{clip}'"
      )
    if what == ZERO:
      return PolicySpec(name, task, None, clip)
    path = Path(what).expanduser()
    if path.suffix not in (".pt", ".onnx"):
      raise EvalError(f"policy {name!r}: {path} is neither a .pt checkpoint nor .onnx")
    if not path.is_file():
      raise FileNotFoundError(f"policy {name!r}: no such file {path}")
    return PolicySpec(name, task, path, clip)


def load_policy(
  spec: PolicySpec, env: EvalEnv, warn: bool = True, stochastic: bool = False
) -> Policy:
  """An inference callable for `env` (checked against its actor observation;
  with `warn`, a critic of another width is reported). `stochastic` samples a
  checkpoint's actions from its Gaussian, as PPO's training rollouts do."""
  if stochastic and (spec.path is None or spec.path.suffix == ".onnx"):
    raise EvalError(f"policy {spec.name!r}: only a checkpoint has action noise")
  if spec.path is None:
    shape = (env.num_envs, env.env.action_manager.total_action_dim)
    return lambda obs: torch.zeros(shape, device=env.device)
  groups = list(env.agent_cfg.obs_groups.get("actor", ("actor",)))
  dims = [d for g in groups for d in env.obs_dims(g)]
  if spec.path.suffix == ".onnx":
    return _onnx_policy(spec, env, dims, groups)
  ckpt = torch.load(spec.path, map_location="cpu", weights_only=False)
  weights = [v for v in ckpt.get("actor_state_dict", {}).values() if v.ndim == 2]
  if not weights:
    raise EvalError(f"policy {spec.name!r}: {spec.path} is not an rsl-rl checkpoint")
  _check_input(spec, env, dims, int(weights[0].shape[1]))
  if warn:
    _warn_on_another_critic(spec, env, ckpt)
  runner = actor_runner(spec.task, env.vec, spec.path, env.device)
  actor = runner.get_inference_policy(device=env.device)
  if stochastic:
    return lambda obs: actor(obs, stochastic_output=True)
  return actor


def _onnx_policy(spec: PolicySpec, env: EvalEnv, dims, groups: list[str]) -> Policy:
  providers = ["CPUExecutionProvider"]
  if env.device.startswith("cuda"):
    providers.insert(0, "CUDAExecutionProvider")
  sess = ort.InferenceSession(str(spec.path), providers=providers)
  inp = sess.get_inputs()[0]
  _check_input(spec, env, dims, int(inp.shape[-1]))
  batch = inp.shape[0] if isinstance(inp.shape[0], int) else None

  def policy(obs: TensorDict) -> torch.Tensor:
    x = torch.cat([obs[g] for g in groups], -1).cpu().numpy().astype(np.float32)
    rows = [x] if batch is None else np.split(x, len(x) // batch)
    out = np.concatenate([sess.run(None, {inp.name: r})[0] for r in rows])
    return torch.from_numpy(out).to(env.device)

  return policy


def _warn_on_another_critic(spec: PolicySpec, env: EvalEnv, ckpt: dict) -> None:
  """The velocity tasks' actors take the same inputs, so a Vanilla checkpoint
  given as G1-Velocity-PSM runs, and is scored under the wrong name; its
  critic, 25 inputs narrower (no style target), gives it away."""
  critic = [v for v in ckpt.get("critic_state_dict", {}).values() if v.ndim == 2]
  groups = env.agent_cfg.obs_groups.get("critic", ("critic",))
  try:
    total = sum(d for g in groups for _, d in env.obs_dims(g))
  except EvalError:
    return
  width = int(critic[0].shape[1]) if critic else total
  if width != total:
    print(
      f"warning: policy {spec.name!r} ({spec.path.name}): its critic takes "
      f"{width} inputs, task {spec.task!r}'s {total}: was it "
      "trained on another task? (its actor fits, so it runs as given)",
      file=sys.stderr,
    )


def _check_input(
  spec: PolicySpec, env: EvalEnv, dims: list[tuple[str, int]], size: int
) -> None:
  total = sum(d for _, d in dims)
  if size == total:
    return
  terms = ", ".join(f"{n} {d}" for n, d in dims)
  likely = trained_tasks(spec.path) if spec.path else []
  hint = f"it looks trained on {' or '.join(likely)}" if likely else "give its task"
  task = likely[0] if len(likely) == 1 else "TASK"
  raise EvalError(
    f"policy {spec.name!r} ({spec.path.name}) takes {size} observations but task "
    f"{spec.task!r} gives its actor {total} ({terms}); {hint}: "
    f"--policy {spec.name}={task}:{spec.path}"
  )


def trained_tasks(path: Path) -> list[str]:
  """Registered tasks whose play actor observation has the terms `path` was
  trained with (ONNX metadata, or the run's env.yaml / params/env.yaml), and,
  when the run's agent.yaml is there, the same experiment name."""
  terms, experiment = _trained_terms(path)
  if terms is None:
    return []
  out = []
  for task in sorted(list_tasks()):
    try:
      cfg = load_env_cfg(task, play=True)
      if experiment and load_rl_cfg(task).experiment_name != experiment:
        continue
    except Exception:  # noqa: BLE001 - a broken task config only loses a hint
      continue
    actor = cfg.observations.get("actor")
    if actor is not None and list(actor.terms) == terms:
      out.append(task)
  return out


def _trained_terms(path: Path) -> tuple[list[str] | None, str | None]:
  if path.suffix == ".onnx":
    sess = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    names = sess.get_modelmeta().custom_metadata_map.get("observation_names")
    return (names.split(",") if names else None), None
  for folder in (path.parent / "params", path.parent):
    env_yaml, agent_yaml = folder / "env.yaml", folder / "agent.yaml"
    if env_yaml.is_file():
      env_cfg = _load_yaml(env_yaml)
      terms = list(env_cfg.get("observations", {}).get("actor", {}).get("terms", {}))
      agent = _load_yaml(agent_yaml) if agent_yaml.is_file() else {}
      return terms or None, agent.get("experiment_name")
  return None, None


class _TolerantLoader(yaml.SafeLoader):
  """Reads mjlab's dumped configs, whose python tags are irrelevant here."""


def _ignore_tag(loader: yaml.SafeLoader, suffix: str, node: yaml.Node):
  if isinstance(node, yaml.MappingNode):
    return loader.construct_mapping(node)
  if isinstance(node, yaml.SequenceNode):
    return loader.construct_sequence(node)
  return loader.construct_scalar(node)


_TolerantLoader.add_multi_constructor("tag:yaml.org,2002:python/", _ignore_tag)


def _load_yaml(path: Path) -> dict:
  with open(path) as f:
    return yaml.load(f, Loader=_TolerantLoader) or {}
