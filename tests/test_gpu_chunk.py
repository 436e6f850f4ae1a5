"""`results/gpu_chunk.sh`, the script every device chunk runs, on the CPU.

Device time is the scarcest thing this project has: a chunk script that
breaks costs a session. A second seed's Vanilla trains a few iterations, its
PSM forks from Vanilla's checkpoint at FORK, and both come back in $OUT; a
tracker's second seed trains on its clip.
"""

import os
import shutil
import subprocess
import sys
import tarfile
from pathlib import Path

import torch

SCRIPT = Path(__file__).parents[1] / "results" / "gpu_chunk.sh"


def run_chunk(tmp_path: Path, in_dir: Path, **settings: str) -> Path:
  """`gpu_chunk.sh` on the CPU (4 envs, a checkpoint every iteration) with
  these environment settings; returns its $OUT."""
  out = tmp_path / "out"
  env = {
    **os.environ,
    "CUDA_VISIBLE_DEVICES": "",
    "MJLAB_WARP_QUIET": "1",
    "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
    "OUT": str(out),
    "RUNS_DIR": str(tmp_path / "runs"),
    "DEVICE": "cpu",
    "NUM_ENVS": "4",
    "SAVE_INTERVAL": "1",
    **settings,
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
  return out


def agent_yamls(out: Path) -> dict[str, str]:
  """Each run's params/agent.yaml in the chunk's logs.tgz, by run name."""
  with tarfile.open(out / "logs.tgz") as logs:
    return {
      m.name.split("/")[1]: logs.extractfile(m).read().decode()
      for m in logs.getmembers()
      if m.name.endswith("params/agent.yaml")
    }


def test_chunk_trains_a_second_seed_and_forks_psm_from_it(tmp_path):
  in_dir = tmp_path / "in"
  in_dir.mkdir()
  out = run_chunk(
    tmp_path, in_dir, RUNS="vanilla_seed7 psm_seed7", FORK="2", ITERATIONS="4"
  )
  names = sorted(p.name for p in out.iterdir())
  assert names == ["logs.tgz", "psm_seed7.pt", "vanilla_seed7.pt", "vanilla_seed7_2.pt"]
  vanilla = torch.load(out / "vanilla_seed7.pt", map_location="cpu", weights_only=False)
  psm = torch.load(out / "psm_seed7.pt", map_location="cpu", weights_only=False)
  assert vanilla["iter"] == 3  # iterations 0-3
  assert psm["iter"] > 2  # continued from Vanilla's iteration 2
  agents = agent_yamls(out)
  assert set(agents) == {"vanilla_seed7", "psm_seed7"}
  assert all(text.startswith("seed: 7\n") for text in agents.values())
  assert "load_checkpoint: ^vanilla_seed7_2\\.pt$" in agents["psm_seed7"]


def test_chunk_trains_a_tracking_seed_on_its_clip(tmp_path, shared_clips_dir):
  """`tracking_<clip>_seed7` tracks IN_DIR/<clip>.csv with seed 7."""
  in_dir = tmp_path / "in"
  in_dir.mkdir()
  shutil.copy(shared_clips_dir / "walk1_subject2.csv", in_dir)
  run = "tracking_walk1_subject2_seed7"
  out = run_chunk(tmp_path, in_dir, RUNS=run, ITERATIONS="2")
  assert sorted(p.name for p in out.iterdir()) == ["logs.tgz", f"{run}.pt"]
  tracker = torch.load(out / f"{run}.pt", map_location="cpu", weights_only=False)
  assert tracker["iter"] == 1  # iterations 0-1
  agent = agent_yamls(out)[run]
  assert agent.startswith("seed: 7\n")
  assert "g1_tracking" in agent
