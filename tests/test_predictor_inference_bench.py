"""`benchmarks/predictor_inference.py` on the CPU, for both shipped predictors.

Its figures come from device calls, so a file it cannot load must fail here
first; its eager copy must compute what the exported file does."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from mjlab_psm.constants import (
  BUNDLED_PREDICTOR,
  LAFAN1_PREDICTOR,
  bundled_predictor_path,
)

SCRIPT = Path(__file__).parents[1] / "benchmarks" / "predictor_inference.py"


@pytest.mark.parametrize("name", [BUNDLED_PREDICTOR, LAFAN1_PREDICTOR])
def test_eager_copy_reproduces_the_exported_predictor(name):
  env = {**os.environ, "CUDA_VISIBLE_DEVICES": ""}
  args = ["--device", "cpu", "--batch", "8", "--runs", "2"]
  args += ["--predictor", str(bundled_predictor_path(name))]
  done = subprocess.run(
    [sys.executable, str(SCRIPT), *args], env=env, capture_output=True, text=True
  )
  assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
  eager = next(line for line in done.stdout.splitlines() if "eager nn.GRU" in line)
  assert float(eager.split("max |diff|")[1]) < 1e-5, eager
