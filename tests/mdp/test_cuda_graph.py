"""`StyleStateCfg.cuda_graph` on the CPU: refused with a clear reason.

CUDA graphs need a GPU, which the tests never see (conftest hides it); the
graphed update is checked against the eager one on the device by
`benchmarks/psm_cuda_graph_check.py`.
"""

import pytest
import torch

from mjlab_psm.mdp.cuda_graph import GraphedStep


def _with(**fields):
  def edit(cfg):
    for name, value in fields.items():
      setattr(cfg.commands["psm"], name, value)

  return edit


def test_cuda_graph_on_the_cpu_is_refused(make_env):
  with pytest.raises(ValueError, match="needs a CUDA device, not cpu"):
    make_env("G1-Velocity-PSM", edit=_with(cuda_graph=True))


def test_cuda_graph_and_compile_are_refused_together(make_env):
  with pytest.raises(ValueError, match="exclude each other"):
    make_env("G1-Velocity-PSM", edit=_with(cuda_graph=True, compile=True))


def test_graphed_step_refuses_cpu_tensors():
  x = torch.zeros(3)
  with pytest.raises(ValueError, match="CUDA tensors only"):
    GraphedStep(lambda: x.add_(1), state=(x,))
