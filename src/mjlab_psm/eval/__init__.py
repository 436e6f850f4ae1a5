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

# mjlab imports registered task packages (ours among them) when it first loads;
# loading it before our submodules keeps that from re-entering a half-imported one.
import mjlab  # noqa: F401, I001


from mjlab_psm.eval.disturbances import (
  Disturbance,
  EnvelopeGrid,
  apply_disturbances,
  push,
  standard_schedule,
)
from mjlab_psm.eval.dtw import dtw
from mjlab_psm.eval.env import (
  CommandLimits,
  EvalEnv,
  EvalError,
  eval_env_cfg,
  tracks_clip,
)
from mjlab_psm.eval.metrics import StyleSigmas
from mjlab_psm.eval.policies import PolicySpec, load_policy, trained_tasks
from mjlab_psm.eval.protocol import ProtocolCfg, Trial, measure, plan
from mjlab_psm.eval.report import write_report
from mjlab_psm.eval.run import evaluate, load_schedules, run_report
from mjlab_psm.eval.rollout import Rollouts, RolloutSpec, run_rollouts
from mjlab_psm.eval.schedules import (
  KINDS,
  Schedule,
  classify,
  clip_schedules,
  scripted_schedules,
)

__all__ = [
  "KINDS",
  "CommandLimits",
  "Disturbance",
  "EnvelopeGrid",
  "EvalEnv",
  "EvalError",
  "PolicySpec",
  "ProtocolCfg",
  "RolloutSpec",
  "Rollouts",
  "Schedule",
  "StyleSigmas",
  "Trial",
  "apply_disturbances",
  "classify",
  "clip_schedules",
  "dtw",
  "eval_env_cfg",
  "evaluate",
  "load_policy",
  "load_schedules",
  "measure",
  "plan",
  "push",
  "run_report",
  "run_rollouts",
  "scripted_schedules",
  "standard_schedule",
  "trained_tasks",
  "tracks_clip",
  "write_report",
]
