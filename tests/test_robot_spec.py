"""The G1 spec: groups within the joint list, a mirror table that is an involution."""

import pytest

from mjlab_psm.robots import G1


def test_groups_are_the_documented_joints():
  assert len(G1.joint_names) == 29 and len(set(G1.joint_names)) == 29
  assert len(G1.history_joints) == 8 and len(G1.upper_body_joints) == 17
  rest = set(G1.joint_names) - set(G1.history_joints) - set(G1.upper_body_joints)
  assert rest == {
    f"{s}_ankle_{a}_joint" for s in ("left", "right") for a in ("pitch", "roll")
  }


def test_mirror_table():
  m = G1.joint_mirror()
  for i, j in enumerate(m.perm):
    assert m.perm[j] == i and m.sign[i] == m.sign[j]
  sign = dict(zip(G1.joint_names, m.sign, strict=True))
  assert (
    sign["left_hip_roll_joint"]
    == sign["waist_yaw_joint"]
    == sign["waist_roll_joint"]
    == -1
  )
  assert sign["left_knee_joint"] == sign["waist_pitch_joint"] == 1
  partner = G1.joint_names[m.perm[G1.joint_names.index("left_elbow_joint")]]
  assert partner == "right_elbow_joint"


def test_unknown_joint_is_refused():
  with pytest.raises(KeyError, match="unknown joints"):
    G1.index(("left_tail_joint",))
