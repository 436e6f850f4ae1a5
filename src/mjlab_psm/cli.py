"""`mjlab-psm`: data, predictor, evaluation and the default training job."""

from __future__ import annotations

import os
import shlex
import sys
import textwrap
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Literal

import tyro

from mjlab_psm.constants import PredictorFormat
from mjlab_psm.notices import torchscript_notices_hidden

if TYPE_CHECKING:
  from mjlab.scripts.train import TrainConfig


@dataclass
class DataBuild:
  """Build predictor training windows (history 25, horizon 10, 50 Hz) from clips."""

  clips: Path
  """A directory of clips (LAFAN1-G1 CSV, BONES-SEED G1 CSV or mjlab npz),
  searched recursively, or one clip file."""
  out: Path
  """Output .npz (windows, channel names, mirror tables, statistics)."""
  exclude: tuple[str, ...] = ()
  """Clip names (file stems) to leave out, e.g. held-out evaluation clips."""
  upper_highpass_s: float | None = None
  """Swing-only upper-body targets: mean pose + (angle - its centred moving
  average over this many seconds). Score such a model against raw targets."""


def data_build(args: DataBuild) -> None:
  from mjlab_psm.features.dataset import save_dataset, windows_from_clips

  data = windows_from_clips(
    args.clips, exclude=args.exclude, upper_highpass_s=args.upper_highpass_s
  )
  save_dataset(data, args.out)
  print(f"wrote {args.out}")


@dataclass
class DataClearContacts:
  """Move clips' arms out of the robot's body and write them as npz clips.

  For poses with a wrist in a hip, say (`mjlab_psm.motion.clearance`)."""

  clips: Path
  """A directory of clips (LAFAN1-G1 CSV, BONES-SEED G1 CSV or mjlab npz),
  or one clip file."""
  out: Path
  """Output directory: <clip name>.npz at 50 Hz, for every command that reads
  clips (data build, predictor train, eval, G1-Tracking's --motion-file)."""
  clearance: float = 0.01
  """Distance (m) kept between any two of the robot's collision geoms."""


def data_clear_contacts(args: DataClearContacts) -> None:
  from mjlab_psm.motion import load_clips, write_tracking_npz
  from mjlab_psm.motion.clearance import (
    ClearanceCfg,
    ClearanceReport,
    clear_self_contacts,
  )
  from mjlab_psm.robots import G1

  if args.out.resolve() == args.clips.resolve():
    raise ValueError(f"{args.out}: --out must not be the --clips directory")
  cfg = ClearanceCfg(clearance=args.clearance)  # refuses bad settings first
  clips = load_clips(args.clips)
  names = [clip.name for clip in clips]
  shared = sorted({n for n in names if names.count(n) > 1})
  if shared:
    raise ValueError(
      f"{args.clips}: clips {shared} share a name (in subfolders, or as .csv and "
      ".npz) and would overwrite each other's <name>.npz; rename them"
    )
  args.out.mkdir(parents=True, exist_ok=True)
  rows = []
  for clip in clips:
    cleared, report = clear_self_contacts(clip, G1, cfg)
    write_tracking_npz(cleared, args.out / f"{clip.name}.npz", G1)
    rows.append(report.row())
  print(ClearanceReport.header())
  print("\n".join(rows))
  print(f"wrote {len(clips)} clips to {args.out}")


