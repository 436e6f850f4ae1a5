"""Our tasks' runners: mjlab's velocity runner, saving when stopped.

A training run cut short by SIGTERM (`timeout`, a scheduler's time limit)
would lose the iterations since its last periodic checkpoint:
`SavesWhenStopped` turns SIGTERM into one last `model_<iteration>.pt`.

The PSM state is a command term only so that it advances every step; the
policy never observes it. PSM's exported ONNX metadata therefore lists the
commands a deployment must supply (the twist), exactly as Vanilla's does.
"""

from __future__ import annotations

import os
import signal
import threading
from pathlib import Path

import onnx
from mjlab.tasks.velocity.rl import VelocityOnPolicyRunner

from mjlab_psm.style.config import STATE
from mjlab_psm.style.provenance import RECORD, check_resumed_predictor

TRAINING_ONLY_COMMANDS = (STATE,)


def drop_training_only_commands(onnx_path: Path) -> None:
  model = onnx.load(str(onnx_path))
  for entry in model.metadata_props:
    if entry.key == "command_names":
      names = [n for n in entry.value.split(",") if n not in TRAINING_ONLY_COMMANDS]
      entry.value = ",".join(names)
  onnx.save(model, str(onnx_path))


class TrainingStopped(BaseException):
  """SIGTERM arrived during `learn`; a BaseException, like KeyboardInterrupt,
  so that no library's `except Exception` swallows it."""


def check_curriculum_clock(env_cfg, num_steps_per_env: int) -> None:
  """Refuse a run whose curriculum would convert its PPO-iteration thresholds
  with another step count than the runner's: with `--agent.num-steps-per-env
  48` and the default 24, style would come in at half the iterations."""
  for name, term in (env_cfg.curriculum or {}).items():
    steps = term.params.get("steps_per_iteration")
    if steps is not None and steps != num_steps_per_env:
      raise ValueError(
        f"curriculum term {name!r} counts {steps} env steps per PPO iteration, "
        f"the runner {num_steps_per_env} (num_steps_per_env); set "
        f"--env.curriculum.{name}.params.steps-per-iteration {num_steps_per_env}"
      )


class SavesWhenStopped(VelocityOnPolicyRunner):
  """On SIGTERM, finish the current iteration, save its weights, optimiser and
  step counter as `model_<iteration>.pt` (the name rsl-rl's final save uses),
  then exit with 143.

  The handler only sets a flag; the stop happens right after the iteration is
  logged. Raising from the handler itself could land inside a finaliser or a
  library's `except Exception` (mjlab's ONNX export has one), which would
  swallow the stop and train on; it would also save a half-applied update."""

  def __init__(self, env, train_cfg: dict, *args, **kwargs):
    check_curriculum_clock(env.unwrapped.cfg, train_cfg["num_steps_per_env"])
    super().__init__(env, train_cfg, *args, **kwargs)

  def learn(self, *args, **kwargs):
    if threading.current_thread() is not threading.main_thread():
      return super().learn(*args, **kwargs)  # signals reach the main thread only
    stop = threading.Event()
    previous = signal.signal(signal.SIGTERM, lambda *_: stop.set())
    log = self.logger.log

    def log_then_stop(*log_args, **log_kwargs):
      log(*log_args, **log_kwargs)
      if stop.is_set():
        raise TrainingStopped

    self.logger.log = log_then_stop
    try:
      return super().learn(*args, **kwargs)
    except TrainingStopped:
      if self.logger.writer is not None:  # the rank that saves
        it = self.current_learning_iteration
        self.save(os.path.join(self.logger.log_dir, f"model_{it}.pt"))
        self.logger.stop_logging_writer()
        print(f"stopped by SIGTERM: saved model_{it}.pt", flush=True)
      raise SystemExit(128 + signal.SIGTERM) from None
    finally:
      del self.logger.log  # the class's method again
      signal.signal(signal.SIGTERM, previous)


class PsmOnPolicyRunner(SavesWhenStopped):
  """Saves the predictor's record in every checkpoint and continues a
  checkpoint only on the predictor it was trained on (`style.provenance`)."""

  def save(self, path: str, infos=None):
    state = self.env.unwrapped.command_manager.get_term(STATE)
    super().save(path, {**(infos or {}), RECORD: state.predictor_record})
    _, _, onnx_path = self._get_export_paths(path)
    if onnx_path.exists():
      drop_training_only_commands(onnx_path)

  def load(self, path: str, load_cfg: dict | None = None, *args, **kwargs) -> dict:
    infos = super().load(path, load_cfg, *args, **kwargs)
    if load_cfg is None:  # the whole training state: the run goes on
      state = self.env.unwrapped.command_manager.get_term(STATE)
      check_resumed_predictor(infos, state.cfg.predictor_path, path)
    return infos
