"""Videos of policies beside the clip on one clip window, rendered headless.

`render_window` picks one window of `clip_schedules` (by name, or the first
of a kind), rolls every policy out on its velocity schedule, one env each
(the window's nominal trial of `mjlab_psm.eval.protocol.plan`; with `pushes`
the disturbed one, the harness's push schedule), and replays the clip
kinematically over the same window beside them. The rollouts' states are
kept as qpos per step (`Rollouts`: root pose and joint angles) and rendered
afterwards with `mujoco.Renderer` on a copy of the task's single-world
`sim.mj_model`, so rendering reads none of the batched Warp data; the clip
is posed on the first policy's model. The protocol's warm-up is not shown:
frame k of a policy is step warm + k of its trajectory, frame k of the clip
the window's frame k. From a fall on, a policy's panel holds its last pose
before the fall.

Every robot has a panel with a camera that follows it: it looks at the root
from a fixed angle to the robot's heading, both smoothed over `smooth_s` so
that the gait's sway does not shake the view. The labelled panels are tiled
side by side and written as an MP4 (H.264, imageio-ffmpeg's ffmpeg), a PNG
filmstrip (one row per robot, `strip_frames` times) and optionally a GIF.

Offscreen rendering needs an OpenGL backend, chosen by MUJOCO_GL when mujoco
is first imported: mjlab sets egl on Linux (Mesa's EGL renders on the CPU
too); osmesa is the software fallback. Without one, `RenderError` says so.
"""

from __future__ import annotations

import copy
import os
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import imageio_ffmpeg
import mujoco
import numpy as np
from PIL import Image, ImageDraw, ImageFont
from scipy.ndimage import uniform_filter1d
from tqdm import tqdm

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.eval.disturbances import Disturbance
from mjlab_psm.eval.env import EvalEnv, EvalError
from mjlab_psm.eval.policies import PolicySpec, load_policy
from mjlab_psm.eval.protocol import ProtocolCfg, plan
from mjlab_psm.eval.rollout import Rollouts, run_rollouts
from mjlab_psm.eval.schedules import KINDS, Schedule, clip_schedules
from mjlab_psm.motion.clip import Clip
from mjlab_psm.motion.load import load_clips
from mjlab_psm.motion.resample import resample
from mjlab_psm.robots import G1, RobotSpec

GL_HINT = "set MUJOCO_GL=egl (or osmesa) to render without a display"
SHADOW_SIZE = 2048
"""Largest shadow map (px): the task models' 8192 take a second a frame on a CPU."""
GIF_COLORS = 64
"""Palette size of GIF frames: a 4 s, three-robot GIF at half size is 1.4 MB
(2.3 MB with 256 colours)."""
PUSH_SHOWN_S = 0.5
"""How long a scheduled push stays marked (arrow and label) after it lands."""


class RenderError(EvalError):
  """Rendering is impossible here (no GL backend) or badly set up."""


@dataclass(frozen=True)
class RenderCfg:
  width: int = 360
  """Pixels of one panel (one robot), even (H.264)."""
  height: int = 480
  fps: float = 25.0
  """Video frame rate; 50 Hz divided by it is the step between frames."""
  distance: float = 2.4
  """Camera distance (m) from the root."""
  elevation: float = -20.0
  """Camera elevation (degrees, negative looks down)."""
  azimuth: float = -120.0
  """Camera azimuth (degrees) relative to the heading: 0 looks along it from
  behind, -90 from the robot's left, -120 from its front left."""
  smooth_s: float = 1.0
  """Moving-average window of the camera's target and heading."""
  shadows: bool = True
  """Cast shadows (the shadow map takes most of a CPU frame's time)."""
  reflections: bool = False
  """Keep the floor's reflections."""
  multisample: int = 0
  """Offscreen anti-aliasing samples (4 quadruple a CPU frame's time)."""
  strip_frames: int = 6
  """Columns (evenly spaced times) of the filmstrip."""
  gif: bool = False
  """Also write a GIF of the tiled video."""
  gif_fps: float = 12.5
  """GIF frame rate; `fps` divided by it is the step between GIF frames."""
  gif_scale: float = 0.5
  """GIF size relative to the video."""

  def __post_init__(self):
    if self.width <= 0 or self.height <= 0 or self.width % 2 or self.height % 2:
      raise RenderError(
        f"panel size {self.width}x{self.height}: width and height must be even "
        "and positive (H.264)"
      )
    for name, ratio in (
      ("fps", CONTROL_FPS / self.fps),
      ("gif_fps", self.fps / self.gif_fps),
    ):
      if ratio < 1 or abs(ratio - round(ratio)) > 1e-9:
        raise RenderError(
          f"{name} {getattr(self, name):g} must divide "
          f"{CONTROL_FPS if name == 'fps' else self.fps:g} (a whole step between frames)"
        )
    if self.strip_frames < 1 or not 0 < self.gif_scale <= 1:
      raise RenderError("strip_frames must be >= 1 and gif_scale in (0, 1]")

  @property
  def stride(self) -> int:
    """Control steps per video frame."""
    return round(CONTROL_FPS / self.fps)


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