@dataclass
class Train:
  """Train a policy with mjlab (default: a short CPU run of G1-Velocity-PSM)."""

  task: str = "G1-Velocity-PSM"
  """A registered task; an unknown name lists the known ones."""
  num_envs: int = 8
  """Parallel envs (4096 on a GPU)."""
  iterations: int = 3
  """PPO iterations (24 env steps each)."""
  device: Literal["cpu", "cuda"] = "cpu"
  """'cpu', or 'cuda' for GPU 0 (use `mjlab train` for multi-GPU)."""
  log_root: str = "logs/rsl_rl"
  """Runs land in LOG_ROOT/<experiment name>/<date>/."""
  resume_from: Path | None = None
  """An rsl-rl checkpoint (model_N.pt, e.g. carried back from the GPU) to
  continue from: its weights, optimiser and curriculum step counter."""
  fork_from: Path | None = None
  """G1-Velocity-PSM only: start from a G1-Velocity-Vanilla checkpoint of the
  locomotion-only phase (its critic widened for the style target, values
  unchanged: `mjlab_psm.tasks.fork`)."""
  motion_file: Path | None = None
  """Tracking tasks only (G1-Tracking, G1-Tracking-FullBody): the reference
  clip (LAFAN1-G1 CSV, BONES-SEED CSV, npz)."""
  predictor: Path | None = None
  """Tasks with PSM style terms only: the frozen predictor (`predictor train`'s
  predictor.pt); default: the bundled one. A run continues on the predictor it
  started with."""
  seed: int | None = None
  """PPO and environment seed (default: the task's)."""
  save_interval: int | None = None
  """Iterations between checkpoints (default: the task's)."""
  reward_weight: dict[str, float] = field(default_factory=dict)
  """Full-strength weights of reward terms by name, e.g. `--reward-weight
  style_step_length 1.0`; the style curriculum ramps to these (for other
  overrides use `mjlab train TASK --env....`)."""


def _use_device(device: str) -> str:
  """Hide the GPUs for a CPU run (before torch or Warp sees them); refuse a
  CUDA device that is not there rather than silently run on the CPU. Every
  command with --device calls it before it writes anything. Returns the torch
  device the envs and policies take ('cuda' is GPU 0)."""
  if device == "cpu":
    os.environ["CUDA_VISIBLE_DEVICES"] = ""
    return device
  import torch

  try:
    wanted = torch.device(device)
  except RuntimeError:
    raise ValueError(
      f"--device {device}: not a torch device (cpu, cuda, cuda:1)"
    ) from None
  if wanted.type != "cuda":
    return device
  if not torch.cuda.is_available():
    raise ValueError(
      f"--device {device}: torch sees no CUDA GPU here; use --device cpu"
    )
  if wanted.index is not None and wanted.index >= torch.cuda.device_count():
    raise ValueError(
      f"--device {device}: torch sees {torch.cuda.device_count()} CUDA GPU(s) here"
    )
  return "cuda:0" if device == "cuda" else device


def train_config(args: Train) -> TrainConfig:
  """mjlab's TrainConfig for `args` (a resumed or forked checkpoint staged
  under `args.log_root`)."""
  _use_device(args.device)
  if args.predictor is not None:
    from mjlab_psm.predictor import load_predictor

    load_predictor(args.predictor)  # a bad file refused before mjlab's slow import
  from dataclasses import replace

  from mjlab.scripts.train import TrainConfig
  from mjlab.tasks.registry import list_tasks

  if args.task not in list_tasks():
    raise ValueError(f"unknown task {args.task!r}; known: {', '.join(list_tasks())}")
  cfg = TrainConfig.from_task(args.task)
  cfg.env.scene.num_envs = args.num_envs
  cfg.agent.max_iterations = args.iterations
  if args.seed is not None:
    cfg.agent.seed = args.seed  # mjlab seeds the env from it
  if args.save_interval is not None:
    cfg.agent.save_interval = args.save_interval
  unknown = sorted(set(args.reward_weight) - set(cfg.env.rewards))
  if unknown:
    raise ValueError(
      f"--reward-weight: task {args.task!r} has no reward term {unknown}; "
      f"known: {', '.join(cfg.env.rewards)}"
    )
  for name, weight in args.reward_weight.items():
    cfg.env.rewards[name].weight = weight
  if args.motion_file is not None:
    from mjlab_psm.tasks.tracking.clip import use_clip

    use_clip(cfg.env, args.task, args.motion_file)
  if args.predictor is not None:
    from mjlab_psm.style.config import use_predictor

    use_predictor(cfg.env, args.task, args.predictor)
  if args.resume_from is not None and args.fork_from is not None:
    raise ValueError("--resume-from and --fork-from exclude each other")
  start, widen = args.resume_from, 0
  if args.fork_from is not None:
    from mjlab_psm.tasks.fork import style_target_inputs

    start, widen = args.fork_from, style_target_inputs(cfg.env, args.task)
  if start is not None:
    from mjlab_psm.tasks.fork import stage_checkpoint

    experiment_dir = Path(args.log_root) / cfg.agent.experiment_name
    run, checkpoint = stage_checkpoint(start, experiment_dir, widen)
    cfg.agent.resume, cfg.agent.load_run, cfg.agent.load_checkpoint = (
      True,
      run,
      checkpoint,
    )
  gpu_ids = None if args.device == "cpu" else [0]
  return replace(cfg, log_root=args.log_root, gpu_ids=gpu_ids)


