"""Checks of user input that need neither mjlab nor a simulator.

mjlab's import takes many seconds; these run before it, so that a command refuses
a missing file, a file of the wrong kind or a bad number at once, in one line that
names the flag or the file (`InputError`, a ValueError). torch is imported only by
the checks that read a torch file.
"""

from __future__ import annotations

import os
import sys
import zipfile
from pathlib import Path
from typing import Literal

from mjlab_psm.robots import G1, RobotSpec

CLIP_SUFFIXES = (".csv", ".npz", ".pkl", ".npy")
"""Motion file formats by extension (`motion.load.load_clip`)."""


class InputError(ValueError):
  """Bad user input; the message names the flag or the file."""


class ClipError(InputError):
  """Bad motion input; the message names the file (and row or column)."""


def lafan1_columns(robot: RobotSpec = G1) -> int:
  """Cells of a LAFAN1 CSV row: root xyz, root quaternion xyzw, the joints."""
  return 7 + len(robot.joint_names)


def clip_formats(robot: RobotSpec = G1) -> str:
  """What the clip formats look like, for messages."""
  short = robot.name.rpartition("_")[2].upper()  # unitree_g1: G1
  return (
    f"a LAFAN1-{short} CSV has {lafan1_columns(robot)} columns "
    f"(root xyz, quat xyzw, {len(robot.joint_names)} joints) and no header; a "
    f"BONES-SEED {short} CSV has a header (Frame, root_translateX..., "
    "<joint>_dof); an mjlab npz holds the tracking arrays"
  )


def csv_clip_format(
  path: str | os.PathLike, robot: RobotSpec = G1
) -> Literal["lafan1", "bones_seed"]:
  """The format of a CSV clip from its first line, or `ClipError` saying it is
  not a clip: a header's first cell is a name, a data row's a number."""
  try:
    with open(path, encoding="utf-8-sig") as f:
      first = next((line for line in f if line.strip()), "")
  except UnicodeDecodeError:
    raise ClipError(f"{path}: not a clip (not a UTF-8 text file)") from None
  if not first:
    raise ClipError(f"{path}: not a clip (empty); {clip_formats(robot)}")
  cells = [c.strip() for c in first.split(",")]
  try:
    float(cells[0])
  except ValueError:
    if any(c.startswith("root_translate") for c in cells):
      return "bones_seed"
    raise ClipError(
      f"{path}: not a clip: {clip_formats(robot)}; its first line is neither"
    ) from None
  if len(cells) != lafan1_columns(robot):
    raise ClipError(
      f"{path}: not a clip: {clip_formats(robot)}; its first row has {len(cells)}"
    )
  return "lafan1"


def motion_files(folder: Path) -> list[Path]:
  """The files under `folder` (recursively) whose extension is a clip format, sorted."""
  return sorted(
    p for p in folder.rglob("*") if p.is_file() and p.suffix.lower() in CLIP_SUFFIXES
  )


def clip_paths(flag: str, source: Path) -> list[Path]:
  """`source` as a clip file, or the clip files under a directory (sorted);
  refused where there is no such path or no clip file in it."""
  if source.is_file():
    return [source]
  if not source.is_dir():
    raise InputError(f"{flag} {source}: no such file or directory")
  found = motion_files(source)
  if not found:
    raise InputError(
      f"{flag} {source}: no motion files ({', '.join(CLIP_SUFFIXES)}) in it"
    )
  return found


def check_clips(flag: str, source: Path, robot: RobotSpec = G1) -> None:
  """Refuse a `--clips`-like path that holds no clip, or a file that is none."""
  for path in clip_paths(flag, source):
    suffix = path.suffix.lower()
    if suffix == ".csv":
      csv_clip_format(path, robot)
    elif suffix in (".npz", ".npy"):
      if not zipfile.is_zipfile(path):
        kind = "an npz" if suffix == ".npz" else "a torch.save"
        raise ClipError(f"{path}: not a clip: not {kind} archive")
    elif suffix != ".pkl":
      raise ClipError(
        f"{flag} {path}: unknown motion format {suffix!r}, expected {CLIP_SUFFIXES}"
      )


def check_file(flag: str, path: Path) -> None:
  """Refuse a path that is not an existing file; `flag` is what the message
  names before `path` (e.g. "--checkpoint", or "--policy NAME=")."""
  if not path.is_file():
    what = "a directory, not a file" if path.is_dir() else "no such file"
    raise InputError(f"{_given(flag, path)}: {what}")


def _given(flag: str, path: Path) -> str:
  """`flag path` as given on the command line ("--policy a=" runs into its path)."""
  return f"{flag}{path}" if flag.endswith("=") else f"{flag} {path}"


def check_at_least(flag: str, value: float | None, low: float) -> None:
  """Refuse a number below `low` (None: not given, nothing to check)."""
  if value is not None and value < low:
    raise InputError(f"{flag} {value:g}: must be >= {low:g}")


def check_positive(flag: str, value: float | None) -> None:
  """Refuse a number that is not > 0 (None: not given)."""
  if value is not None and not value > 0:
    raise InputError(f"{flag} {value:g}: must be > 0")


def check_out_dir(flag: str, path: Path) -> None:
  """Refuse an output directory that exists as a file."""
  if path.exists() and not path.is_dir():
    raise InputError(f"{flag} {path}: exists and is not a directory")


