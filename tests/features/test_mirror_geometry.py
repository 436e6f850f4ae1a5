"""The mirror table against the real G1 model: reflect a clip, redo kinematics."""

from dataclasses import replace

import numpy as np
import pytest
import torch

from mjlab_psm.features.layout import FeatureLayout
from mjlab_psm.features.offline import clip_features
from mjlab_psm.motion.kinematics import RobotKinematics
from mjlab_psm.motion.lafan import load_lafan1_csv
from mjlab_psm.robots import G1


def mirror_clip_kinematically(clip):
  """Reflect the root trajectory in the world x-z plane; mirror joints by the table."""
  table = G1.joint_mirror()
  pos = clip.root_pos * np.array([1.0, -1.0, 1.0])
  quat = clip.root_quat * np.array([1.0, -1.0, 1.0, -1.0])
  joints = clip.joint_pos[:, list(table.perm)] * np.array(table.sign)
  return replace(
    clip, name=clip.name + "_mirror", root_pos=pos, root_quat=quat, joint_pos=joints
  )


@pytest.fixture(scope="module")
def clip_pair(shared_clips_dir):
  clip = load_lafan1_csv(shared_clips_dir / "walk1_subject1.csv").segment(0, 1500)
  return clip, mirror_clip_kinematically(clip)


def test_mirror_is_involution():
  layout = FeatureLayout.from_robot(G1)
  for m, n in (
    (layout.history_mirror, 17),
    (layout.command_mirror, 18),
    (layout.target_mirror, 25),
  ):
    x = torch.randn(7, n)
    assert torch.equal(m(m(x)), x)
    assert not torch.allclose(m(x), x)


def test_features_of_mirrored_clip_equal_mirrored_features(clip_pair):
  clip, mirrored = clip_pair
  kin = RobotKinematics(G1)
  layout = FeatureLayout.from_robot(G1)
  a = clip_features(clip, kin.forward(clip), layout)
  b = clip_features(mirrored, kin.forward(mirrored), layout)
  # float32 features of float64 kinematics; the G1 model is symmetric to 1e-6 m.
  torch.testing.assert_close(
    b.history, layout.history_mirror(a.history), atol=1e-4, rtol=0
  )
  torch.testing.assert_close(
    b.command, layout.command_mirror(a.command), atol=1e-4, rtol=0
  )
  torch.testing.assert_close(
    b.target, layout.target_mirror(a.target), atol=1e-4, rtol=0
  )
  assert torch.equal(b.contact, a.contact.flip(-1))


def test_a_wrong_table_is_caught(clip_pair):
  """Swapping the sign of one joint must break the geometric check."""
  clip, mirrored = clip_pair
  kin = RobotKinematics(G1)
  layout = FeatureLayout.from_robot(G1)
  bad = mirrored.joint_pos.copy()
  bad[:, G1.joint_names.index("left_hip_roll_joint")] *= -1
  wrong = replace(mirrored, joint_pos=bad)
  a = clip_features(clip, kin.forward(clip), layout)
  b = clip_features(wrong, kin.forward(wrong), layout)
  assert (b.history - layout.history_mirror(a.history)).abs().max() > 1e-2