def _run_dirs(experiment_dir: Path) -> set[Path]:
  return {p for p in experiment_dir.glob("*") if p.is_dir()}


def _report_run(run: Path, task: str, motion_file: Path | None) -> None:
  """Say what a training run wrote (mjlab's runner: model_N.pt, <run>.onnx and
  TensorBoard events in the run directory) and the command that replays it."""
  numbered = [p for p in run.glob("model_*.pt") if p.stem[6:].isdigit()]
  checkpoints = sorted(numbered, key=lambda p: int(p.stem[6:]))
  print(f"wrote {run}/")
  if checkpoints:
    print(f"  checkpoint   {checkpoints[-1]}")
  for onnx in sorted(run.glob("*.onnx")):
    print(f"  ONNX policy  {onnx}")
  if any(run.glob("events.out.tfevents.*")):
    print(f"  TensorBoard  tensorboard --logdir {shlex.quote(str(run))}")
  if checkpoints:
    play = ["mjlab", "play", task, "--checkpoint-file", str(checkpoints[-1])]
    if motion_file is not None:
      play += ["--motion-file", str(motion_file.resolve())]
    print(f"replay it: {shlex.join(play)}")


def train(args: Train) -> None:
  cfg = train_config(args)
  from mjlab.scripts.train import launch_training

  experiment_dir = Path(args.log_root) / cfg.agent.experiment_name
  before = _run_dirs(experiment_dir)
  try:
    launch_training(args.task, cfg)
  except RuntimeError as e:
    if args.resume_from is None or "size mismatch" not in str(e):
      raise
    hint = ""
    if args.task == "G1-Velocity-PSM":
      hint = "; a G1-Velocity-Vanilla checkpoint starts a PSM run with --fork-from"
    raise ValueError(
      f"--resume-from {args.resume_from}: its networks do not fit task "
      f"{args.task!r}'s{hint} ({str(e).splitlines()[0]})"
    ) from None
  new = sorted(_run_dirs(experiment_dir) - before, key=lambda p: p.stat().st_mtime)
  if new:
    _report_run(new[-1], args.task, args.motion_file)


@dataclass
class PredictorTrain:
  """Train the motion predictor and export it (TorchScript + model card)."""

  data: Path
  """Windows (.npz from `data build`), a directory of clips or one .csv clip."""
  out: Path
  """Output directory: predictor.pt, predictor.md, checkpoints/, tensorboard/."""
  updates: int = 45_000
  """Gradient updates (the paper's schedule: 45,000)."""
  device: str = "cpu"
  """Torch device, e.g. 'cpu' or 'cuda' (the paper's 45,000 updates: about
  an hour on one GPU; pass fewer --updates for a CPU run)."""
  seed: int = 0
  """Initialisation and window-sampling seed."""
  exclude: tuple[str, ...] = ()
  """Clip names to leave out when --data is a directory (held-out clips)."""
  val_clips: tuple[str, ...] = ()
  """Validation clips (split by clip); default: the last training clip."""
  symmetry: bool = True
  """The mirror-symmetry loss; `--no-symmetry` is the ablation without it."""
  mirror_augment: bool = False
  """Mirror each sampled window with probability 1/2 (`TrainConfig.mirror_augment`)."""
  center_history: bool = False
  """Feed the GRU each window's joints minus their window mean (a new model;
  ignored with --resume-from, which keeps the checkpoint's model config)."""
  calibrate: bool = False
  """Shrink the exported forecast toward the training mean, per channel, by
  factors fitted on the validation clips: lower RMSE on unseen subjects,
  damped arm swing (`TrainConfig.calibrate`)."""
  keep_last: bool = False
  """Export the last update's weights instead of those with the lowest
  validation loss (`TrainConfig.keep_best`)."""
  resume_from: Annotated[Path | None, tyro.conf.arg(aliases=("--resume",))] = None
  """Checkpoint to continue from (same data and split), as `train
  --resume-from` does for policies."""
  file_format: PredictorFormat = "torchscript"
  """predictor.pt as TorchScript (loads with plain `torch.jit.load`) or as a
  state dict (loads with `mjlab_psm.predictor.load_predictor`, no TorchScript)."""