def _torch_file(flag: str, path: Path) -> object:
  """What `torch.load` reads from `path`, or `InputError` saying it is none."""
  check_file(flag, path)
  import torch

  try:
    return torch.load(path, map_location="cpu", weights_only=False)
  except Exception as e:  # noqa: BLE001 - pickle, zip and torch fail their own ways
    reason = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
    raise InputError(
      f"{_given(flag, path)}: not a torch checkpoint ({type(e).__name__}: {reason})"
    ) from None


def check_policy_checkpoint(flag: str, path: Path) -> dict:
  """Refuse a file that is not an rsl-rl checkpoint (a dict with the actor's
  weights, `actor_state_dict`); returns what it holds, read on the CPU."""
  state = _torch_file(flag, path)
  if not isinstance(state, dict) or "actor_state_dict" not in state:
    keys = sorted(state)[:6] if isinstance(state, dict) else type(state).__name__
    raise InputError(
      f"{_given(flag, path)}: not an rsl-rl checkpoint (no actor_state_dict; has {keys})"
    )
  return state


def check_onnx(flag: str, path: Path) -> None:
  """Refuse a file that onnxruntime cannot open as a model."""
  check_file(flag, path)
  import onnxruntime as ort

  try:
    ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
  except Exception as e:  # noqa: BLE001 - onnxruntime raises its own types
    reason = str(e).strip().splitlines()[0][:200]
    raise InputError(f"{_given(flag, path)}: not an ONNX model ({reason})") from None


def check_policy_file(flag: str, path: Path) -> None:
  """Refuse a policy file that is neither an rsl-rl checkpoint (.pt) nor ONNX."""
  if path.suffix == ".onnx":
    check_onnx(flag, path)
  elif path.suffix == ".pt":
    check_policy_checkpoint(flag, path)
  else:
    raise InputError(f"{_given(flag, path)}: neither a .pt checkpoint nor .onnx")


def policy_parts(text: str) -> tuple[str, str | None, str | None, str]:
  """(NAME, TASK or None, CLIP or None, PATH or 'zero') of a policy argument
  `NAME=[TASK[@CLIP]:]PATH` (`eval.policies.PolicySpec` checks the task)."""
  name, sep, what = text.partition("=")
  if not sep or not name or not what:
    raise InputError(
      f"policy {text!r}: expected NAME=[TASK[@CLIP]:]PATH or NAME=[TASK[@CLIP]:]zero"
    )
  task = clip = None
  head, sep, tail = what.partition(":")
  if sep and "/" not in head:
    task, _, at = head.partition("@")
    what, clip = tail, at or None
  return name, task, clip, what


ZERO_POLICY = "zero"
"""The policy argument's PATH for zero actions."""


def check_policy_args(flag: str, policies: tuple[str, ...]) -> None:
  """Refuse no policy, a malformed one, or a file that is not a policy."""
  if not policies:
    raise InputError(f"no {flag} given")
  for text in policies:
    name, _, _, what = policy_parts(text)
    if what != ZERO_POLICY:
      check_policy_file(f"{flag} {name}=", Path(what).expanduser())


def check_predictor_checkpoint(flag: str, path: Path) -> None:
  """Refuse a file that is not a checkpoint of `predictor train`."""
  state = _torch_file(flag, path)
  if not isinstance(state, dict) or "model_config" not in state:
    raise InputError(f"{flag} {path}: not a checkpoint of `predictor train`")


def use_device(device: str) -> str:
  """Hide the GPUs for a CPU run (before torch or Warp sees them); refuse a CUDA
  device that is not there rather than silently run on the CPU. Every command with
  --device calls it before it writes anything. Returns the torch device the envs and
  policies take ('cuda' is GPU 0)."""
  if device == "cpu":
    os.environ["CUDA_VISIBLE_DEVICES"] = ""
    return device
  import torch

  try:
    wanted = torch.device(device)
  except RuntimeError:
    raise InputError(
      f"--device {device}: not a torch device (cpu, cuda, cuda:1)"
    ) from None
  if wanted.type != "cuda":
    return device
  if not torch.cuda.is_available():
    raise InputError(
      f"--device {device}: torch sees no CUDA GPU here; use --device cpu"
    )
  if wanted.index is not None and wanted.index >= torch.cuda.device_count():
    raise InputError(
      f"--device {device}: torch sees {torch.cuda.device_count()} CUDA GPU(s) here"
    )
  return "cuda:0" if device == "cuda" else device


def check_windows_or_clips(flag: str, path: Path) -> None:
  """Refuse a path that is neither a windows .npz (`data build`'s) nor clips."""
  if not path.exists():
    raise InputError(
      f"{flag} {path}: no such windows file (.npz), clip (.csv) or clips directory"
    )
  if path.is_file() and path.suffix.lower() == ".npz":
    if not zipfile.is_zipfile(path):
      raise InputError(f"{flag} {path}: not an npz of windows (`data build`'s)")
    return
  check_clips(flag, path)


def load_mujoco_gl(flag: str = "") -> None:
  """Load mujoco with an OpenGL backend (mjlab's Linux default, EGL, unless
  MUJOCO_GL says otherwise), or refuse in one line: mujoco refuses a bad
  MUJOCO_GL as it loads, which would otherwise surface in a task import.
  `flag` ("--video: ") starts the message."""
  if sys.platform.startswith("linux"):
    os.environ.setdefault("MUJOCO_GL", "egl")
  try:
    import mujoco  # noqa: F401
  except RuntimeError as e:
    if "MUJOCO_GL" not in str(e):
      raise
    raise InputError(f"{flag}{e}; set MUJOCO_GL=egl (or osmesa)") from None