def qpos_layout(
  model: mujoco.MjModel, robot: RobotSpec = G1, entity: str = "robot"
) -> tuple[int, np.ndarray]:
  """(qpos address of the root's free joint, qpos addresses of the spec's
  joints in spec order) of mjlab's entity `entity` in `model`."""
  root = model.body(f"{entity}/{robot.root_body}")
  free = int(root.jntadr[0])
  if root.jntnum[0] < 1 or model.jnt_type[free] != mujoco.mjtJoint.mjJNT_FREE:
    raise RenderError(f"{robot.root_body} of entity {entity!r} has no free joint")
  joints = [model.joint(f"{entity}/{name}").id for name in robot.joint_names]
  return int(model.jnt_qposadr[free]), model.jnt_qposadr[joints]


def make_panel(
  title: str,
  subtitle: str,
  model: mujoco.MjModel,
  root_pos: np.ndarray,
  root_quat: np.ndarray,
  joint_pos: np.ndarray,
  cfg: RenderCfg,
  marks: tuple[Mark, ...] = (),
  robot: RobotSpec = G1,
) -> Panel:
  """A panel of T poses (root position, wxyz quaternion, spec-order joint
  angles); the model's other coordinates stay at `qpos0`."""
  free, joints = qpos_layout(model, robot)
  qpos = np.tile(model.qpos0, (len(root_pos), 1))
  qpos[:, free : free + 3] = root_pos
  qpos[:, free + 3 : free + 7] = root_quat
  qpos[:, joints] = joint_pos
  size = max(round(cfg.smooth_s * CONTROL_FPS), 1)
  root = np.asarray(root_pos, float)
  lookat = uniform_filter1d(root, size, axis=0, mode="nearest")
  heading = uniform_filter1d(yaw(root_quat), size, mode="nearest")
  return Panel(title, subtitle, model, qpos, root, lookat, heading, marks)


