"""A step over tensors that stay in place, replayed from one CUDA graph.

At 4096 envs the GPU env step is launch-bound: PSM's per-step update issues
hundreds of small kernels, each costing a launch that dwarfs its work. A CUDA
graph records them once and replays them with one launch. The step reads and
writes its tensors where they live (the simulator's arrays, which mjlab keeps
in place for its own graph, and the state's buffers), so a replay needs no
copy of arguments in or results out (benchmarks/README.md has the timings).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import torch


class GraphedStep:
  """`step()`, recorded as a CUDA graph at its first call and replayed after.

  `step` takes no arguments and returns nothing: it reads tensors whose
  storage never moves and writes its results into such tensors in place, with
  no host sync. `state` lists every tensor it writes; the warm-up runs (cuBLAS
  and cuDNN set up lazily, which must not be recorded) would advance them, so
  they are restored before the recording. `sources()` returns the tensors it
  reads from others' code whose storage could move (a replay would then read
  stale memory): their addresses are checked at every call.
  """

  def __init__(
    self,
    step: Callable[[], None],
    state: Sequence[torch.Tensor],
    sources: Callable[[], Sequence[torch.Tensor]] = tuple,
    warmup: int = 3,
  ):
    if not all(isinstance(x, torch.Tensor) and x.is_cuda for x in state):
      raise ValueError("a CUDA graph takes CUDA tensors only")
    self.step, self.state, self.sources, self.warmup = step, state, sources, warmup
    self._graph: torch.cuda.CUDAGraph | None = None

  def __call__(self) -> None:
    addresses = [x.data_ptr() for x in self.sources()]
    if self._graph is None:
      self._record()
      self._addresses = addresses
    elif addresses != self._addresses:
      raise RuntimeError(
        "a tensor the CUDA graph reads has moved since it was recorded"
      )
    self._graph.replay()

  def _record(self) -> None:
    device = self.state[0].device
    with torch.inference_mode(False):
      before = [x.clone() for x in self.state]
    side = torch.cuda.Stream(device)
    side.wait_stream(torch.cuda.current_stream(device))
    with torch.cuda.device(device), torch.cuda.stream(side):
      for _ in range(self.warmup):
        self.step()
      for x, saved in zip(self.state, before, strict=True):
        x.copy_(saved)
    self._graph = torch.cuda.CUDAGraph()
    with torch.cuda.device(device), torch.cuda.graph(self._graph, stream=side):
      self.step()
    torch.cuda.current_stream(device).wait_stream(side)
