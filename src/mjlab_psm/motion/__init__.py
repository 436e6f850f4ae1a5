"""Motion clips: load any source into one `Clip` at 50 Hz, filter, export to mjlab."""

# mjlab imports registered task packages (ours among them) when it first loads;
# loading it before our submodules keeps that from re-entering a half-imported one.
import mjlab  # noqa: F401, I001


from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.motion.bones_seed import load_bones_seed_csv, write_bones_seed_csv
from mjlab_psm.motion.clip import Clip, ClipError, require_length, validate_clip
from mjlab_psm.motion.gmr import load_gmr_pickle
from mjlab_psm.motion.humanoid_gym import load_humanoid_gym_npz
from mjlab_psm.motion.ingest import kinematics_for
from mjlab_psm.motion.kinematics import ClipKinematics, RobotKinematics
from mjlab_psm.motion.lafan import load_lafan1_csv
from mjlab_psm.motion.load import clip_sources, load_clip, load_clips
from mjlab_psm.motion.npz import load_tracking_npz, write_tracking_npz
from mjlab_psm.motion.protomotions import load_protomotions
from mjlab_psm.motion.resample import resample
from mjlab_psm.motion.sources import SourceInfo, align_ground
from mjlab_psm.motion.walking import WalkingFilterCfg, walking_segments

__all__ = [
  "CONTROL_FPS",
  "Clip",
  "ClipError",
  "ClipKinematics",
  "RobotKinematics",
  "SourceInfo",
  "WalkingFilterCfg",
  "align_ground",
  "clip_sources",
  "kinematics_for",
  "load_bones_seed_csv",
  "load_clip",
  "load_clips",
  "load_gmr_pickle",
  "load_humanoid_gym_npz",
  "load_lafan1_csv",
  "load_protomotions",
  "load_tracking_npz",
  "require_length",
  "resample",
  "validate_clip",
  "walking_segments",
  "write_bones_seed_csv",
  "write_tracking_npz",
]
