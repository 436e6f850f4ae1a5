from __future__ import annotations

import numpy as np
import pytest

from mjlab_psm.predictor import default_val_clips, load_dataset, split_by_clip
from mjlab_psm.testing import (
  HISTORY_NAMES,
  TARGET_NAMES,
  _Channels,
  mirror_table,
)


def test_npz_and_dict_agree(arrays, npz_path):
  a, b = load_dataset(arrays), load_dataset(npz_path)
  np.testing.assert_array_equal(a.history, b.history)
  np.testing.assert_array_equal(a.target, b.target)
  assert a.target_names == b.target_names
  assert b.fps == 50.0 and b.history_len == 25 and b.horizon == 10
  assert b.robot == "unitree_g1" and b.source == str(npz_path)
  assert b.minutes == pytest.approx(b.num_windows / 50.0 / 60.0)


def test_missing_key_is_named(arrays):
  broken = {k: v for k, v in arrays.items() if k != "target_mirror_perm"}
  with pytest.raises(ValueError, match="target_mirror_perm"):
    load_dataset(broken)


def test_non_involutive_mirror_is_refused(arrays):
  perm = arrays["history_mirror_perm"].copy()
  perm[[0, 1, 2]] = perm[[1, 2, 0]]
  with pytest.raises(ValueError, match="involutive"):
    load_dataset({**arrays, "history_mirror_perm": perm})


def test_wrong_target_names_are_refused(arrays):
  names = arrays["target_names"].copy()
  names[-1] = "cadence"
  with pytest.raises(ValueError, match="duty_cycle"):
    load_dataset({**arrays, "target_names": names})


def test_directory_is_refused(tmp_path):
  with pytest.raises(ValueError, match="directory"):
    load_dataset(tmp_path)


def test_std_is_floored(arrays):
  std = arrays["command_std"].copy()
  std[0] = 0.0
  assert load_dataset({**arrays, "command_std": std}).stats["command"].std[0] == 1e-3


def test_split_is_by_clip(dataset):
  val_clips = default_val_clips(dataset.clip_names)
  assert val_clips == ("clip_02",)
  train, val = split_by_clip(dataset, val_clips)
  assert set(train.present_clips) == {"clip_00", "clip_01"}
  assert val.present_clips == ("clip_02",)
  assert train.num_windows + val.num_windows == dataset.num_windows
  # Normalisation comes from the training windows only, on both sides.
  upper = train.target.reshape(-1, train.target.shape[-1])
  np.testing.assert_allclose(train.stats["target"].mean, upper.mean(0), atol=1e-5)
  assert val.stats["target"] is train.stats["target"]
  assert not np.allclose(train.stats["target"].mean, dataset.stats["target"].mean)
  assert default_val_clips(["only"]) == ()
  with pytest.raises(ValueError, match="unknown clips"):
    dataset.select_clips(["nope"])
  # A misspelt validation clip would otherwise train on every clip.
  with pytest.raises(ValueError, match=r"no validation clip named \['clip_2'\]"):
    split_by_clip(dataset, ["clip_2"])


def test_synthetic_gait_is_mirror_equivariant():
  """Mirroring a synthetic frame gives the frame of the mirrored gait, so the
  symmetry tests measure something real."""
  rng = np.random.default_rng(1)
  phi = rng.uniform(0, 6.3, 50)
  v = rng.uniform(-1, 1, (50, 3))
  mv = v * np.array([1.0, -1.0, -1.0])
  for names in (HISTORY_NAMES, TARGET_NAMES):
    fn = _Channels(names, np.random.default_rng(0))
    perm, sign = mirror_table(names)
    np.testing.assert_allclose(
      fn(phi, v)[:, perm] * sign, fn(phi + np.pi, mv), atol=1e-12
    )
