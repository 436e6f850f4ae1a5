"""Data sources: a clip's source from its folder and `source.json` (name, rate,
ground, evaluation only), and choosing clips by source."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from mjlab_psm.motion import ClipError, clip_sources, kinematics_for, load_clips
from mjlab_psm.robots import G1


@pytest.fixture
def data_root(tmp_path: Path, make_clip, write_lafan) -> Path:
  """Two sources: `alpha/` (no source.json, a nested folder) and `beta/`
  (a source.json that renames it, halves its rate and grounds its clips)."""
  (tmp_path / "alpha" / "nested").mkdir(parents=True)
  (tmp_path / "beta").mkdir()
  write_lafan(make_clip(fps=30.0), tmp_path / "alpha" / "a1.csv")
  write_lafan(make_clip(fps=30.0), tmp_path / "alpha" / "nested" / "a2.csv")
  write_lafan(make_clip(fps=30.0, height=0.70), tmp_path / "beta" / "b1.csv")
  info = {"name": "beta_walks", "licence": "MIT", "fps": 15.0, "align_ground": True}
  info["train"] = False
  (tmp_path / "beta" / "source.json").write_text(json.dumps(info))
  return tmp_path


def test_sources_of_a_data_root(data_root: Path) -> None:
  infos = clip_sources(data_root)
  assert {k: v.name for k, v in infos.items()} == {
    "a1": "alpha",
    "a2": "alpha",
    "b1": "beta_walks",
  }
  beta = infos["b1"]
  assert (beta.licence, beta.fps, beta.train, beta.align_ground) == (
    "MIT",
    15.0,
    False,
    True,
  )
  # A source folder loaded on its own keeps its name.
  assert clip_sources(data_root / "alpha")["a2"].name == "alpha"
  assert clip_sources(data_root / "alpha" / "a1.csv")["a1"].name == "alpha"


def test_loaded_clips_follow_their_source(data_root: Path) -> None:
  clips = {c.name: c for c in load_clips(data_root)}
  assert clips["a1"].source_name == "alpha" and clips["b1"].source_name == "beta_walks"
  # beta's rate is 15 Hz, not the 30 the LAFAN1 reader assumes: twice as long.
  assert clips["b1"].duration == pytest.approx(2 * clips["a1"].duration, abs=0.05)
  # beta is grounded: its lower sole's median height is 0.
  soles = kinematics_for(G1).forward(clips["b1"]).foot_pos_w[..., 2].min(axis=1)
  assert abs(np.median(soles)) < 1e-9
  soles_a = kinematics_for(G1).forward(clips["a1"]).foot_pos_w[..., 2].min(axis=1)
  assert abs(np.median(soles_a)) > 1e-3  # alpha is left as it is


def test_clips_by_source_name(data_root: Path) -> None:
  assert [c.name for c in load_clips(data_root, exclude=["beta_walks"])] == [
    "a1",
    "a2",
  ]
  assert [c.name for c in load_clips(data_root, names=["beta_walks", "a2"])] == [
    "a2",
    "b1",
  ]
  with pytest.raises(FileNotFoundError, match=r"no clip or source named \['gamma'\]"):
    load_clips(data_root, exclude=["gamma"])


def test_bad_sources_are_refused(data_root: Path, make_clip, write_lafan) -> None:
  write_lafan(make_clip(fps=30.0), data_root / "beta" / "a1.csv")
  with pytest.raises(ClipError, match="two clips named 'a1'"):
    load_clips(data_root)
  (data_root / "beta" / "a1.csv").unlink()
  (data_root / "beta" / "source.json").write_text('{"fps": 30, "speed": 2}')
  with pytest.raises(ClipError, match=r"source.json: unknown keys \['speed'\]"):
    load_clips(data_root)
  (data_root / "beta" / "source.json").write_text('{"fps": -30}')
  with pytest.raises(ClipError, match="'fps' must be a positive number"):
    load_clips(data_root)
  (data_root / "beta" / "source.json").write_text("{fps: 30}")
  with pytest.raises(ClipError, match="source.json: not valid JSON"):
    load_clips(data_root)