def predictor_train(args: PredictorTrain) -> None:
  _use_device(args.device)
  from mjlab_psm.predictor import PredictorConfig, TrainConfig, format_table
  from mjlab_psm.predictor import train as train_predictor

  cfg = TrainConfig(
    updates=args.updates,
    device=args.device,
    seed=args.seed,
    val_clips=args.val_clips or None,
    lambda_sym_max=TrainConfig.lambda_sym_max if args.symmetry else 0.0,
    calibrate=args.calibrate,
    keep_best=not args.keep_last,
    mirror_augment=args.mirror_augment,
  )
  from mjlab_psm.features.dataset import windows_source

  result = train_predictor(
    windows_source(args.data, exclude=args.exclude),
    args.out,
    cfg,
    model_cfg=PredictorConfig(center_history=True) if args.center_history else None,
    resume=args.resume_from,
    file_format=args.file_format,
  )
  print(format_table(result.metrics))
  print(f"exported the weights of update {result.selected_step} of {result.step}")
  print(f"wrote {result.predictor_path} and {result.model_card_path}")


@dataclass
class PredictorEval:
  """Evaluate a predictor on clips against mean-pose and linear baselines."""

  clips: Path
  """Directory of clips, one .csv clip or an .npz of windows to evaluate on."""
  clip_names: Annotated[tuple[str, ...], tyro.conf.arg(aliases=("--names",))] = ()
  """Only these clips (file stems) of --clips, as in `eval --clip-names`
  (default: all, the predictor's training clips included, which flatters the
  figures: name the held-out ones)."""
  predictor: Path | None = None
  """Predictor file (`predictor train`'s predictor.pt); default: the bundled one."""
  train_data: Path | None = None
  """Where the linear baseline is fitted: windows .npz, or a clips directory
  (only the predictor's training clips in it are used); default: --clips."""
  json: Path | None = None
  """Write the results here as JSON."""
  card: Path | None = None
  """Append the results as a section to this model card (markdown)."""


def predictor_eval(args: PredictorEval) -> None:
  import json

  from mjlab_psm.constants import bundled_predictor_path
  from mjlab_psm.features.dataset import training_windows, windows_source
  from mjlab_psm.predictor import evaluate_predictor, format_table, load_predictor

  loaded = load_predictor(args.predictor or bundled_predictor_path())
  train_source = args.train_data
  if train_source is None and args.clips.is_dir():
    train_source = args.clips
  train_data = None
  if train_source is not None:
    train_data = training_windows(train_source, loaded.metadata)
  results = evaluate_predictor(
    loaded, windows_source(args.clips, names=args.clip_names), train_data=train_data
  )
  print(format_table(results))
  if args.json:
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(results, indent=2))
    print(f"wrote {args.json}")
  if args.card:
    from mjlab_psm.predictor.card import evaluation_section

    clips = list(args.clip_names) or [args.clips.name]
    with args.card.open("a") as f:
      f.write("\n" + evaluation_section(results, clips))
    print(f"appended the results to {args.card}")


