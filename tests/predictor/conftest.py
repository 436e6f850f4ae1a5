"""Shared fixtures: a small synthetic dataset and two short training runs."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import torch

from mjlab_psm.predictor import (
  PredictorDataset,
  TrainConfig,
  TrainResult,
  load_dataset,
  train,
)
from mjlab_psm.testing import make_synthetic_dataset

FAST = TrainConfig(
  updates=200,
  batch_size=64,
  sym_ramp_updates=50,
  eval_every=100,
  log_every=20,
  checkpoint_every=100,
)
"""A schedule short enough for CI but long enough to learn the synthetic gait."""


@pytest.fixture
def short_cfg():
  """`short_cfg(**changes)`: 20 updates, evaluating and checkpointing every 10."""

  def make(**changes) -> TrainConfig:
    base = {"updates": 20, "eval_every": 10, "checkpoint_every": 10}
    return dataclasses.replace(FAST, **{**base, **changes})

  return make


@pytest.fixture(scope="session", autouse=True)
def _one_thread():
  """On a shared 2-core box, two intra-op threads fighting other jobs make torch
  ~100x slower; one thread keeps the suite fast and its timings stable."""
  torch.set_num_threads(1)


@pytest.fixture(scope="session")
def arrays() -> dict[str, np.ndarray]:
  return make_synthetic_dataset(num_clips=3, seconds_per_clip=12.0, seed=0)


@pytest.fixture(scope="session")
def dataset(arrays) -> PredictorDataset:
  return load_dataset(arrays)


@pytest.fixture(scope="session")
def npz_path(arrays, tmp_path_factory) -> Path:
  path = tmp_path_factory.mktemp("data") / "windows.npz"
  np.savez(path, **arrays)
  return path


@pytest.fixture(scope="session")
def runs(dataset, tmp_path_factory) -> dict[str, TrainResult]:
  """The same short schedule with and without the symmetry loss, calibrated."""
  return {
    name: train(
      dataset,
      tmp_path_factory.mktemp(name),
      dataclasses.replace(FAST, lambda_sym_max=lam, calibrate=True),
      progress=False,
    )
    for name, lam in (("plain", 0.0), ("sym", 0.1))
  }
