"""Leave one source out: fit on every source but one, score on that one
against the mean-pose, zero-swing and linear baselines.

Reads windows built per source by `mjlab-psm data build` into one folder
(`--windows`; README.md beside this file lists the commands): `<key>_raw.npz`
(raw joint angles: to score on, to fit the posture head and the linear
baseline on) and `<key>_hp1.npz` (swing-only targets, to train a network on).
A row's training set is the other trainable sources; the evaluation-only
source (humanoid_gym, no licence) is never fitted on.

Each row scores two predictors on its held-out source:

- `lafan1_only`: the network trained on LAFAN1 alone (`--network`, default
  the package's `predictor_g1.pt`) as it is;
- `posture_head`: the same network with a posture head (`predictor/posture.py`)
  fitted on the row's training sources.

A network that saw the held-out source cannot score it: for the row that
leaves LAFAN1 out, `--network-for lafan1=PATH` names one trained on the other
sources, or `--train-updates N` trains one first (swing-only targets, as
`predictor_g1.pt`); else the row is skipped.

  python results/predictor_sources/loso.py --windows .work/src \
    --json results/predictor_sources/loso.json
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

from mjlab_psm.constants import LAFAN1_PREDICTOR, bundled_predictor_path
from mjlab_psm.predictor import (
  PredictorConfig,
  TrainConfig,
  evaluate_predictor,
  export_predictor,
  load_dataset,
  load_predictor,
  train,
)
from mjlab_psm.predictor.dataset import concat_datasets
from mjlab_psm.predictor.loading import eager_model
from mjlab_psm.predictor.posture import RIDGE, fit_posture

TRAINABLE = ("lafan1", "twist2", "protomotions")
"""Windows file keys of the sources that may be fitted on."""
ROWS = {
  # row: (training sources, evaluation windows)
  "lafan1_subject2": (TRAINABLE, ("lafan1_s2",)),
  "lafan1": (("twist2", "protomotions"), ("lafan1", "lafan1_s2")),
  "twist2": (("lafan1", "protomotions"), ("twist2",)),
  "protomotions": (("lafan1", "twist2"), ("protomotions",)),
  "humanoid_gym": (TRAINABLE, ("humanoid_gym",)),
}
"""LAFAN1 counts twice: left out whole, and its held-out subject 2 (never fitted
on by anyone: the held-out clips of every predictor here)."""


def windows(folder: Path, keys: tuple[str, ...], kind: str):
  parts = [load_dataset(folder / f"{k}_{kind}.npz") for k in keys]
  return parts[0] if len(parts) == 1 else concat_datasets(parts)


def with_posture(network: Path, data, ridge: float, balance: float, out: Path) -> Path:
  """`network` with a posture head fitted on `data`, exported to `out`."""
  loaded = load_predictor(network)
  model = eager_model(loaded)
  posture = fit_posture(model, data, ridge, balance)
  return export_predictor(model, out, {**loaded.metadata, "posture": posture})


def main() -> None:
  ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  ap.add_argument("--windows", type=Path, required=True)
  ap.add_argument("--work", type=Path, default=Path(".work/loso"))
  ap.add_argument("--rows", nargs="+", default=list(ROWS))
  ap.add_argument("--network", type=Path, default=None)
  ap.add_argument("--ridge", type=float, default=RIDGE)
  ap.add_argument("--source-balance", type=float, default=1.0)
  ap.add_argument("--train-updates", type=int, default=0)
  ap.add_argument("--network-for", nargs="*", default=[], metavar="ROW=PATH")
  ap.add_argument("--json", type=Path, required=True)
  args = ap.parse_args()

  network = args.network or bundled_predictor_path(LAFAN1_PREDICTOR)
  given = {r: Path(p) for r, p in (kv.split("=", 1) for kv in args.network_for)}
  seen = tuple(load_predictor(network).metadata["training"]["data"]["train_clips"])
  out: dict[str, Any] = {
    "network": str(network.name),
    "ridge": args.ridge,
    "source_balance": args.source_balance,
    "rows": {},
  }
  for row in args.rows:
    sources, evaluation = ROWS[row]
    test = windows(args.windows, evaluation, "raw")
    raw = windows(args.windows, sources, "raw")
    base = network
    if set(seen) & set(test.present_clips):
      if row in given:
        base = given[row]
      elif not args.train_updates:
        print(f"{row}: skipped, {network.name} was trained on it")
        continue
      else:
        base = _train(args, sources)
    work = args.work / row
    head = with_posture(
      base, raw, args.ridge, args.source_balance, work / "posture_head.pt"
    )
    lafan1 = windows(args.windows, ("lafan1",), "raw")
    entry = {
      "trained_on": list(sources),
      "evaluated_on": list(evaluation),
      "network": "bundled" if base == network else f"trained on {'+'.join(sources)}",
      "posture_head": _row(
        evaluate_predictor(load_predictor(head), test, train_data=raw)
      ),
    }
    if base == network:
      ref = evaluate_predictor(load_predictor(network), test, train_data=lafan1)
      entry["lafan1_only"] = _row(ref)
    else:
      entry["network_alone"] = _row(
        evaluate_predictor(load_predictor(base), test, train_data=raw)
      )
    out["rows"][row] = entry
    print(row, json.dumps(entry, indent=1), flush=True)
  args.json.parent.mkdir(parents=True, exist_ok=True)
  args.json.write_text(json.dumps(out, indent=2) + "\n")
  print(f"wrote {args.json}")


def _train(args: argparse.Namespace, sources: tuple[str, ...]) -> Path:
  """A swing-only network on `sources` (small batch, no symmetry term: CPU)."""
  start = time.time()
  cfg = TrainConfig(
    updates=args.train_updates,
    batch_size=128,
    lambda_sym_max=0.0,
    source_balance=0.5,
    eval_every=10**9,
    checkpoint_every=10**9,
  )
  result = train(
    windows(args.windows, sources, "hp1"),
    args.work / ("network_" + "+".join(sources)),
    cfg,
    model_cfg=PredictorConfig(center_history=True),
    progress=False,
  )
  print(f"trained on {sources}: {time.time() - start:.0f} s", flush=True)
  return result.predictor_path


def _row(m: dict[str, Any]) -> dict[str, Any]:
  """The table's figures of one `evaluate_predictor` result."""
  base, swing = m["baselines"], m["swing_error"]
  lin, slin = base["linear"], swing["linear"]
  return {
    "windows": m["windows"],
    "unmeasured_joints": m["unmeasured_joints"],
    "upper_body_rmse": {
      "predictor": m["upper_body_rmse"]["predictor"],
      "mean_pose": base["mean_pose"]["upper_body_rmse"],
      "linear": lin["upper_body_rmse"],
    },
    "swing_error": {
      "predictor": swing["predictor"]["upper_body"],
      "zero_swing": swing["zero_swing"]["upper_body"],
      "linear": slin["upper_body"],
    },
    "gait_error": {
      name: {
        "predictor": err,
        "mean_pose": base["mean_pose"]["gait_error"][name],
        "linear": lin["gait_error"][name],
      }
      for name, err in m["gait_error"].items()
    },
    "arm_swing": m["arm_swing"],
  }


if __name__ == "__main__":
  main()
