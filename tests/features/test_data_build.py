"""`mjlab-psm data build`: windows and statistics from clips, clear errors on bad input."""

import numpy as np
import pytest

from mjlab_psm.cli import main


def test_builds_windows_from_a_clip_directory(shared_clips_dir, tmp_path, capsys):
  clips = tmp_path / "clips"
  clips.mkdir()
  (clips / "walk4_subject1.csv").symlink_to(shared_clips_dir / "walk4_subject1.csv")
  out = tmp_path / "windows.npz"
  main(["data", "build", "--clips", str(clips), "--out", str(out)])
  printed = capsys.readouterr().out
  assert "walk4_subject1" in printed and "windows" in printed
  data = np.load(out)
  n = data["history"].shape[0]
  assert data["history"].shape == (n, 25, 17) and data["target"].shape == (n, 10, 25)
  assert data["command"].shape == (n, 18) and n > 1000
  assert np.all(data["history_std"] >= 1e-3)
  assert sorted(data["history_mirror_perm"]) == list(range(17))


def test_bad_clip_exits_non_zero_and_writes_nothing(tmp_path, capsys):
  clips = tmp_path / "clips"
  clips.mkdir()
  (clips / "broken.csv").write_text("0.0,1.0,2.0\n")
  out = tmp_path / "windows.npz"
  with pytest.raises(SystemExit) as exc:
    main(["data", "build", "--clips", str(clips), "--out", str(out)])
  assert exc.value.code != 0
  err = capsys.readouterr().err
  assert "broken.csv" in err
  assert not out.exists()
