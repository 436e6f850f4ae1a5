"""A pure tensor function replayed from one CUDA graph.

At 4096 envs the GPU env step is launch-bound: PSM's per-step update issues
hundreds of small kernels, each costing a launch that dwarfs its work. A CUDA
graph records them once and replays them with one launch.
"""

from __future__ import annotations

from collections.abc import Callable

import torch
from torch.utils._pytree import tree_flatten, tree_unflatten


class GraphedFunction:
  """`fn`, recorded as a CUDA graph at its first call and replayed after.

  `fn` must be pure (its result depends on its tensor arguments only, it
  writes none of them) and free of host syncs, and every call must pass
  tensors of the first call's shapes and dtypes. Each call copies its
  arguments into the graph's own tensors; the tensors it returns belong to
  the graph and are overwritten by the next call: copy what must persist.
  """

  def __init__(self, fn: Callable, warmup: int = 3):
    self.fn, self.warmup = fn, warmup
    self._graph: torch.cuda.CUDAGraph | None = None

  def __call__(self, *args):
    leaves, spec = tree_flatten(args)
    if self._graph is None:
      self._capture(leaves, spec)
    elif spec != self._spec or any(
      x.shape != s.shape or x.dtype != s.dtype
      for x, s in zip(leaves, self._inputs, strict=True)
    ):
      raise ValueError("a graphed call got arguments unlike those it was recorded with")
    for static, x in zip(self._inputs, leaves, strict=True):
      static.copy_(x)
    self._graph.replay()
    return self._outputs

  def _capture(self, leaves: list, spec) -> None:
    if not all(isinstance(x, torch.Tensor) and x.is_cuda for x in leaves):
      raise ValueError("a CUDA graph takes CUDA tensors only")
    # Normal tensors: calls inside and outside inference mode may copy into them.
    with torch.inference_mode(False):
      self._inputs = [x.clone() for x in leaves]
    self._spec = spec
    args = tree_unflatten(self._inputs, spec)
    # Lazy library set-up (cuBLAS and cuDNN workspaces, kept per stream) must
    # not be recorded: warm up on the stream that then records.
    device = leaves[0].device
    side = torch.cuda.Stream(device)
    side.wait_stream(torch.cuda.current_stream(device))
    with torch.cuda.device(device), torch.cuda.stream(side):
      for _ in range(self.warmup):
        self.fn(*args)
    self._graph = torch.cuda.CUDAGraph()
    with torch.cuda.device(device), torch.cuda.graph(self._graph, stream=side):
      self._outputs = self.fn(*args)
    torch.cuda.current_stream(device).wait_stream(side)