@dataclass
class Eval:
  """Evaluate policies: style DTW, velocity tracking, falls and push recovery."""

  policy: tyro.conf.UseAppendAction[tuple[str, ...]]
  """NAME=[TASK[@CLIP]:]PATH (.pt, .onnx or 'zero'); TASK default:
  G1-Velocity-Vanilla. A tracking task needs @CLIP, the stem of the evaluated
  clip it tracks (e.g. G1-Tracking@walk1_subject2:model_500.pt): it runs that
  clip's windows only, following the clip, with the same pushes. One NAME
  given for trackers of one task on different clips (one policy per clip) is
  one method, their trajectories pooled."""
  clips: Path
  """Directory of clips (or one clip file) whose walking gives the schedules
  (and the clips that tracking policies play)."""
  out: Path
  """Output directory: metrics.json, report.md, PNG figures."""
  clip_names: tuple[str, ...] = ("walk1_subject2", "walk3_subject2")
  """Clip names (file stems) in --clips to use; empty: all (default: held-out)."""
  device: Literal["cpu", "cuda"] = "cpu"
  """'cpu' or 'cuda' (GPU 0)."""
  num_envs: int = 64
  """Parallel envs (trajectories run in batches of this size)."""
  seeds: int = 2
  """Replicas of every trajectory."""
  duration_s: float = 10.0
  """Length of every schedule after the 1 s warm-up."""
  max_windows: int | None = None
  """At most this many schedules per clip (default: all windows)."""
  scripted: bool = True
  """Also run the scripted schedules (forward, lateral, turns, accel-decel;
  velocity tasks only)."""
  envelope: Literal["full", "small", "none"] = "full"
  """Push envelope: 8 directions x 5 impulses, 2 x 2 for quick runs, or none
  (walking forward at 0.5 m/s; a tracking policy along its clip)."""
  push_impulse: float = 40.0
  """Impulse (N s) of the scheduled pushes (1.2 m/s on the G1)."""
  seed: int = 0
  """Base seed of the envs' randomisation and resets."""


def eval_policies(args: Eval) -> None:
  device = _use_device(args.device)
  from mjlab_psm.eval.protocol import ProtocolCfg
  from mjlab_psm.eval.run import run_report

  cfg = ProtocolCfg(
    duration_s=args.duration_s,
    seeds=args.seeds,
    envelope=args.envelope,
    push_impulse=args.push_impulse,
  )
  run_report(
    args.policy,
    args.clips,
    args.out,
    cfg,
    clip_names=args.clip_names,
    max_windows=args.max_windows,
    scripted=args.scripted,
    device=device,
    num_envs=args.num_envs,
    seed=args.seed,
  )


@dataclass
class RewardBalance:
  """Price the clips' gait in a task's reward, beside a policy's on the same windows.

  Each clip window is replayed kinematically with its velocity schedule as the
  command, and every reward term's rate (weight x value per second) is printed
  for the replay and, if given, for the policy's nominal trial of the window
  (`mjlab_psm.eval.balance`): a positive total difference means the reward
  prefers the human gait."""

  clips: Path
  """A directory of clips (or one clip file) whose walking windows are replayed."""
  task: str = "G1-Velocity-PSM"
  """A velocity task (registered); its play config's full-strength weights."""
  policy: Path | None = None
  """A checkpoint (.pt) or ONNX policy of the task to roll out on the same windows."""
  clip_names: tuple[str, ...] = ("walk1_subject2", "walk3_subject2")
  """Clip names (file stems) in --clips to use; empty: all (default: held-out)."""
  kinds: tuple[str, ...] = ()
  """Window kinds to keep (forward, lateral, turn, accel_decel); empty: all."""
  cleared: bool = False
  """Clear the clips' arm self-contacts first (`data clear-contacts`)."""
  clearance: float = 0.01
  """With --cleared: distance (m) kept between the robot's collision geoms."""
  duration_s: float = 10.0
  """Length of every window."""
  max_windows: int | None = None
  """At most this many windows per clip (default: all)."""
  device: Literal["cpu", "cuda"] = "cpu"
  out: Path | None = None
  """Write the result as JSON here."""


