"""PSM for any mjlab velocity task: the style state, its rewards and curriculum.

`add_psm_style(cfg)` adds them all (`config.py`). The parts:
- `state.py`: `StyleState`, the command term that advances the per-env
  buffers (`buffers.py`) every step, from the simulator's arrays (`reads.py`)
  through the pure step functions (`update.py`) and the frozen predictor
  (`predictor_io.py`), replayed from CUDA graphs on CUDA devices
  (`cuda_graph.py`), compiled on request;
- `rewards.py`: the upper-body, arm-swing, gait and step rewards (kernels in
  `kernels.py`);
- `steering.py`: the yaw rate over a gait cycle, which a swaying gait needs;
- `curriculum.py`: locomotion first, style later;
- `ghost.py`: the style target drawn beside the robot in `mjlab play`.
"""

# mjlab imports registered task packages (ours among them) when it first loads;
# loading it before our submodules keeps that from re-entering a half-imported one.
import mjlab  # noqa: F401, I001


from mjlab_psm.constants import bundled_predictor_path
from mjlab_psm.style.config import STATE, PsmStyleCfg, add_psm_style
from mjlab_psm.style.curriculum import style_curriculum
from mjlab_psm.style.rewards import (
  HumanSteps,
  HumanSwing,
  style_arm_swing,
  style_gait,
  style_step,
  style_upper_body,
)
from mjlab_psm.style.state import TWIST, StyleState, StyleStateCfg
from mjlab_psm.style.steering import track_turn_rate

__all__ = [
  "STATE",
  "TWIST",
  "HumanSteps",
  "HumanSwing",
  "PsmStyleCfg",
  "StyleState",
  "StyleStateCfg",
  "add_psm_style",
  "bundled_predictor_path",
  "style_arm_swing",
  "style_curriculum",
  "style_gait",
  "style_step",
  "style_upper_body",
  "track_turn_rate",
]
