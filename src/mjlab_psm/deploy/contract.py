"""What an exported ONNX policy promises: its interface, read from its metadata alone.

mjlab's exporter (`mjlab.rl.exporter_utils.get_base_metadata`, which `mjlab-psm
export` and the runners use) writes comma-separated fields, numbers to three
decimals, per-dimension entries of one term joined by ';':

- joint_names: the actuated joints, in the robot model's order; the order of the
  joint_pos, joint_vel and actions observations and of the action vector;
- joint_stiffness, joint_damping: the PD gains per joint (N m/rad, N m s/rad);
- default_joint_pos: the pose that joint_pos is measured from and the action offsets;
- action_scale: per joint, target = default_joint_pos + action_scale * action;
- command_names: the task's commands (velocity tasks: `twist`, which the
  command term observes; PSM's training-only style state is dropped on export);
- observation_names, observation_terms_scale, observation_terms_clip,
  observation_terms_history_length, observation_terms_flatten_history_dim: the
  actor's terms in order, each clipped, then scaled, then stacked over its
  history (oldest first).

`PolicyContract.load` refuses a file that lacks any of these, or observes a
term sim2sim cannot build from the simulator's state (`TERM_SIZES`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import onnxruntime as ort

TWIST = "twist"
"""mjlab's velocity command term (`mjlab_psm.style.state.TWIST`), named here so
that reading a policy file imports no mjlab: bad files are refused in seconds."""
REQUIRED = (
  "joint_names",
  "joint_stiffness",
  "joint_damping",
  "default_joint_pos",
  "action_scale",
  "command_names",
  "observation_names",
  "observation_terms_scale",
  "observation_terms_clip",
  "observation_terms_history_length",
  "observation_terms_flatten_history_dim",
)
"""Metadata keys a deployment reads."""
PER_JOINT = ("joint_stiffness", "joint_damping", "default_joint_pos", "action_scale")
PER_TERM = REQUIRED[7:]
TERM_SIZES = {
  "base_lin_vel": 3,
  "base_ang_vel": 3,
  "projected_gravity": 3,
  "joint_pos": None,
  "joint_vel": None,
  "actions": None,
  "command": 3,
  "foot_contact": 2,
}
"""Actor terms sim2sim builds (`mjlab_psm.deploy.observations`) and their sizes;
None: one value per joint."""
TRACKING_TERMS = ("motion_phase", "reference_upper_body")
"""Terms of the tracking tasks (G1-Tracking): a clip's phase and reference pose."""


class DeployError(ValueError):
  """A policy file or a deployment setting sim2sim cannot use; the message says why."""


@dataclass(frozen=True)
class ObsTerm:
  """One actor term as the metadata describes it."""

  name: str
  size: int
  """Values per frame."""
  scale: np.ndarray
  """Scalar or (size,), applied after the clip."""
  clip: tuple[float, float]
  history: int
  """Frames stacked (0: the current frame only, as 1)."""

  @property
  def width(self) -> int:
    """Values the term contributes to the observation vector."""
    return self.size * max(self.history, 1)


@dataclass(frozen=True)
class PolicyContract:
  """An exported policy's interface (module doc)."""

  path: Path
  joint_names: tuple[str, ...]
  stiffness: np.ndarray
  damping: np.ndarray
  default_joint_pos: np.ndarray
  action_scale: np.ndarray
  terms: tuple[ObsTerm, ...]
  run_path: str

  @property
  def obs_dim(self) -> int:
    return sum(t.width for t in self.terms)

  @property
  def action_dim(self) -> int:
    return len(self.joint_names)

  def targets(self, action: np.ndarray) -> np.ndarray:
    """Joint position targets (rad) of an action, in `joint_names` order."""
    return self.default_joint_pos + self.action_scale * action

  @staticmethod
  def load(path: Path) -> PolicyContract:
    """The contract of an ONNX file, refused in one line if unusable (module doc)."""
    if path.suffix != ".onnx":
      raise DeployError(f"--policy {path}: not an .onnx file")
    if not path.is_file():
      raise FileNotFoundError(f"--policy {path}: no such file")
    try:
      sess = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    except Exception as e:  # noqa: BLE001 - onnxruntime raises its own types
      raise DeployError(f"--policy {path}: not a loadable ONNX model ({e})") from None
    meta = sess.get_modelmeta().custom_metadata_map
    contract = PolicyContract.from_metadata(path, meta)
    (inp,), (out,) = sess.get_inputs(), sess.get_outputs()
    for what, shape, want in (
      ("input", inp.shape, contract.obs_dim),
      ("output", out.shape, contract.action_dim),
    ):
      if shape[-1] != want:
        raise DeployError(
          f"--policy {path}: its {what} has {shape[-1]} values, its metadata "
          f"describes {want}"
        )
    return contract

  @staticmethod
  def from_metadata(path: Path, meta: Mapping[str, str]) -> PolicyContract:
    """The contract of metadata written by mjlab's exporter (string values)."""
    missing = [k for k in REQUIRED if k not in meta]
    if missing:
      raise DeployError(
        f"--policy {path}: its metadata lacks {', '.join(missing)} (export it "
        "with `mjlab-psm export` or mjlab's runner)"
      )
    names = tuple(_split(meta["joint_names"]))
    per_joint = {k: np.array(_numbers(meta[k]), dtype=np.float64) for k in PER_JOINT}
    for key, values in per_joint.items():
      if len(values) != len(names):
        raise DeployError(
          f"--policy {path}: {key} has {len(values)} values for {len(names)} joints"
        )
    return PolicyContract(
      path=path,
      joint_names=names,
      stiffness=per_joint["joint_stiffness"],
      damping=per_joint["joint_damping"],
      default_joint_pos=per_joint["default_joint_pos"],
      action_scale=per_joint["action_scale"],
      terms=_terms(path, meta, len(names)),
      run_path=meta.get("run_path", ""),
    )