def reward_balance(args: RewardBalance) -> None:
  device = _use_device(args.device)
  import json

  from mjlab_psm.eval.balance import (
    balance,
    balance_windows,
    check_velocity_task,
    summary,
    table,
  )
  from mjlab_psm.eval.policies import PolicySpec

  check_velocity_task(args.task)
  policy = None
  if args.policy is not None:  # the file checked before the slow work
    policy = PolicySpec.parse(f"policy={args.task}:{args.policy}")
  clips, schedules = balance_windows(
    args.clips,
    args.clip_names,
    args.duration_s,
    args.max_windows,
    args.kinds,
    args.clearance if args.cleared else None,
  )
  result = balance(args.task, schedules, clips, policy, device)
  result["clips"] = list(clips)
  result["cleared"] = args.clearance if args.cleared else None
  print(table(result))
  print()
  print(summary(result))
  if args.out is not None:
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1))
    print(f"wrote {args.out}")


@dataclass
class Render:
  """Videos of policies beside the clip: one clip window, rendered headless.

  The clip is replayed kinematically and every policy rolled out on the
  window's velocity schedule (its nominal trial in `eval`), then each robot is
  rendered in its own panel, with a camera that follows it, tiled side by
  side: <window>.mp4, <window>_filmstrip.png (one row per robot) and, with
  --gif, <window>.gif (`mjlab_psm.eval.render`). Rendering needs an OpenGL
  backend: MUJOCO_GL=egl (mjlab's default on Linux) or osmesa."""

  policy: tyro.conf.UseAppendAction[tuple[str, ...]]
  """NAME=[TASK[@CLIP]:]PATH (.pt, .onnx or 'zero'), as in `eval`."""
  clips: Path
  """Directory of clips (or one clip file) whose walking gives the windows."""
  out: Path
  """Output directory."""
  clip_names: tuple[str, ...] = ("walk1_subject2", "walk3_subject2")
  """Clip names (file stems) in --clips to use; empty: all."""
  window: str | None = None
  """The window to render by name (as in `eval`'s metrics.json trajectories,
  for the same --duration-s); default: the first window of --kind."""
  kind: Literal["forward", "lateral", "turn", "accel_decel"] = "forward"
  duration_s: float = 10.0
  """Length of the windows (after the 1 s warm-up, which is not shown)."""
  pushes: bool = False
  """Roll out the disturbed trial instead (eval's push schedule), the pushes
  marked."""
  push_impulse: float = 40.0
  """Impulse (N s) of the scheduled pushes."""
  width: int = 360
  """Pixels of one panel (even)."""
  height: int = 480
  fps: float = 25.0
  """Video frame rate (a divisor of 50)."""
  shadows: bool = True
  """Cast shadows (most of a CPU frame's time)."""
  strip_frames: int = 6
  """Frames (evenly spaced times) in the filmstrip."""
  gif: bool = False
  """Also write a GIF, at --gif-fps and --gif-scale of the video's size."""
  gif_fps: float = 12.5
  gif_scale: float = 0.5
  device: Literal["cpu", "cuda"] = "cpu"
  """Where the policies run: 'cpu' or 'cuda' (GPU 0); rendering is OpenGL's."""
  seed: int = 0
  """Seed of the envs' randomisation and resets."""


def render(args: Render) -> None:
  device = _use_device(args.device)
  # mujoco refuses a bad MUJOCO_GL when it loads: load it first (with mjlab's
  # Linux default), so that this is said in one line, not in a task import.
  if sys.platform.startswith("linux"):
    os.environ.setdefault("MUJOCO_GL", "egl")
  try:
    import mujoco  # noqa: F401
  except RuntimeError as e:
    if "MUJOCO_GL" not in str(e):
      raise
    raise ValueError(f"{e}; set MUJOCO_GL=egl (or osmesa)") from None
  from mjlab_psm.eval.protocol import ProtocolCfg
  from mjlab_psm.eval.render import RenderCfg, render_window

  cfg = RenderCfg(
    width=args.width,
    height=args.height,
    fps=args.fps,
    shadows=args.shadows,
    strip_frames=args.strip_frames,
    gif=args.gif,
    gif_fps=args.gif_fps,
    gif_scale=args.gif_scale,
  )
  protocol = ProtocolCfg(duration_s=args.duration_s, push_impulse=args.push_impulse)
  paths = render_window(
    args.policy,
    args.clips,
    args.out,
    cfg,
    protocol,
    clip_names=args.clip_names,
    window=args.window,
    kind=args.kind,
    pushes=args.pushes,
    device=device,
    seed=args.seed,
  )
  print("wrote " + ", ".join(str(p) for p in paths))