def yaw(quat: np.ndarray) -> np.ndarray:
  """(T,) unwrapped heading (rad) of (T, 4) wxyz quaternions."""
  w, x, y, z = np.asarray(quat, float).T
  return np.unwrap(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


def clip_panel(
  clip: Clip, window: Schedule, model: mujoco.MjModel, cfg: RenderCfg
) -> Panel:
  """The clip over `window`'s frames (`clip` at 50 Hz, as the window counts)."""
  f = slice(window.start_frame, window.start_frame + len(window.twist))
  return make_panel(
    f"clip {clip.name}",
    "kinematic replay",
    model,
    clip.root_pos[f],
    clip.root_quat[f],
    clip.joint_pos[f],
    cfg,
  )


def rollout_panel(
  title: str,
  subtitle: str,
  model: mujoco.MjModel,
  rollouts: Rollouts,
  warm: int,
  steps: int,
  cfg: RenderCfg,
  disturbances: Sequence[Disturbance] = (),
) -> Panel:
  """Trajectory 0 of `rollouts` from step `warm` on, `steps` frames; from a
  fall on, its last pose before the fall, noted. `disturbances` (those of its
  spec) are marked where they land before a fall."""
  fall = int(rollouts.fall_step[0])
  k = np.arange(warm, warm + steps)
  if fall >= 0:
    k = np.minimum(k, max(fall - 1, 0))
  marks = []
  for d in disturbances:
    at = d.step(CONTROL_FPS)
    if warm <= at < warm + steps and (fall < 0 or at < fall):
      marks.append(_push_mark(d, at - warm, rollouts.root_quat[0, at], steps))
  if fall >= 0:
    when = (
      f"at {(fall - warm) / CONTROL_FPS:.1f} s" if fall >= warm else "in the warm-up"
    )
    marks.append(Mark(max(fall - warm, 0), steps, f"fell {when}"))
  return make_panel(
    title,
    subtitle,
    model,
    rollouts.root_pos[0, k],
    rollouts.root_quat[0, k],
    rollouts.joint_pos[0, k],
    cfg,
    tuple(marks),
  )


def _push_mark(
  disturbance: Disturbance, frame: int, root_quat: np.ndarray, steps: int
) -> Mark:
  """A push's mark: its yaw-frame direction turned into the world at landing."""
  local = np.add(disturbance.impulse, disturbance.lin_kick[:2])
  norm = np.linalg.norm(local)
  push = None
  if norm > 0:
    h = yaw(root_quat[None])[0]
    c, s = np.cos(h), np.sin(h)
    x, y = local / norm
    push = (float(c * x - s * y), float(s * x + c * y))
  stop = min(frame + round(PUSH_SHOWN_S * CONTROL_FPS), steps)
  return Mark(frame, stop, disturbance.kind, push)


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


def pick_window(schedules: Sequence[Schedule], name: str | None, kind: str) -> Schedule:
  """The window called `name`, or the first of `kind`."""
  if kind not in KINDS:
    raise EvalError(f"unknown window kind {kind!r}; known: {', '.join(KINDS)}")
  found = [s for s in schedules if (s.name == name if name else s.kind == kind)]
  if not found:
    known = ", ".join(f"{s.name} ({s.kind})" for s in schedules)
    what = f"window {name!r}" if name else f"{kind} window"
    raise EvalError(f"no {what} among the clip windows: {known or 'none'}")
  return found[0]


def policy_panel(
  spec: PolicySpec,
  window: Schedule,
  protocol: ProtocolCfg,
  cfg: RenderCfg,
  pushes: bool = False,
  device: str = "cpu",
  seed: int = 0,
) -> Panel:
  """`spec` rolled out on `window` (its nominal trial, or with `pushes` its
  disturbed one) in a one-env copy of its task, as a panel."""
  if spec.clip is not None and spec.clip != window.clip:
    raise EvalError(
      f"policy {spec.name!r} tracks clip {spec.clip!r}, the window is of {window.clip!r}"
    )
  protocol = replace(protocol, seeds=1, envelope="none")
  env = EvalEnv(
    spec.task, 1, device, seed, clip=window.clip_file if spec.clip else None
  )
  try:
    group = "disturbed" if pushes else "nominal"
    trial = next(t for t in plan([window], protocol, env.limits) if t.group == group)
    policy = load_policy(spec, env)
    rollouts = run_rollouts(
      env, policy, [trial.spec], seed, protocol.fall_height, progress=spec.name
    )
    model = copy.copy(env.env.sim.mj_model)
  finally:
    env.close()
  return rollout_panel(
    spec.name,
    spec.task + (f"@{spec.clip}" if spec.clip else ""),
    model,
    rollouts,
    round(protocol.warmup_s * CONTROL_FPS),
    len(window.twist),
    cfg,
    trial.spec.disturbances,
  )


def render_window(
  policies: Sequence[str],
  clips: Path,
  out: Path,
  cfg: RenderCfg,
  protocol: ProtocolCfg,
  clip_names: Sequence[str] = (),
  window: str | None = None,
  kind: str = "forward",
  pushes: bool = False,
  device: str = "cpu",
  seed: int = 0,
) -> list[Path]:
  """The clip and every `NAME=[TASK[@CLIP]:]PATH` policy on one window of
  `protocol.duration_s` (module doc); returns the files written."""
  if not policies:
    raise EvalError("no --policy given: nothing to render beside the clip")
  specs = [PolicySpec.parse(p) for p in policies]
  check_gl()
  loaded = load_clips(clips, names=() if clips.is_file() else clip_names)
  schedules = clip_schedules(loaded, protocol.duration_s)
  chosen = pick_window(schedules, window, kind)
  panels = [policy_panel(s, chosen, protocol, cfg, pushes, device, seed) for s in specs]
  clip = resample(next(c for c in loaded if c.name == chosen.clip), CONTROL_FPS)
  panels.insert(0, clip_panel(clip, chosen, panels[0].model, cfg))
  count = frame_count(len(chosen.twist), cfg)
  return write_outputs(render_frames(panels, cfg), out / chosen.name, cfg, count)