def _terms(path: Path, meta: Mapping[str, str], joints: int) -> tuple[ObsTerm, ...]:
  names = _split(meta["observation_names"])
  fields = {k: _split(meta[k]) for k in PER_TERM}
  for key, values in fields.items():
    if len(values) != len(names):
      raise DeployError(
        f"--policy {path}: {key} has {len(values)} entries for {len(names)} terms"
      )
  tracking = [n for n in names if n in TRACKING_TERMS]
  if tracking or "motion" in _split(meta["command_names"]):
    raise DeployError(
      f"--policy {path}: a tracking policy (it observes "
      f"{', '.join(tracking) or 'the motion command'}): it needs its clip's phase "
      "and reference pose every step, which sim2sim does not generate; evaluate "
      "it with `mjlab-psm eval --policy NAME=TASK@CLIP:FILE`"
    )
  unknown = [n for n in names if n not in TERM_SIZES]
  if unknown:
    raise DeployError(
      f"--policy {path}: it observes {', '.join(unknown)}, which sim2sim does not "
      f"build (it builds {', '.join(TERM_SIZES)})"
    )
  commands = _split(meta["command_names"])
  if commands != [TWIST]:
    # Only here does mjlab load: the exporter drops PSM's style state already.
    from mjlab_psm.tasks.velocity.rl import TRAINING_ONLY_COMMANDS

    commands = [c for c in commands if c not in TRAINING_ONLY_COMMANDS]
  if commands != [TWIST]:
    raise DeployError(
      f"--policy {path}: it takes commands {', '.join(commands) or 'none'}; "
      f"sim2sim gives a velocity policy its {TWIST!r} only"
    )
  out = []
  for i, name in enumerate(names):
    size = TERM_SIZES[name] or joints
    scale = np.array(_numbers(fields["observation_terms_scale"][i], ";"))
    low, high = _numbers(fields["observation_terms_clip"][i], ";")
    history = round(float(fields["observation_terms_history_length"][i]))
    flat = float(fields["observation_terms_flatten_history_dim"][i]) != 0
    if scale.size not in (1, size):
      raise DeployError(
        f"--policy {path}: term {name} has {scale.size} scales for {size} values"
      )
    if history > 0 and not flat:
      raise DeployError(
        f"--policy {path}: term {name} keeps an unflattened history, which no "
        "single observation vector holds"
      )
    out.append(ObsTerm(name, size, scale.reshape(-1), (low, high), history))
  return tuple(out)


def _split(text: str, sep: str = ",") -> list[str]:
  return [x for x in text.split(sep) if x] if text else []


def _numbers(text: str, sep: str = ",") -> list[float]:
  return [float(x) for x in _split(text, sep)]


def load_policies(items: Sequence[str]) -> dict[str, PolicyContract]:
  """`[NAME=]PATH` items (NAME: the file stem) -> their contracts, all checked."""
  if not items:
    raise DeployError("no --policy given: nothing to run")
  out: dict[str, PolicyContract] = {}
  for item in items:
    name, sep, path = item.partition("=")
    if not sep:
      name, path = Path(item).stem, item
    if not name or name in out:
      raise DeployError(f"--policy {item}: give each policy its own NAME=PATH")
    out[name] = PolicyContract.load(Path(path).expanduser())
  return out
