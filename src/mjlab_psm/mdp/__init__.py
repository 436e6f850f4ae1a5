"""PSM terms for mjlab tasks: the state, the matching rewards and the curriculum.

Add style to your own velocity task (see examples/ and `add_style_terms`):
a `StyleStateCfg` command term, `style_upper_body` and `style_gait` rewards
reading it, and `style_curriculum` ramping them in.
"""

# mjlab imports registered task packages (ours among them) when it first loads;
# loading it before our submodules keeps that from re-entering a half-imported one.
import mjlab  # noqa: F401, I001


from mjlab_psm.mdp.curriculum import style_curriculum
from mjlab_psm.mdp.predictor_io import bundled_predictor_path
from mjlab_psm.mdp.rewards import style_gait, style_upper_body
from mjlab_psm.mdp.style_state import StyleState, StyleStateCfg

__all__ = [
  "StyleState",
  "StyleStateCfg",
  "bundled_predictor_path",
  "style_curriculum",
  "style_gait",
  "style_upper_body",
]
