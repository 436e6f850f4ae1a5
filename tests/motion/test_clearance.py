"""Self-contact clearance: the arms leave the body, nothing else moves."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mjlab_psm.motion import Clip, ClipError, load_clip
from mjlab_psm.motion.clearance import (
  ClearanceCfg,
  arm_contact_frames,
  clear_self_contacts,
)
from mjlab_psm.robots import G1

ARMS = G1.index(G1.clearance_joints)
OTHERS = [i for i in range(len(G1.joint_names)) if i not in ARMS]


def _arm_into_torso(frames: int = 51) -> Clip:
  """Standing pose, the left shoulder rolling inward to -0.4 rad (elbow into
  the torso from about -0.2)."""
  joint_pos = np.zeros((frames, len(G1.joint_names)))
  joint_pos[:, G1.joint_names.index("left_shoulder_roll_joint")] = np.linspace(
    0.0, -0.4, frames
  )
  root_pos = np.tile([0.0, 0.0, 0.78], (frames, 1))
  root_quat = np.tile([1.0, 0.0, 0.0, 0.0], (frames, 1))
  return Clip("arm_in", 50.0, root_pos, root_quat, joint_pos, "synthetic")


def test_an_arm_in_the_torso_is_moved_out_and_nothing_else_moves() -> None:
  clip = _arm_into_torso()
  cleared, report = clear_self_contacts(clip, G1, progress=False)
  assert report.in_contact_before > 10 and report.unresolved == 0
  touching = arm_contact_frames(clip, G1)
  assert not touching[0] and touching[-1]
  assert not arm_contact_frames(cleared, G1).any()
  np.testing.assert_array_equal(cleared.joint_pos[:, OTHERS], clip.joint_pos[:, OTHERS])
  np.testing.assert_array_equal(cleared.root_pos, clip.root_pos)
  # The cheap joint does the work, and it moves on as the clip does.
  roll = G1.clearance_joints.index("left_shoulder_roll_joint")
  assert report.max_abs_correction.argmax() == roll
  assert np.abs(np.diff(cleared.joint_pos[:, ARMS], axis=0)).max() < 0.05


def test_a_clip_without_contacts_is_returned_unchanged() -> None:
  clip = _arm_into_torso()
  clip = clip.segment(0, 5)  # roll above -0.04 rad: clear by more than 1 cm
  cleared, report = clear_self_contacts(clip, G1, progress=False)
  assert report.in_contact_before == 0
  np.testing.assert_array_equal(cleared.joint_pos, clip.joint_pos)


def test_wrong_joint_count_is_refused() -> None:
  clip = _arm_into_torso()
  bad = Clip(
    "bad", 50.0, clip.root_pos, clip.root_quat, clip.joint_pos[:, :20], "x.csv"
  )
  with pytest.raises(ClipError, match="x.csv"):
    clear_self_contacts(bad, G1, progress=False)


def test_real_clip_is_cleared_and_keeps_its_arm_swing(shared_clips_dir: Path) -> None:
  clip = load_clip(shared_clips_dir / "walk1_subject2.csv").segment(1500, 2000)
  cleared, report = clear_self_contacts(clip, G1, ClearanceCfg(), progress=False)
  assert report.in_contact_before > 25, "this window has wrists in the hips"
  assert report.unresolved == 0
  assert not arm_contact_frames(cleared, G1).any()
  pitch = G1.joint_names.index("left_shoulder_pitch_joint")
  swing = cleared.joint_pos[:, pitch].std() / clip.joint_pos[:, pitch].std()
  assert 0.9 < swing < 1.1
  assert report.mean_abs_correction.max() < 0.1


def test_data_clear_contacts_command_writes_cleared_npz(
  tmp_path: Path, write_lafan, capsys
) -> None:
  from mjlab_psm.cli import main

  clips = tmp_path / "clips"
  clips.mkdir()
  write_lafan(_arm_into_torso(), clips / "arm_in.csv")
  main(
    ["data", "clear-contacts", "--clips", str(clips), "--out", str(tmp_path / "out")]
  )
  assert "| arm_in |" in capsys.readouterr().out
  cleared = load_clip(tmp_path / "out" / "arm_in.npz")
  assert not arm_contact_frames(cleared, G1).any()
  with pytest.raises(SystemExit) as exit_info:
    main(["data", "clear-contacts", "--clips", str(clips), "--out", str(clips)])
  assert exit_info.value.code == 1
  assert "must not be the --clips directory" in capsys.readouterr().err
  (clips / "sub").mkdir()
  write_lafan(_arm_into_torso(), clips / "sub" / "arm_in.csv")
  with pytest.raises(SystemExit):
    main(["data", "clear-contacts", "--clips", str(clips), "--out", str(tmp_path)])
  assert "two clips named 'arm_in'" in capsys.readouterr().err


def test_bad_settings_are_refused() -> None:
  with pytest.raises(ValueError, match="clearance"):
    ClearanceCfg(clearance=-0.01)
  with pytest.raises(ValueError, match="decay"):
    ClearanceCfg(decay=1.5)
