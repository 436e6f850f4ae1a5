"""PSM's evaluation protocol: schedules, rollouts, disturbances, metrics, report.

    schedules = load_schedules(Path("clips"), ["walk1_subject2"], 10.0, None, True)
    metrics = evaluate(["ref=Mjlab-Velocity-Flat-Unitree-G1:model.pt"], schedules,
                       ProtocolCfg())
    write_report(metrics, Path("out"))

or `mjlab-psm eval --policy NAME=[TASK[@CLIP]:]PATH ... --clips DIR --out DIR`;
a tracking policy (`track=G1-Tracking@walk1_subject2:model.pt`) runs the
windows of the clip it tracks, following that clip. Trackers of one task
given one NAME, one per clip (`--policy track=G1-Tracking@walk1_subject2:a.pt
--policy track=G1-Tracking@walk3_subject2:b.pt`), are one method.
"""

from importlib import import_module

_MODULES = {
  "disturbances": (
    "Disturbance",
    "EnvelopeGrid",
    "apply_disturbances",
    "push",
    "standard_schedule",
  ),
  "dtw": ("dtw",),
  "config": ("EvalError", "ProtocolCfg", "RenderCfg"),
  "env": ("CommandLimits", "EvalEnv", "eval_env_cfg", "tracks_clip"),
  "metrics": ("StyleSigmas",),
  "policies": ("PolicySpec", "load_policy", "trained_tasks"),
  "protocol": ("Trial", "plan"),
  "measure": ("measure",),
  "results": ("EvalResults", "PolicyResult", "Trajectory"),
  "report": ("write_report",),
  "run": ("evaluate", "load_schedules", "run_report"),
  "rollout": ("Rollouts", "RolloutSpec", "run_rollouts"),
  "schedules": (
    "KINDS",
    "Schedule",
    "classify",
    "clip_schedules",
    "scripted_schedules",
  ),
}
"""Where each name of `__all__` lives: imported on first use, so that the
mjlab-free configs (`eval.config`) load without mjlab."""

_WHERE = {name: module for module, names in _MODULES.items() for name in names}

__all__ = sorted(_WHERE)


def __getattr__(name: str):
  if name not in _WHERE:
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
  # mjlab imports registered task packages (ours among them) when it first
  # loads; loading it before our submodules keeps that from re-entering a
  # half-imported one.
  import_module("mjlab")
  return getattr(import_module(f"{__name__}.{_WHERE[name]}"), name)
