"""Predictor training throughput and exported-module inference latency.

Prints time per 1,000 updates (timed over `--updates` after warm-up, then
scaled), the projected time of the full 45k-update schedule, and the median
latency of the exported TorchScript module for one batch. Figures only; no
thresholds.

  PYTHONPATH=src python benchmarks/predictor_bench.py --device cpu --threads 1
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import torch

from mjlab_psm.predictor import (
  TrainConfig,
  Trainer,
  export_predictor,
  load_dataset,
  load_predictor,
  predictor_metadata,
)
from mjlab_psm.predictor.train import model_config_for
from mjlab_psm.testing import make_synthetic_dataset


def _sync(device: torch.device) -> None:
  if device.type == "cuda":
    torch.cuda.synchronize(device)


def main() -> None:
  parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  parser.add_argument("--device", default="cpu", choices=("cpu", "cuda"))
  parser.add_argument("--minutes", type=float, default=30.0, help="synthetic data size")
  parser.add_argument("--updates", type=int, default=200, help="timed updates")
  parser.add_argument("--warmup", type=int, default=20)
  parser.add_argument("--batch-size", type=int, default=TrainConfig.batch_size)
  parser.add_argument("--no-symmetry", action="store_true", help="lambda_sym_max = 0")
  parser.add_argument("--infer-batch", type=int, default=4096)
  parser.add_argument("--infer-runs", type=int, default=50)
  parser.add_argument("--threads", type=int, default=None, help="torch CPU threads")
  args = parser.parse_args()
  if args.threads:
    torch.set_num_threads(args.threads)
  device = torch.device(args.device)

  clips = 10
  ds = load_dataset(make_synthetic_dataset(clips, args.minutes * 60.0 / clips))
  print(
    f"device {device} ({torch.cuda.get_device_name(device) if device.type == 'cuda' else 'cpu'}),"
    f" torch {torch.__version__}, {torch.get_num_threads()} CPU threads"
  )
  print(
    f"data: {ds.num_windows} windows ({ds.minutes:.0f} min), batch {args.batch_size}"
  )

  cfg = TrainConfig(
    batch_size=args.batch_size,
    device=args.device,
    lambda_sym_max=0.0 if args.no_symmetry else TrainConfig.lambda_sym_max,
    sym_ramp_updates=0,  # time the steady state: symmetry branch on from the start
  )
  trainer = Trainer(ds, cfg, model_config_for(ds, None))
  for _ in range(args.warmup):
    trainer.update()
  _sync(device)
  start = time.perf_counter()
  for _ in range(args.updates):
    trainer.update()
  _sync(device)
  per_update = (time.perf_counter() - start) / args.updates
  full = per_update * TrainConfig.updates
  print(
    f"train: {per_update * 1000:.2f} ms/update, {per_update * 1000:.1f} s per 1000 updates,"
    f" projected {TrainConfig.updates} updates: {full / 60:.1f} min ({full / 3600:.2f} h)"
  )

  with tempfile.TemporaryDirectory() as tmp:
    path = export_predictor(
      trainer.model,
      Path(tmp) / "predictor.pt",
      predictor_metadata(ds, trainer.model_cfg),
    )
    predictor = load_predictor(path, device=device)
  gen = torch.Generator().manual_seed(0)
  idx = torch.randint(ds.num_windows, (args.infer_batch,), generator=gen)
  history = torch.from_numpy(ds.history)[idx].to(device)
  command = torch.from_numpy(ds.command)[idx].to(device)
  times = []
  with torch.no_grad():
    for i in range(args.infer_runs + 5):
      _sync(device)
      start = time.perf_counter()
      predictor.module(history, command)
      _sync(device)
      if i >= 5:  # the first calls run TorchScript's profiling passes
        times.append(time.perf_counter() - start)
  print(
    f"inference: batch {args.infer_batch}, median {statistics.median(times) * 1000:.2f} ms"
    f" (min {min(times) * 1000:.2f}, {len(times)} runs)"
  )


if __name__ == "__main__":
  main()
