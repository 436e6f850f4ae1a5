"""Headless rendering: frames of the G1, `mjlab-psm render`'s files, no GL backend.

conftest turns OpenGL off in this process (MUJOCO_GL=disable, read once when
mujoco loads), so whatever renders runs in a child process with MUJOCO_GL=egl.
"""

import os
import shutil
import subprocess
import sys

import imageio_ffmpeg
import numpy as np
import pytest
from PIL import Image

POSES = r"""
import sys
import numpy as np
from mjlab_psm.eval.render import RenderCfg, make_panel, render_frames
from mjlab.scene import Scene
from mjlab.tasks.registry import load_env_cfg
from mjlab_psm.robots import G1

cfg = load_env_cfg("G1-Velocity-Vanilla", play=True)
cfg.scene.num_envs = 1
model = Scene(cfg.scene, device="cpu").compile()
arms = np.zeros((2, len(G1.joint_names)))
arms[1, [G1.joint_names.index(f"{s}_shoulder_pitch_joint") for s in ("left", "right")]] = -2.0
arms[1, [G1.joint_names.index(f"{s}_knee_joint") for s in ("left", "right")]] = 1.2
root = np.tile([0.0, 0.0, 0.78], (2, 1))
quat = np.tile([1.0, 0.0, 0.0, 0.0], (2, 1))
render = RenderCfg(width=96, height=128, fps=50.0, shadows=False)
panel = make_panel("pose", "test", model, root, quat, arms, render)
np.save(sys.argv[1], np.stack([f[0] for f in render_frames([panel], render, False)]))
"""


def _child_env(gl: str) -> dict[str, str]:
  return {
    **os.environ,
    "MUJOCO_GL": gl,
    "CUDA_VISIBLE_DEVICES": "",
    "MJLAB_WARP_QUIET": "1",
  }


@pytest.fixture(scope="module")
def egl() -> dict[str, str]:
  """The environment of a child process that renders with EGL (skip where none)."""
  env = _child_env("egl")
  probe = (
    "import mujoco; mujoco.Renderer(mujoco.MjModel.from_xml_string('<mujoco/>'), 8, 8)"
  )
  if subprocess.run(
    [sys.executable, "-c", probe], env=env, capture_output=True
  ).returncode:
    pytest.skip("no EGL here (MUJOCO_GL=egl fails): nothing to render with")
  return env


def _render_psm(args: list[str], env: dict[str, str]) -> subprocess.CompletedProcess:
  exe = shutil.which("mjlab-psm")
  assert exe, "the `mjlab-psm` console script is not installed"
  return subprocess.run(
    [exe, "render", *args], env=env, capture_output=True, text=True, timeout=600
  )


def test_frames_show_the_robot_and_change_with_its_pose(egl, tmp_path):
  out = tmp_path / "poses.npy"
  subprocess.run(
    [sys.executable, "-c", POSES, str(out)], env=egl, check=True, timeout=300
  )
  frames = np.load(out)
  assert frames.shape == (2, 128, 96, 3) and frames.dtype == np.uint8
  for f in frames:
    assert f.std() > 20 and len(np.unique(f.reshape(-1, 3), axis=0)) > 200
  changed = np.abs(frames[0].astype(int) - frames[1]).max(-1) > 40
  assert changed.mean() > 0.01  # arms up and knees bent move many pixels


def test_render_writes_video_filmstrip_and_gif(egl, tmp_path, shared_clips_dir):
  out = tmp_path / "out"
  args = [
    "--policy", "still=zero", "--clips", str(shared_clips_dir),
    "--clip-names", "walk1_subject2", "--duration-s", "1", "--fps", "25",
    "--width", "64", "--height", "48", "--no-shadows", "--strip-frames", "3",
    "--gif", "--gif-scale", "1", "--out", str(out),
  ]  # fmt: skip
  done = _render_psm(args, egl)
  assert done.returncode == 0, done.stderr[-3000:]
  (mp4,) = out.glob("*.mp4")
  reader = imageio_ffmpeg.read_frames(str(mp4))
  meta = next(reader)
  assert tuple(meta["size"]) == (2 * 64, 48)  # the clip and one policy
  assert sum(1 for _ in reader) == 25  # 1 s at 25 fps
  strip = Image.open(mp4.with_name(mp4.stem + "_filmstrip.png"))
  assert strip.size == (3 * 64, 2 * 48)  # 3 times x 2 robots
  gif = Image.open(mp4.with_suffix(".gif"))
  assert gif.size == (2 * 64, 48) and gif.n_frames == 13  # every other frame


@pytest.mark.parametrize("backend", ["nonexistent", "disable"])
def test_without_a_gl_backend_the_message_names_mujoco_gl(backend, tmp_path):
  """An invalid MUJOCO_GL (refused when mujoco loads) and a disabled one
  (no context) both stop before any rollout, with the fix."""
  out, clip = tmp_path / "out", tmp_path / "walk.csv"
  clip.write_text(",".join(["0"] * 36) + "\n")  # a clip as far as --clips checks
  args = ["--policy", "a=zero", "--clips", str(clip), "--out", str(out)]
  done = _render_psm(args, _child_env(backend))
  assert done.returncode == 1
  last = done.stderr.strip().splitlines()[-1]
  assert last.startswith("error: ") and "MUJOCO_GL" in last
  assert "set MUJOCO_GL=egl (or osmesa)" in last
  assert not out.exists() and "Traceback" not in done.stderr