@dataclass
class Export:
  """Export a checkpoint (e.g. carried back from the GPU) as the task's ONNX policy."""

  checkpoint: Path
  """An rsl-rl checkpoint (model_N.pt, full or slim; GPU ones load on CPU)."""
  out: Path
  """Output .onnx file."""
  task: str = "G1-Velocity-PSM"
  """The task the checkpoint was trained on."""
  motion_file: Path | None = None
  """Tracking tasks only (G1-Tracking, G1-Tracking-FullBody): the clip the
  policy tracks."""
  slim_checkpoint: Path | None = None
  """Also write the checkpoint without Adam's moments here (~1.8 MB instead of
  ~5.3 MB for G1; resumes with fresh moments)."""


def export(args: Export) -> None:
  os.environ["CUDA_VISIBLE_DEVICES"] = ""
  from mjlab_psm.tasks.export import export_onnx, slim_checkpoint

  path = export_onnx(args.task, args.checkpoint, args.out, args.motion_file)
  print(f"wrote {path}")
  if args.slim_checkpoint is not None:
    print(f"wrote {slim_checkpoint(args.checkpoint, args.slim_checkpoint)}")


COMMANDS: dict[str, tuple[type, Callable]] = {
  "train": (Train, train),
  "export": (Export, export),
  "data build": (DataBuild, data_build),
  "data clear-contacts": (DataClearContacts, data_clear_contacts),
  "predictor train": (PredictorTrain, predictor_train),
  "predictor eval": (PredictorEval, predictor_eval),
  "eval": (Eval, eval_policies),
  "reward-balance": (RewardBalance, reward_balance),
  "render": (Render, render),
}


USAGE_COLUMNS = 88
"""Width `mjlab-psm --help` wraps the command summaries to."""


def _usage() -> str:
  lines = ["usage: mjlab-psm COMMAND [OPTIONS]", "", "commands:"]
  width = max(map(len, COMMANDS)) + 4
  for name, (cfg, _) in COMMANDS.items():
    summary = (cfg.__doc__ or "").split("\n\n")[0]
    lines.append(
      textwrap.fill(
        " ".join(summary.split()),
        USAGE_COLUMNS,
        initial_indent=f"  {name:<{width - 2}}",
        subsequent_indent=" " * width,
      )
    )
  lines.append("\nRun 'mjlab-psm COMMAND --help' for its options.")
  return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
  argv = sys.argv[1:] if argv is None else argv
  for name, (cfg, func) in COMMANDS.items():
    words = name.split()
    if argv[: len(words)] == words:
      args = tyro.cli(cfg, args=argv[len(words) :], prog=f"mjlab-psm {name}")
      try:
        with torchscript_notices_hidden():
          func(args)
      # Bad clips raise ClipError, a ValueError: importing it here would
      # import mjlab and make every --help take seconds.
      except (FileNotFoundError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        sys.exit(1)
      return
  asked = not argv or argv[0] in ("-h", "--help")
  if not asked:
    groups = {name.split()[0] for name in COMMANDS if " " in name}
    given = " ".join(argv[:2] if argv[0] in groups else argv[:1])
    print(f"error: unknown command {given!r}\n", file=sys.stderr)
  print(_usage(), file=sys.stdout if asked else sys.stderr)
  sys.exit(0 if asked else 2)


if __name__ == "__main__":
  os.environ.setdefault("MJLAB_WARP_QUIET", "1")
  main()
