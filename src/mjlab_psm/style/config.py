"""Add PSM's style terms to any mjlab velocity task config, in one call.

    cfg = my_velocity_env_cfg()
    add_psm_style(cfg)                      # bundled G1 predictor, defaults below
    add_psm_style(cfg, PsmStyleCfg(upper_weight=2.0, predictor_path="my.pt"))

After that, every hyper-parameter is an ordinary mjlab config entry, so the
CLI overrides it in mjlab's tyro style, e.g.
`--env.rewards.style_upper_body.weight 2.0` or
`--env.commands.psm.predictor-path my.pt`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from mjlab.envs import ManagerBasedRlEnvCfg
from mjlab.managers.curriculum_manager import CurriculumTermCfg
from mjlab.managers.observation_manager import ObservationTermCfg
from mjlab.managers.reward_manager import RewardTermCfg
from mjlab.tasks.velocity import mdp as vel_mdp

from mjlab_psm.constants import GAIT_NAMES
from mjlab_psm.features.layout import FeatureLayout
from mjlab_psm.robots import ROBOTS
from mjlab_psm.style.curriculum import style_curriculum
from mjlab_psm.style.predictor_io import load_style_predictor
from mjlab_psm.style.rewards import (
  HumanSteps,
  HumanSwing,
  style_arm_swing,
  style_gait,
  style_step,
  style_upper_body,
)
from mjlab_psm.style.state import TWIST, StyleStateCfg
from mjlab_psm.style.steering import turn_rate_term

STATE = "psm"
"""Name of the StyleState command term."""
STYLE_TARGET = "style_target"
"""Name of the critic's observation of the style target (`critic_sees_target`)."""


@dataclass
class PsmStyleCfg:
  predictor_path: str = ""
  """Predictor file (`predictor train`'s predictor.pt); empty: the bundled one."""
  twist_command_name: str = TWIST
  upper_weight: float = 1.5
  upper_sigma: dict[str, float] = field(
    default_factory=lambda: {
      "waist_.*": 0.2,
      ".*_shoulder_.*": 0.3,
      ".*_elbow_.*": 0.3,
      ".*_wrist_.*": 0.4,
    }
  )
  """Per-joint kernel widths (rad) of r_up."""
  arm_swing_weight: float = 0.5
  """Weight of `style_arm_swing`: the shoulders' swing, at least the clips' at
  the commanded speed, ramped in with the upper-body style (docs/reward.md).
  0 leaves the swing to r_up alone."""
  arm_swing_sigma: float = 0.05
  """Kernel width (rad) of the swing's (std's) shortfall."""
  human_swing: HumanSwing = field(default_factory=HumanSwing)
  """The clips' shoulder swing by commanded speed."""
  turn_rate_weight: float = 2.0
  """Weight of `track_turn_rate`, the yaw rate over a gait cycle
  (`style/steering.py`), on from `upper_iters[0]`: a human gait sways the
  pelvis, which hides steering from an instantaneous yaw-rate reward. It
  replaces a task's own `track_turn_rate`; 0 leaves the task's as it is."""
  turn_rate_std: float | None = None
  """Its kernel width (rad/s); None: the task's `track_angular_velocity` std."""
  gait_weight: float = 0.5
  """Weight of each of the 8 gait-descriptor rewards."""
  gait_sigma: dict[str, float] = field(
    default_factory=lambda: {
      "step_length": 0.1,
      "step_width": 0.05,
      "left_foot_pitch": 0.25,
      "right_foot_pitch": 0.25,
      "left_foot_yaw": 0.2,
      "right_foot_yaw": 0.2,
      "root_height": 0.04,
      "duty_cycle": 0.15,
    }
  )
  """Kernel width of each gait descriptor (m, rad or fraction)."""
  step_weight: float = 1.5
  """Weight of each of the two step rewards (`style_stride`, `style_step_period`):
  the latest touchdown's stride and period against the clips' at the
  commanded speed. 0 leaves them out."""
  stride_sigma: float = 0.2
  """Kernel width (m) of the stride reward."""
  period_sigma: float = 0.2
  """Kernel width (s) of the step-period reward."""
  human_steps: HumanSteps = field(default_factory=HumanSteps)
  """The clips' stride and period by commanded speed."""
  upper_iters: tuple[float, float] = (300.0, 500.0)
  """PPO iterations over which the upper-body style ramps in (none before)."""
  gait_iters: tuple[float, float] = (300.0, 600.0)
  """PPO iterations over which the gait and step rewards ramp in."""
  shaping_floor: float = 0.25
  """Share of the generic shaping weights left once style is fully in."""
  steps_per_iteration: int = 24
  """rsl-rl's num_steps_per_env, to convert iterations to env steps."""
  upper_shaping_terms: tuple[str, ...] = ()
  """Reward terms that pull the upper body elsewhere (an upper-body posture
  term): faded to `shaping_floor` as the upper-body style comes in. A
  full-body posture term fights r_up: split it first (`split_posture`)."""
  gait_shaping_terms: tuple[str, ...] = ()
  """Generic gait-phase shaping (swing height, clearance): faded likewise as
  the gait style comes in."""
  critic_sees_target: bool = True
  """Give the critic (never the actor) the current style target."""


