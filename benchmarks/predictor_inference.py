"""Exported-predictor inference at RL batch sizes: ways to run it, side by side.

The PSM reward queries the frozen predictor once per control step for all envs,
so its latency at batch 4096 is paid 24 times per PPO iteration. This prints
the median latency of the exported TorchScript file as loaded, of the same
weights in an eager `nn.GRU` (cuDNN's packed weights), of the file in float16
(StyleState's `predictor_dtype`), and of each of those replayed from a CUDA
graph, with their ratio to the exported file.

    PYTHONPATH=src python benchmarks/predictor_inference.py --device cuda
"""

from __future__ import annotations

import argparse
import copy
import statistics
import time
import warnings

import torch

from mjlab_psm.constants import bundled_predictor_path
from mjlab_psm.predictor import MotionPredictor, PredictorConfig, load_predictor


def eager_copy(
  scripted: torch.nn.Module, cfg: PredictorConfig, device: str
) -> MotionPredictor:
  model = MotionPredictor(cfg)
  # Buffers a file lacks keep the network's defaults: older files have no
  # output_scale (ones), files without a posture head no posture_* (zeros).
  model.load_state_dict({**model.state_dict(), **scripted.state_dict()})
  model = model.to(device).eval()
  for layer in model.gru:
    layer.flatten_parameters()
  return model


def half_precision(scripted: torch.nn.Module):
  """The exported file in float16 as StyleState runs it (`predictor_dtype`)."""
  model = copy.deepcopy(scripted).half()
  return lambda h, c: model(h.half(), c.half()).float()


def graphed(fn, history: torch.Tensor, command: torch.Tensor):
  """Capture one call of `fn` in a CUDA graph; replaying it re-runs the kernels."""
  static_h, static_c = history.clone(), command.clone()
  stream = torch.cuda.Stream()
  stream.wait_stream(torch.cuda.current_stream())
  with torch.cuda.stream(stream):
    for _ in range(3):
      fn(static_h, static_c)
  torch.cuda.current_stream().wait_stream(stream)
  graph = torch.cuda.CUDAGraph()
  with torch.cuda.graph(graph):
    out = fn(static_h, static_c)

  def run(h, c):
    static_h.copy_(h)
    static_c.copy_(c)
    graph.replay()
    return out

  return run


def median_ms(fn, history, command, runs: int, device: str) -> float:
  times = []
  for _ in range(runs):
    if device != "cpu":
      torch.cuda.synchronize()
    t0 = time.perf_counter()
    fn(history, command)
    if device != "cpu":
      torch.cuda.synchronize()
    times.append((time.perf_counter() - t0) * 1e3)
  return statistics.median(times)


def main() -> None:
  ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  ap.add_argument(
    "--predictor",
    default=str(bundled_predictor_path()),
    help="default: the bundled one",
  )
  ap.add_argument("--device", default="cuda")
  ap.add_argument("--batch", type=int, default=4096)
  ap.add_argument("--runs", type=int, default=100)
  args = ap.parse_args()
  warnings.simplefilter("ignore")
  loaded = load_predictor(args.predictor, device=args.device)
  cfg = PredictorConfig(**loaded.metadata["model_config"])
  history = torch.randn(
    args.batch, cfg.history_len, cfg.history_dim, device=args.device
  )
  command = torch.randn(args.batch, cfg.command_dim, device=args.device)
  variants = {
    "exported (TorchScript)": loaded.module,
    "eager nn.GRU": eager_copy(loaded.module, cfg, args.device),
    "exported, float16": half_precision(loaded.module),
  }
  with torch.no_grad():
    if args.device != "cpu":
      variants.update(
        {
          f"{k} + CUDA graph": graphed(v, history, command)
          for k, v in list(variants.items())
        }
      )
    ref = loaded.module(history, command)
    results = {}
    for name, fn in variants.items():
      for _ in range(10):
        fn(history, command)
      err = (fn(history, command) - ref).abs().max().item()
      results[name] = (median_ms(fn, history, command, args.runs, args.device), err)
  base = results["exported (TorchScript)"][0]
  dev = torch.cuda.get_device_name() if args.device != "cpu" else "cpu"
  print(f"device: {dev}, batch {args.batch}, median of {args.runs} runs")
  for name, (ms, err) in results.items():
    print(f"  {name:<34} {ms:7.3f} ms  ratio {ms / base:5.2f}  max |diff| {err:.1e}")


if __name__ == "__main__":
  main()
