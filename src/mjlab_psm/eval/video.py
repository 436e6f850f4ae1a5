"""Panels of robot poses rendered headless, tiled, and written as video files.

Every panel is rendered with `mujoco.Renderer` on a copy of its own single-world
model, with a camera that looks at the root from a fixed angle to the robot's
heading, both smoothed over `RenderCfg.smooth_s`. The labelled panels are tiled
side by side and written as an MP4 (H.264, imageio-ffmpeg's ffmpeg), a PNG
filmstrip (one row per robot, `strip_frames` times) and optionally a GIF.

Offscreen rendering needs an OpenGL backend, chosen by MUJOCO_GL when mujoco is
first imported: mjlab sets egl on Linux (Mesa's EGL renders on the CPU too);
osmesa is the software fallback. Without one, `RenderError` says so.
"""

from __future__ import annotations

import copy
import os
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import imageio_ffmpeg
import mujoco
import numpy as np
from PIL import Image, ImageDraw, ImageFont
from tqdm import tqdm

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.eval.config import RenderCfg, RenderError

GL_HINT = "set MUJOCO_GL=egl (or osmesa) to render without a display"
SHADOW_SIZE = 2048
"""Largest shadow map (px): the task models' larger maps are slow to render on a CPU."""
GIF_COLORS = 64
"""Palette size of GIF frames: fewer colours than GIF's 256 keep the file small."""


@dataclass(frozen=True)
class Mark:
  """A note on frames [start, stop), with an arrow at the root along `push`
  (world frame, horizontal unit vector) where given."""

  start: int
  stop: int
  text: str
  push: tuple[float, float] | None = None


@dataclass(frozen=True)
class Panel:
  """One robot's frames: its poses, where its camera looks, what to note."""

  title: str
  subtitle: str
  model: mujoco.MjModel
  qpos: np.ndarray
  """(T, nq) one pose per control step."""
  root: np.ndarray
  """(T, 3) root position, where push arrows point."""
  lookat: np.ndarray
  """(T, 3) camera target: the smoothed root position."""
  heading: np.ndarray
  """(T,) smoothed root yaw (rad), unwrapped."""
  marks: tuple[Mark, ...] = ()


def open_renderer(model: mujoco.MjModel, height: int, width: int) -> mujoco.Renderer:
  """`mujoco.Renderer` for `model`, or a `RenderError` naming MUJOCO_GL."""
  try:
    return mujoco.Renderer(model, height, width)
  except Exception as e:  # noqa: BLE001 - every GL backend fails its own way
    backend = os.environ.get("MUJOCO_GL") or "(unset: glfw, which needs a display)"
    raise RenderError(
      f"no OpenGL context for offscreen rendering with MUJOCO_GL={backend} "
      f"({type(e).__name__}: {str(e).strip()}); {GL_HINT}"
    ) from None


def check_gl() -> None:
  """Fail fast, before any rollout, where no OpenGL backend renders."""
  open_renderer(mujoco.MjModel.from_xml_string("<mujoco/>"), 8, 8).close()


_OUTLINED = {"fill": "white", "stroke_width": 2, "stroke_fill": "black"}
"""Panel text: white, outlined in black, legible on sky and floor."""


