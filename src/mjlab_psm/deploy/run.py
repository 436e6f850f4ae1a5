"""`mjlab-psm sim2sim`: eval's trials of each ONNX policy in plain MuJoCo, measured as eval measures.

The schedules are eval's (`mjlab_psm.eval.run.load_schedules`: the clips'
walking windows and the scripted ones) or one constant command; the trials
are eval's plan of them (`mjlab_psm.eval.protocol.plan`: nominal, with pushes
the disturbed one and the push envelope), clamped to the task's command
limits; every trial runs in the policy's own `Plant` (`build_plants`,
`rollout.run_trials`) and the metrics are eval's (`mjlab_psm.eval.measure`),
so that each figure means what it means in `mjlab-psm eval`.
"""

from __future__ import annotations

from collections.abc import Sequence
from contextlib import nullcontext
from dataclasses import asdict, dataclass

import numpy as np

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.deploy.config import Sim2SimCfg
from mjlab_psm.deploy.contract import PolicyContract
from mjlab_psm.deploy.observations import ObservationNoise
from mjlab_psm.deploy.plant import Plant
from mjlab_psm.deploy.report import headline
from mjlab_psm.deploy.rollout import run_trials
from mjlab_psm.deploy.viewer import live_viewer
from mjlab_psm.eval.measure import measure
from mjlab_psm.eval.metrics import StyleSigmas
from mjlab_psm.eval.protocol import ProtocolCfg, Trial, plan
from mjlab_psm.eval.rollout import Rollouts
from mjlab_psm.eval.run import _versions
from mjlab_psm.eval.schedules import Schedule, classify


@dataclass(frozen=True)
class PolicyRun:
  """One policy's trials and rollouts, in plan order."""

  name: str
  contract: PolicyContract
  plant: Plant
  trials: list[Trial]
  rollouts: Rollouts


def command_schedule(command: Sequence[float], duration_s: float) -> Schedule:
  """One constant (vx, vy, wz) command for `duration_s` at the control rate."""
  steps = round(duration_s * CONTROL_FPS)
  twist = np.tile(np.asarray(command, dtype=np.float64), (steps, 1))
  return Schedule("command", classify(twist), twist)


def build_plants(
  policies: dict[str, PolicyContract], cfg: Sim2SimCfg
) -> dict[str, Plant]:
  """Every policy's plant, before any trajectory: a file the robot model
  refuses stops the run at once."""
  return {name: Plant(contract, cfg.task) for name, contract in policies.items()}


def run_policy(
  name: str,
  contract: PolicyContract,
  plant: Plant,
  schedules: Sequence[Schedule],
  protocol: ProtocolCfg,
  cfg: Sim2SimCfg,
  pushes: bool = True,
  viewer: bool = False,
) -> PolicyRun:
  """Every planned trial of `schedules` for one policy (module doc); without
  `pushes` the nominal ones only; with `viewer`, shown live
  (`mjlab_psm.deploy.viewer`)."""
  trials = plan(schedules, protocol, plant.limits)
  if not pushes:
    trials = [t for t in trials if t.group == "nominal"]
  noise = ObservationNoise.from_task(cfg.task) if cfg.noise else None
  with live_viewer(plant) if viewer else nullcontext() as hook:
    rollouts = run_trials(
      plant,
      contract,
      [t.spec for t in trials],
      protocol.fall_height,
      noise,
      cfg.seed,
      progress=name,
      hook=hook,
    )
  return PolicyRun(name, contract, plant, trials, rollouts)


def metrics(runs: Sequence[PolicyRun], protocol: ProtocolCfg, cfg: Sim2SimCfg) -> dict:
  """metrics.json's content: eval's entry of every policy (`measure`) under
  "mujoco", its headline figures beside it (`mjlab_psm.deploy.report`)."""
  sigmas = StyleSigmas.from_style()
  policies = {}
  for run in runs:
    measured = measure(run.trials, run.rollouts, protocol, sigmas)
    entry = measured.named(cfg.task, None, str(run.contract.path)).to_json()
    policies[run.name] = {
      "policy": str(run.contract.path),
      "run_path": run.contract.run_path,
      **headline(entry),
      "mujoco": entry,
    }
  plant = runs[0].plant
  return {
    "protocol": {
      **asdict(protocol),
      **asdict(cfg),
      "simulator": "mujoco (C, mj_step)",
      "timestep": float(plant.model.opt.timestep),
      "decimation": plant.decimation,
      "versions": _versions(),
    },
    "policies": policies,
  }
