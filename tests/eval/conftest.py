"""Fixtures of the evaluation tests: the shared reference policy and a small env.

The reference policy (mjlab's stock flat G1 velocity task, 1300 PPO
iterations) lives in ../shared and is read in place, like the clips.
"""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
STOCK_TASK = "Mjlab-Velocity-Flat-Unitree-G1"


@pytest.fixture(scope="session")
def stock_task() -> str:
  """mjlab's stock flat G1 velocity task, which the reference policy was trained on."""
  return STOCK_TASK


@pytest.fixture(scope="session")
def ref_policy_dir() -> Path:
  path = REPO.parent / "shared" / "policies" / "mjlab-g1-flat-vanilla-it1300"
  if not (path / "model_1300.pt").is_file():
    pytest.skip(f"reference policy not found in {path}")
  return path


@pytest.fixture(scope="session")
def stock_env():
  """Two envs of the stock flat G1 task, set up for evaluation."""
  from mjlab_psm.eval.env import EvalEnv

  env = EvalEnv(STOCK_TASK, num_envs=2, device="cpu")
  yield env
  env.close()
