"""`mjlab-psm train`: a policy trained with mjlab (default: a short CPU run of G1-Velocity-PSM)."""

from __future__ import annotations

import shlex
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Literal

from mjlab_psm.inputs import (
  InputError,
  check_at_least,
  check_clips,
  check_policy_checkpoint,
  use_device,
)
from mjlab_psm.scripts import EMPTY_BY_DEFAULT

if TYPE_CHECKING:
  from mjlab.scripts.train import TrainConfig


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
  """An rsl-rl checkpoint (model_N.pt, e.g. carried back from the GPU) to continue from: its weights, optimiser and curriculum step counter."""
  fork_from: Path | None = None
  """G1-Velocity-PSM only: start from a G1-Velocity-Vanilla checkpoint of the locomotion-only phase (its critic widened for the style target, values unchanged: `mjlab_psm.tasks.fork`)."""
  motion_file: Path | None = None
  """Tracking tasks only (G1-Tracking, G1-Tracking-FullBody): the reference clip (LAFAN1-G1 CSV, BONES-SEED CSV, npz)."""
  predictor: Path | None = None
  """Tasks with PSM style terms only: the frozen predictor (`predictor train`'s predictor.pt); default: the bundled one. A run continues on the predictor it started with."""
  seed: int | None = None
  """PPO and environment seed; default: the task's."""
  save_interval: int | None = None
  """Iterations between checkpoints; default: the task's."""
  reward_weight: Annotated[dict[str, float], EMPTY_BY_DEFAULT] = field(
    default_factory=dict
  )
  """Full-strength weights of reward terms by name, e.g. `--reward-weight style_stride 2.5 style_step_period 2.5` (step terms stronger than the default's 1.5); the style curriculum ramps style terms to these (for other overrides use `mjlab train TASK --env....`)."""


def check(args: Train) -> dict | None:
  """Refuse bad flags and files before mjlab's import (`mjlab_psm.inputs`);
  returns the checkpoint the run starts from, read once, if any."""
  check_at_least("--num-envs", args.num_envs, 1)
  check_at_least("--iterations", args.iterations, 1)
  check_at_least("--save-interval", args.save_interval, 1)
  if args.resume_from is not None and args.fork_from is not None:
    raise InputError("--resume-from and --fork-from exclude each other")
  start = None
  if args.resume_from is not None:
    start = check_policy_checkpoint("--resume-from", args.resume_from)
  if args.fork_from is not None:
    start = check_policy_checkpoint("--fork-from", args.fork_from)
  if args.motion_file is not None:
    check_clips("--motion-file", args.motion_file)
  if args.predictor is not None:
    from mjlab_psm.predictor import load_predictor

    load_predictor(args.predictor)
  return start


def train_config(args: Train) -> TrainConfig:
  """mjlab's TrainConfig for `args` (a resumed or forked checkpoint staged under
  `args.log_root`)."""
  use_device(args.device)
  start_state = check(args)
  from mjlab.scripts.train import TrainConfig
  from mjlab.tasks.registry import list_tasks

  from mjlab_psm.tasks.weights import set_reward_weights

  if args.task not in list_tasks():
    known = ", ".join(list_tasks())
    raise InputError(f"--task: unknown task {args.task!r}; known: {known}")
  cfg = TrainConfig.from_task(args.task)
  cfg.env.scene.num_envs = args.num_envs
  cfg.agent.max_iterations = args.iterations
  if args.seed is not None:
    cfg.agent.seed = args.seed  # mjlab seeds the env from it
  if args.save_interval is not None:
    cfg.agent.save_interval = args.save_interval
  set_reward_weights(cfg.env, args.task, args.reward_weight)
  if args.motion_file is not None:
    from mjlab_psm.tasks.tracking.clip import use_clip

    use_clip(cfg.env, args.task, args.motion_file)
  if args.predictor is not None:
    from mjlab_psm.style.config import use_predictor

    use_predictor(cfg.env, args.task, args.predictor)
  start, widen, infos = args.resume_from, 0, {}
  if args.resume_from is not None:
    check_resume_keeps_predictor(cfg.env, start_state, args.resume_from)
  if args.fork_from is not None:
    from mjlab_psm.style.config import STATE
    from mjlab_psm.style.provenance import RECORD, predictor_record
    from mjlab_psm.tasks.fork import style_target_inputs

    start, widen = args.fork_from, style_target_inputs(cfg.env, args.task)
    infos = {RECORD: predictor_record(cfg.env.commands[STATE].predictor_path)}
  if start is not None:
    from mjlab_psm.tasks.fork import stage_checkpoint

    experiment_dir = Path(args.log_root) / cfg.agent.experiment_name
    run, checkpoint = stage_checkpoint(start_state, start, experiment_dir, widen, infos)
    cfg.agent.resume, cfg.agent.load_run, cfg.agent.load_checkpoint = (
      True,
      run,
      checkpoint,
    )
  gpu_ids = None if args.device == "cpu" else [0]
  return replace(cfg, log_root=args.log_root, gpu_ids=gpu_ids)


def check_resume_keeps_predictor(env_cfg, saved: dict, checkpoint: Path) -> None:
  """A PSM run continues on the predictor it was trained on
  (`style.provenance`): refused here, before any env is built, where the
  checkpoint `saved` (read from `checkpoint`) records one (one that does not
  may be Vanilla's, which the runner refuses with its own reason)."""
  from mjlab_psm.style import provenance
  from mjlab_psm.style.config import STATE

  state = env_cfg.commands.get(STATE)
  infos = saved.get("infos")
  if state is None or provenance.RECORD not in (infos or {}):
    return
  try:
    provenance.check_resumed_predictor(infos, state.predictor_path, checkpoint)
  except ValueError as e:
    raise InputError(f"--resume-from {e}") from None


def run_dirs(experiment_dir: Path) -> set[Path]:
  """The run directories under an experiment directory."""
  return {p for p in experiment_dir.glob("*") if p.is_dir()}


def report_run(run: Path, task: str, motion_file: Path | None) -> None:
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
      play += ["--motion-file", str(Path(motion_file).resolve())]
    print(f"replay it: {shlex.join(play)}")


def report_new_run(experiment_dir: Path, before: set[Path], task: str, motion_file):
  """`report_run` of the newest run directory that was not in `before`."""
  new = sorted(run_dirs(experiment_dir) - before, key=lambda p: p.stat().st_mtime)
  if new:
    report_run(new[-1], task, motion_file)


def run(args: Train) -> None:
  cfg = train_config(args)
  from mjlab.scripts.train import launch_training

  experiment_dir = Path(args.log_root) / cfg.agent.experiment_name
  before = run_dirs(experiment_dir)
  try:
    launch_training(args.task, cfg)
  except RuntimeError as e:
    if args.resume_from is None or "size mismatch" not in str(e):
      raise
    hint = ""
    if args.task == "G1-Velocity-PSM":
      hint = "; a G1-Velocity-Vanilla checkpoint starts a PSM run with --fork-from"
    raise InputError(
      f"--resume-from {args.resume_from}: its networks do not fit task "
      f"{args.task!r}'s{hint} ({str(e).splitlines()[0]})"
    ) from None
  report_new_run(experiment_dir, before, args.task, args.motion_file)
