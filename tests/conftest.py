"""Shared fixtures. Forces Warp and torch onto the CPU before either starts CUDA."""

import os

os.environ["CUDA_VISIBLE_DEVICES"] = ""
os.environ.setdefault("MJLAB_WARP_QUIET", "1")
os.environ.setdefault("MUJOCO_GL", "disable")

import gc  # noqa: E402
import shutil  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import pytest  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


_FRESH_LOAD = """
import sys
sys.modules["mjlab_psm"] = None  # any import of project code would now fail
import torch
extra = {"metadata.json": ""}
module = torch.jit.load(sys.argv[1], _extra_files=extra)
assert not [m for m, v in sys.modules.items() if m.startswith("mjlab") and v is not None]
io = torch.load("io.pt")
torch.save({"out": module(io["history"], io["command"]), "meta": extra["metadata.json"]},
           "out.pt")
"""


@pytest.fixture(scope="session")
def fresh_jit_load():
  """`run(path, history, command, workdir) -> (outputs, metadata JSON)`: a
  predictor file run by plain `torch.jit.load` in a child Python that cannot
  import project code."""
  import torch

  def run(path, history, command, workdir: Path):
    torch.save({"history": history, "command": command}, workdir / "io.pt")
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
    subprocess.run(
      [sys.executable, "-I", "-W", "ignore", "-c", _FRESH_LOAD, str(path)],
      cwd=workdir,
      env=env,
      check=True,
      timeout=120,
    )
    result = torch.load(workdir / "out.pt")
    return result["out"], result["meta"]

  return run


LAFAN_SUBDIR = "lafan1_g1_walk"
SHARED = "check out ../shared beside the repository"
"""The end of every skip for missing data: where the data is looked for."""


def _clip_dirs() -> list[Path]:
  """Where the clips are looked for: $MJLAB_PSM_DATA (the clips' folder, or a data
  root holding lafan1_g1_walk/), else ../shared/data/lafan1_g1_walk."""
  env = os.environ.get("MJLAB_PSM_DATA")
  if env:
    return [Path(env), Path(env) / LAFAN_SUBDIR]
  return [REPO.parent / "shared" / "data" / LAFAN_SUBDIR]


@pytest.fixture(scope="session")
def shared_clips_dir() -> Path:
  """Real LAFAN1-G1 walking clips (../shared or $MJLAB_PSM_DATA)."""
  dirs = _clip_dirs()
  for path in dirs:
    if any(path.glob("*.csv")):
      return path
  where = " or ".join(str(p) for p in dirs)
  pytest.skip(
    f"missing data: no LAFAN1-G1 clips in {where}: set MJLAB_PSM_DATA or {SHARED}"
  )


@pytest.fixture(scope="session")
def ref_policy_dir() -> Path:
  """The reference policy: a run of mjlab's stock flat G1 velocity task, with
  model_1300.pt, policy.onnx, env.yaml and agent.yaml (../shared/policies or
  $MJLAB_PSM_REFERENCE_POLICY)."""
  env = os.environ.get("MJLAB_PSM_REFERENCE_POLICY")
  shared = REPO.parent / "shared" / "policies" / "mjlab-g1-flat-vanilla-it1300"
  path = Path(env) if env else shared
  if not (path / "model_1300.pt").is_file():
    pytest.skip(
      f"missing data: no reference policy (model_1300.pt) in {path}: set "
      f"MJLAB_PSM_REFERENCE_POLICY or {SHARED}"
    )
  return path


@pytest.fixture(scope="module")
def make_env():
  """Build a registered task's env on Warp's CPU backend (few envs, no pushes).

  Module-scoped: a module's envs are closed and collected when it ends, so the
  suite's memory peaks with the largest module, not with all envs at once."""
  from mjlab.envs import ManagerBasedRlEnv
  from mjlab.tasks.registry import load_env_cfg

  built = []

  def make(task: str, num_envs: int = 2, play: bool = False, edit=None):
    cfg = load_env_cfg(task, play=play)
    cfg.scene.num_envs = num_envs
    cfg.events.pop("push_robot", None)
    if edit is not None:
      edit(cfg)
    env = ManagerBasedRlEnv(cfg, device="cpu")
    env.reset()
    built.append(env)
    return env

  yield make
  for env in built:
    env.close()
  built.clear()
  gc.collect()


@pytest.fixture(scope="session")
def run_psm():
  """Run the installed `mjlab-psm ARGS` on CPU; with `ok`, fail unless it exits 0."""
  exe = shutil.which("mjlab-psm")
  assert exe, "the `mjlab-psm` console script is not installed"
  env = {**os.environ, "CUDA_VISIBLE_DEVICES": "", "MJLAB_WARP_QUIET": "1"}

  def run(*args: str, cwd=None, ok: bool = True) -> subprocess.CompletedProcess:
    out = subprocess.run(
      [exe, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=900
    )
    if ok:
      assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    return out

  return run
