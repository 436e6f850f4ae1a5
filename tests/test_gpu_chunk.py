"""`results/gpu_chunk.sh`, the script every device chunk runs, on the CPU.

Device time is the scarcest thing this project has: a chunk script that
breaks costs a session. A second seed's Vanilla trains a few iterations, its
PSM forks from Vanilla's checkpoint at FORK, and both come back in $OUT.
"""

import os
import subprocess
import sys
import tarfile
from pathlib import Path

import torch

SCRIPT = Path(__file__).parents[1] / "results" / "gpu_chunk.sh"


def test_chunk_trains_a_second_seed_and_forks_psm_from_it(tmp_path):
  out, runs, in_dir = tmp_path / "out", tmp_path / "runs", tmp_path / "in"
  in_dir.mkdir()
  env = {
    **os.environ,
    "CUDA_VISIBLE_DEVICES": "",
    "MJLAB_WARP_QUIET": "1",
    "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
    "OUT": str(out),
    "RUNS_DIR": str(runs),
    "RUNS": "vanilla_seed7 psm_seed7",
    "DEVICE": "cpu",
    "NUM_ENVS": "4",
    "SAVE_INTERVAL": "1",
    "FORK": "2",
    "ITERATIONS": "4",
  }
  done = subprocess.run(
    ["bash", str(SCRIPT), "600", str(in_dir)],
    cwd=tmp_path,
    env=env,
    capture_output=True,
    text=True,
    timeout=900,
  )
  assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
  names = sorted(p.name for p in out.iterdir())
  assert names == ["logs.tgz", "psm_seed7.pt", "vanilla_seed7.pt", "vanilla_seed7_2.pt"]
  vanilla = torch.load(out / "vanilla_seed7.pt", map_location="cpu", weights_only=False)
  psm = torch.load(out / "psm_seed7.pt", map_location="cpu", weights_only=False)
  assert vanilla["iter"] == 3  # iterations 0-3
  assert psm["iter"] > 2  # continued from Vanilla's iteration 2
  with tarfile.open(out / "logs.tgz") as logs:
    agents = {
      m.name.split("/")[1]: logs.extractfile(m).read().decode()
      for m in logs.getmembers()
      if m.name.endswith("params/agent.yaml")
    }
  assert set(agents) == {"vanilla_seed7", "psm_seed7"}
  assert all(text.startswith("seed: 7\n") for text in agents.values())
  assert "load_checkpoint: ^vanilla_seed7_2\\.pt$" in agents["psm_seed7"]