class _PanelView:
  """One panel's renderer, scene state and following camera."""

  def __init__(self, panel: Panel, cfg: RenderCfg):
    self.panel, self.cfg = panel, cfg
    # A copy: buffer size, shadows and reflections are model fields.
    self.model = m = copy.copy(panel.model)
    m.vis.global_.offwidth = max(m.vis.global_.offwidth, cfg.width)
    m.vis.global_.offheight = max(m.vis.global_.offheight, cfg.height)
    m.vis.quality.shadowsize = min(m.vis.quality.shadowsize, SHADOW_SIZE)
    m.vis.quality.offsamples = cfg.multisample
    if not cfg.shadows:
      m.light_castshadow[:] = False
    if not cfg.reflections:
      m.mat_reflectance[:] = 0.0
    self.data = mujoco.MjData(self.model)
    self.renderer = open_renderer(self.model, cfg.height, cfg.width)
    self.camera = mujoco.MjvCamera()
    mujoco.mjv_defaultFreeCamera(self.model, self.camera)
    self.camera.distance = cfg.distance
    self.camera.elevation = cfg.elevation
    self.font = ImageFont.load_default(max(cfg.height // 24, 10))
    self.small = ImageFont.load_default(max(cfg.height // 34, 8))

  def frame(self, k: int) -> np.ndarray:
    """(H, W, 3) the panel at step k."""
    p = self.panel
    self.data.qpos[:] = p.qpos[k]
    mujoco.mj_forward(self.model, self.data)
    self.camera.lookat[:] = p.lookat[k]
    self.camera.azimuth = float(np.degrees(p.heading[k])) + self.cfg.azimuth
    self.renderer.update_scene(self.data, camera=self.camera)
    marks = [m for m in p.marks if m.start <= k < m.stop]
    for m in marks:
      if m.push is not None:
        _add_arrow(self.renderer.scene, p.root[k], np.array([*m.push, 0.0]))
    image = Image.fromarray(self.renderer.render())
    draw = ImageDraw.Draw(image)
    pad = max(self.cfg.height // 60, 2)
    lines = [(p.title, self.font), (p.subtitle, self.small)]
    lines += [(m.text, self.font) for m in marks]
    y = pad
    for text, font in lines:
      draw.text((pad, y), text, font=font, **_OUTLINED)
      y += font.getbbox("Ag")[3] + pad
    bottom = (pad, self.cfg.height - pad)
    draw.text(
      bottom, f"{k / CONTROL_FPS:.1f} s", font=self.small, anchor="ld", **_OUTLINED
    )
    return np.asarray(image)

  def close(self) -> None:
    self.renderer.close()


def _add_arrow(scene: mujoco.MjvScene, root: np.ndarray, push: np.ndarray) -> None:
  """A red arrow ending at the root from where the push comes."""
  if scene.ngeom >= scene.maxgeom:
    return
  geom = scene.geoms[scene.ngeom]
  scene.ngeom += 1
  mujoco.mjv_initGeom(
    geom,
    mujoco.mjtGeom.mjGEOM_ARROW,
    np.zeros(3),
    np.zeros(3),
    np.zeros(9),
    np.array([0.9, 0.1, 0.1, 1.0], dtype=np.float32),
  )
  geom.category = mujoco.mjtCatBit.mjCAT_DECOR
  start, end = root - 0.7 * push, root - 0.15 * push
  mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_ARROW, 0.03, start, end)


def render_frames(
  panels: Sequence[Panel], cfg: RenderCfg, progress: bool = True
) -> Iterator[np.ndarray]:
  """(P, H, W, 3) per video frame: every panel at steps 0, stride, ..."""
  views = []
  try:
    views = [_PanelView(p, cfg) for p in panels]
    steps = range(0, min(len(p.qpos) for p in panels), cfg.stride)
    for k in tqdm(steps, desc="render", unit="frame", disable=not progress):
      yield np.stack([v.frame(k) for v in views])
  finally:
    for v in views:
      v.close()


def frame_count(steps: int, cfg: RenderCfg) -> int:
  """Video frames of a window of `steps` control steps."""
  return len(range(0, steps, cfg.stride))


def write_outputs(
  frames: Iterable[np.ndarray], stem: Path, cfg: RenderCfg, count: int
) -> list[Path]:
  """Stream `count` (P, H, W, 3) frames, tiled side by side, into <stem>.mp4,
  keeping those of <stem>_filmstrip.png and, with `cfg.gif`, <stem>.gif."""
  stem.parent.mkdir(parents=True, exist_ok=True)
  picks = set(np.linspace(0, count - 1, cfg.strip_frames).round().astype(int).tolist())
  every = round(cfg.fps / cfg.gif_fps)
  strip, gif = [], []
  mp4 = stem.with_suffix(".mp4")
  writer = None
  try:
    for i, panels in enumerate(frames):
      tiled = np.ascontiguousarray(np.concatenate(list(panels), axis=1))
      if writer is None:
        size = (tiled.shape[1], tiled.shape[0])
        writer = imageio_ffmpeg.write_frames(
          str(mp4), size, fps=cfg.fps, macro_block_size=2, ffmpeg_log_level="error"
        )
        writer.send(None)
      writer.send(tiled)
      if i in picks:
        strip.append(panels)
      if cfg.gif and i % every == 0:
        gif.append(_scaled(tiled, cfg.gif_scale))
  finally:
    if writer is not None:
      writer.close()
  paths = [mp4, stem.with_name(stem.name + "_filmstrip.png")]
  Image.fromarray(filmstrip(strip)).save(paths[1], optimize=True)
  if cfg.gif:
    paths.append(stem.with_suffix(".gif"))
    write_gif(paths[-1], gif, cfg.gif_fps)
  return paths


def filmstrip(frames: Sequence[np.ndarray]) -> np.ndarray:
  """One row per panel, one column per (P, H, W, 3) frame."""
  n, p, h, w, c = np.shape(frames)
  return np.transpose(frames, (1, 2, 0, 3, 4)).reshape(p * h, n * w, c)


def _scaled(image: np.ndarray, scale: float) -> Image.Image:
  """`image` resized by `scale` and reduced to a palette of `GIF_COLORS`."""
  img = Image.fromarray(image)
  if scale != 1:
    size = (round(img.width * scale), round(img.height * scale))
    img = img.resize(size, Image.Resampling.LANCZOS)
  return img.quantize(
    GIF_COLORS, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE
  )


def write_gif(path: Path, frames: Sequence[Image.Image], fps: float) -> None:
  """An endlessly looping GIF of palette frames."""
  frames[0].save(
    path,
    save_all=True,
    append_images=list(frames[1:]),
    duration=round(1000 / fps),
    loop=0,
    optimize=True,
  )
