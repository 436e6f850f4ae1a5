"""One implementation of PSM's features, for clips (over time) and simulators (over envs)."""

# mjlab imports registered task packages (ours among them) when it first loads;
# loading it before our submodules keeps that from re-entering a half-imported one.
import mjlab  # noqa: F401, I001


from mjlab_psm.constants import CONTROL_FPS, GAIT_NAMES, HISTORY_LEN, HORIZON
from mjlab_psm.features.command import (
  LOOKAHEADS,
  command_cues,
  constant_twist,
)
from mjlab_psm.features.frames import points_in_root_frame, yaw_frame_twist
from mjlab_psm.features.gait import (
  ContactRule,
  duty_cycle,
  foot_contact,
  gait_descriptors,
)
from mjlab_psm.features.layout import FEATURE_VERSION, FeatureLayout
from mjlab_psm.features.mirror import Mirror
from mjlab_psm.features.pose import BodyPose
from mjlab_psm.features.vectors import history_step, target_step

__all__ = [
  "FEATURE_VERSION",
  "CONTROL_FPS",
  "GAIT_NAMES",
  "HISTORY_LEN",
  "HORIZON",
  "LOOKAHEADS",
  "BodyPose",
  "ContactRule",
  "FeatureLayout",
  "Mirror",
  "command_cues",
  "constant_twist",
  "duty_cycle",
  "foot_contact",
  "gait_descriptors",
  "history_step",
  "points_in_root_frame",
  "target_step",
  "yaw_frame_twist",
]
