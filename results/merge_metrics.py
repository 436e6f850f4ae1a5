"""Merge `mjlab-psm eval` runs by policy into one metrics.json and its report.

  python results/merge_metrics.py OUT_DIR RUN_DIR [RUN_DIR ...]

OUT_DIR/metrics.json (if any) comes first, then each RUN_DIR's, a later
policy of the same name replacing an earlier one. Runs of another protocol
(settings, device, seed or package versions) are refused: one file, one
environment. Writes OUT_DIR/metrics.json, report.md and the figures
(`eval.report`).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from mjlab_psm.eval.report import read_results, write_report


def main() -> None:
  parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  parser.add_argument("out", type=Path)
  parser.add_argument("runs", type=Path, nargs="+")
  args = parser.parse_args()
  sources = [args.out] if (args.out / "metrics.json").exists() else []
  results = [read_results(d / "metrics.json") for d in sources + args.runs]
  merged = results[0]
  for r in results[1:]:
    if r.protocol != merged.protocol:
      raise SystemExit(
        f"merge_metrics: another protocol than the first's: {r.protocol}"
      )
    merged.policies.update(r.policies)
  for path in write_report(merged, args.out):
    print(f"wrote {path}")


if __name__ == "__main__":
  main()
