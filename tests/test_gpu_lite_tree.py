"""`results/gpu_lite_tree.sh`, which shrinks the tree every device call
carries, on a small git repository: it must drop only what it may, and
`off` must give every dropped file back."""

import shutil
import subprocess
from pathlib import Path

import pytest

SCRIPT = Path(__file__).parents[1] / "results" / "gpu_lite_tree.sh"
FILES = (
  "README.md",
  "results/README.md",
  "results/figure.png",
  "results/gpu_chunk.sh",
  "results/policies/vanilla.pt",
  "results/policies/psm_prev.pt",
  "results/policies/in_progress/psm_1500.pt",
)


def git(repo: Path, *args: str) -> str:
  done = subprocess.run(
    ["git", *args], cwd=repo, capture_output=True, text=True, check=True
  )
  return done.stdout


def lite(repo: Path, *args: str) -> subprocess.CompletedProcess:
  return subprocess.run(
    ["bash", "results/gpu_lite_tree.sh", *args],
    cwd=repo,
    capture_output=True,
    text=True,
  )


@pytest.fixture
def repo(tmp_path):
  if shutil.which("git") is None:
    pytest.skip("git is not installed")
  git(tmp_path, "init", "-q", "-b", "main")
  git(tmp_path, "config", "user.email", "t@example.com")
  git(tmp_path, "config", "user.name", "t")
  for name in FILES:
    (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
    (tmp_path / name).write_text(name)
  shutil.copy(SCRIPT, tmp_path / "results" / SCRIPT.name)
  git(tmp_path, "add", "-A")
  git(tmp_path, "commit", "-q", "-m", "all")
  return tmp_path


def test_on_keeps_the_scripts_and_the_paths_given_and_off_restores_the_rest(repo):
  on = lite(repo, "on", "results/README.md", "results/policies/in_progress/psm_1500.pt")
  assert on.returncode == 0, on.stderr
  assert set(git(repo, "ls-files").split()) == {
    "README.md",
    "results/README.md",
    "results/gpu_chunk.sh",
    "results/gpu_lite_tree.sh",
    "results/policies/in_progress/psm_1500.pt",
  }
  for dropped in ("results/figure.png", "results/policies/vanilla.pt"):
    assert not (repo / dropped).exists()
  assert git(repo, "status", "--porcelain") == ""
  off = lite(repo, "off")
  assert off.returncode == 0, off.stderr
  assert git(repo, "branch", "--show-current").strip() == "main"
  assert "gpu-lite" not in git(repo, "branch")
  for name in FILES:
    assert (repo / name).read_text() == name


def test_on_refuses_a_dirty_tree_and_off_refuses_when_not_on(repo):
  (repo / "results/figure.png").write_text("changed")
  dirty = lite(repo, "on")
  assert dirty.returncode == 2 and "commit or stash" in dirty.stderr
  assert git(repo, "branch", "--show-current").strip() == "main"
  off = lite(repo, "off")
  assert off.returncode == 2 and "not on" in off.stderr
