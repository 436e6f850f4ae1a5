"""DTW against a naive O(nm) dynamic programme, and its basic properties."""

import numpy as np
import pytest

from mjlab_psm.eval.dtw import dtw, dtw_pairs, scale_channels


def naive_dtw(a: np.ndarray, b: np.ndarray, sigma: np.ndarray) -> float:
  """Textbook DTW: D[i, j] = c(i, j) + min(D[i-1, j], D[i, j-1], D[i-1, j-1])."""
  cost = np.mean(((a[:, None] - b[None]) / sigma) ** 2, axis=-1)
  n, m = cost.shape
  acc = np.full((n + 1, m + 1), np.inf)
  acc[0, 0] = 0.0
  for i in range(1, n + 1):
    for j in range(1, m + 1):
      acc[i, j] = cost[i - 1, j - 1] + min(
        acc[i - 1, j], acc[i, j - 1], acc[i - 1, j - 1]
      )
  return acc[n, m] / max(n, m)


def framewise(a: np.ndarray, b: np.ndarray, sigma: np.ndarray) -> float:
  return float(np.mean(((a - b) / sigma) ** 2))


@pytest.mark.parametrize(("n", "m", "c"), [(30, 30, 17), (40, 23, 8), (7, 19, 3)])
def test_matches_naive_on_random_data(n, m, c):
  rng = np.random.default_rng(n * m + c)
  a, b = rng.normal(size=(n, c)), rng.normal(size=(m, c))
  sigma = rng.uniform(0.1, 0.5, size=c)
  assert dtw(a, b, sigma) == pytest.approx(naive_dtw(a, b, sigma), rel=1e-9)


def test_a_sequence_against_itself_is_zero():
  a = np.random.default_rng(0).normal(size=(50, 17))
  assert dtw(a, a, np.full(17, 0.3)) == pytest.approx(0.0, abs=1e-12)


def test_time_warped_copy_scores_below_the_framewise_error():
  t = np.linspace(0, 4 * np.pi, 200)
  a = np.stack([np.sin(t), np.cos(2 * t), np.sin(0.5 * t)], -1)
  warped = t + 0.6 * np.sin(t / 2)  # same path, uneven speed, same end points
  b = np.stack([np.sin(warped), np.cos(2 * warped), np.sin(0.5 * warped)], -1)
  sigma = np.array([0.2, 0.3, 0.4])
  d, f = dtw(a, b, sigma), framewise(a, b, sigma)
  print(f"DTW {d:.4f} vs frame-wise {f:.4f}")
  assert d < 0.1 * f
  assert d <= f


def test_pairs_and_scaling():
  rng = np.random.default_rng(1)
  sigma = np.full(4, 0.2)
  pairs = [(rng.normal(size=(10, 4)), rng.normal(size=(12, 4))) for _ in range(3)]
  np.testing.assert_allclose(
    dtw_pairs(pairs, sigma), [naive_dtw(a, b, sigma) for a, b in pairs], rtol=1e-9
  )
  with pytest.raises(ValueError, match=r"\(T, 4\)"):
    scale_channels(np.zeros((5, 3)), sigma)
