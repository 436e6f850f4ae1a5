"""DTW throughput of the evaluation: 1,000 pairs of 500 x 17 sequences on CPU.

500 frames x 17 joints is one 10 s upper-body trajectory at 50 Hz against its
clip window, with the r_up kernel widths. Target: at most 5 s for the 1,000
pairs (about ten policies x 100 trajectories). Prints the time and its ratio
to the target.

  python benchmarks/dtw_bench.py [--pairs 1000] [--frames 500]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from mjlab_psm.eval.dtw import dtw_pairs
from mjlab_psm.eval.metrics import StyleSigmas

TARGET_S = 5.0


def main() -> None:
  parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  parser.add_argument("--pairs", type=int, default=1000)
  parser.add_argument("--frames", type=int, default=500)
  args = parser.parse_args()
  sigma = StyleSigmas.from_style().upper
  rng = np.random.default_rng(0)
  # Smooth joint-angle-like signals (random walks), as trajectories are.
  shape = (args.pairs, args.frames, sigma.shape[0])
  a = np.cumsum(rng.normal(0.0, 0.02, shape), axis=1)
  b = np.cumsum(rng.normal(0.0, 0.02, shape), axis=1)
  dtw_pairs(list(zip(a[:5], b[:5], strict=True)), sigma)  # warm-up
  start = time.perf_counter()
  scores = dtw_pairs(list(zip(a, b, strict=True)), sigma)
  elapsed = time.perf_counter() - start
  target = TARGET_S * args.pairs / 1000 * (args.frames / 500) ** 2
  print(
    f"DTW of {args.pairs} pairs of {args.frames} x {sigma.shape[0]}: {elapsed:.2f} s "
    f"({1e3 * elapsed / args.pairs:.2f} ms/pair), target {target:.2f} s, "
    f"ratio {elapsed / target:.2f} (mean score {scores.mean():.3g})"
  )


if __name__ == "__main__":
  main()
