"""Dynamic time warping with the style rewards' weighted squared cost.

The cost of aligning frame i of `a` with frame j of `b` is the r_up / r_gait
exponent: c(i, j) = (1/C) sum_c ((a_ic - b_jc) / sigma_c)^2 over C channels.
The DTW score is the cost of the cheapest monotone, continuous warping path
from (0, 0) to (n-1, m-1), divided by max(n, m):

    DTW(a, b) = min_path sum_{(i, j) in path} c(i, j) / max(n, m)

so for equal lengths it is the mean per-frame cost under the best alignment:
0 for a sequence against itself, never above the frame-by-frame mean cost
(the diagonal is one of the paths), and 1 means errors of about one sigma.
(A path-length normalisation would need the path itself, which doubles the
cost of each pair; dividing by the fixed length does not, and does not
reward long detours.)

dtaidistance computes it: its dependent multi-dimensional DTW with squared
Euclidean inner distance returns sqrt(min_path sum ||a_i - b_j||^2), which is
sqrt(min_path sum c(i, j)) once every channel is scaled by 1/(sigma_c sqrt(C)).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from dtaidistance import dtw_ndim


def scale_channels(x: np.ndarray, sigma: Sequence[float]) -> np.ndarray:
  """(T, C) channels divided by sigma_c sqrt(C): squared Euclidean = c(i, j)."""
  sigma = np.asarray(sigma, dtype=np.float64)
  if x.ndim != 2 or x.shape[1] != sigma.shape[0]:
    raise ValueError(f"expected (T, {sigma.shape[0]}) frames, got {x.shape}")
  return np.ascontiguousarray(x / (sigma * np.sqrt(sigma.shape[0])), np.float64)


def dtw_scaled(a: np.ndarray, b: np.ndarray) -> float:
  """DTW of channel-scaled sequences (T, C), normalised by max(n, m)."""
  if len(a) == 0 or len(b) == 0:
    raise ValueError("DTW of an empty sequence")
  root = dtw_ndim.distance_fast(a, b)
  return float(root * root / max(len(a), len(b)))


def dtw(a: np.ndarray, b: np.ndarray, sigma: Sequence[float]) -> float:
  """DTW score (see module doc) of two (T, C) sequences with kernel widths sigma."""
  return dtw_scaled(scale_channels(a, sigma), scale_channels(b, sigma))


def dtw_pairs(
  pairs: Sequence[tuple[np.ndarray, np.ndarray]], sigma: Sequence[float]
) -> np.ndarray:
  """DTW score of each (a, b) pair, (P,)."""
  return np.array([dtw(a, b, sigma) for a, b in pairs], dtype=np.float64)