def add_psm_style(cfg: ManagerBasedRlEnvCfg, style: PsmStyleCfg | None = None) -> None:
  """Add the state, the style rewards and their curriculum to `cfg`, in place."""
  style = style or PsmStyleCfg()
  _check_fits(cfg, style)
  cfg.commands[STATE] = StyleStateCfg(
    predictor_path=style.predictor_path, twist_command_name=style.twist_command_name
  )
  cfg.rewards["style_upper_body"] = RewardTermCfg(
    func=style_upper_body,
    weight=style.upper_weight,
    params={"command_name": STATE, "sigma": dict(style.upper_sigma)},
  )
  cfg.rewards["style_arm_swing"] = RewardTermCfg(
    func=style_arm_swing,
    weight=style.arm_swing_weight,
    params={
      "command_name": STATE,
      "sigma": style.arm_swing_sigma,
      "swing": style.human_swing,
    },
  )
  gait_terms = []
  for name in GAIT_NAMES:
    term = f"style_{name}"
    cfg.rewards[term] = RewardTermCfg(
      func=style_gait,
      weight=style.gait_weight,
      params={
        "command_name": STATE,
        "descriptor": name,
        "sigma": style.gait_sigma[name],
      },
    )
    gait_terms.append(term)
  steps = (
    ("style_stride", "stride", style.stride_sigma),
    ("style_step_period", "period", style.period_sigma),
  )
  for term, quantity, sigma in steps if style.step_weight else ():
    cfg.rewards[term] = RewardTermCfg(
      func=style_step,
      weight=style.step_weight,
      params={
        "command_name": STATE,
        "quantity": quantity,
        "sigma": sigma,
        "steps": style.human_steps,
      },
    )
    gait_terms.append(term)
  steering = ("track_turn_rate",) if style.turn_rate_weight else ()
  for term in steering:
    cfg.rewards[term] = turn_rate_term(
      style.twist_command_name, _turn_rate_std(cfg, style), style.turn_rate_weight
    )
  if style.critic_sees_target:
    cfg.observations["critic"].terms[STYLE_TARGET] = ObservationTermCfg(
      func=vel_mdp.generated_commands, params={"command_name": STATE}
    )
  cfg.curriculum["style"] = CurriculumTermCfg(
    func=style_curriculum,
    params={
      "upper_terms": ("style_upper_body", "style_arm_swing"),
      "gait_terms": tuple(gait_terms),
      "steering_terms": steering,
      "upper_shaping_terms": style.upper_shaping_terms,
      "gait_shaping_terms": style.gait_shaping_terms,
      "upper_iters": style.upper_iters,
      "gait_iters": style.gait_iters,
      "shaping_floor": style.shaping_floor,
      "steps_per_iteration": style.steps_per_iteration,
    },
  )


def _turn_rate_std(cfg: ManagerBasedRlEnvCfg, style: PsmStyleCfg) -> float:
  if style.turn_rate_std is not None:
    return style.turn_rate_std
  yaw = cfg.rewards.get("track_angular_velocity")
  if yaw is None or "std" not in yaw.params:
    raise ValueError(
      "track_turn_rate takes its std from the task's track_angular_velocity "
      "term, which this task lacks; set PsmStyleCfg.turn_rate_std"
    )
  return yaw.params["std"]


def _check_fits(cfg: ManagerBasedRlEnvCfg, style: PsmStyleCfg) -> None:
  """Refuse, with the reason, a task the style terms would misread."""
  if set(style.gait_sigma) != set(GAIT_NAMES):
    raise ValueError(f"gait_sigma must give each of {GAIT_NAMES}")
  if not (style.stride_sigma > 0 and style.period_sigma > 0):
    raise ValueError(
      f"stride_sigma and period_sigma must be > 0, got {style.stride_sigma} and "
      f"{style.period_sigma}"
    )
  if style.twist_command_name not in cfg.commands:
    raise ValueError(
      f"PSM reads the velocity command {style.twist_command_name!r}, which the "
      f"task does not have (commands: {sorted(cfg.commands)}); set "
      "PsmStyleCfg.twist_command_name"
    )
  shaping = (*style.upper_shaping_terms, *style.gait_shaping_terms)
  missing = [name for name in shaping if name not in cfg.rewards]
  if missing:
    raise ValueError(
      f"shaping terms {missing} are not rewards of this task "
      f"(rewards: {sorted(cfg.rewards)})"
    )
  terrain = cfg.scene.terrain
  if terrain is not None and terrain.terrain_type != "plane":
    raise ValueError(
      "PSM's gait descriptors measure root height and foot contact in world z, "
      f"so they need flat ground; this task's terrain is {terrain.terrain_type!r}"
    )
  if style.critic_sees_target and "critic" not in cfg.observations:
    raise ValueError(
      "critic_sees_target needs a 'critic' observation group; the task has "
      f"{sorted(cfg.observations)} (or pass critic_sees_target=False)"
    )


def use_predictor(env_cfg: ManagerBasedRlEnvCfg, task: str, predictor: Path) -> None:
  """Give a PSM config's StyleState the frozen predictor at `predictor`, loaded
  once as the env will load it: a task without style terms, a missing file
  and a predictor that does not fit the task are refused before any env is
  built."""
  if STATE not in env_cfg.commands:
    raise ValueError(f"--predictor: task {task!r} has no PSM style terms")
  if not predictor.is_file():
    raise FileNotFoundError(f"--predictor {predictor}: no such file")
  state = env_cfg.commands[STATE]
  state.predictor_path = str(predictor.resolve())
  load_style_predictor(
    state.predictor_path, FeatureLayout.from_robot(ROBOTS[state.robot]), "cpu"
  )
