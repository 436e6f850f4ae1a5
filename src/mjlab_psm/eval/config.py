"""The evaluation's settings and its error type, free of mjlab and torch.

The commands nest these configs in their own and check them before mjlab's slow
import.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from mjlab_psm.constants import CONTROL_FPS
from mjlab_psm.inputs import InputError


class EvalError(InputError):
  """Bad evaluation input (file, task, policy); the message says what to fix."""


class RenderError(EvalError):
  """Rendering is impossible here (no GL backend) or badly set up."""


@dataclass
class ProtocolCfg:
  """Schedules, replicas, pushes and recovery of the evaluation protocol."""

  duration_s: float = 10.0
  """Length of every schedule (clip windows and scripted), after the warm-up."""
  warmup_s: float = 1.0
  """Seconds before every schedule in which the command ramps up from standing; not measured."""
  seeds: int = 2
  """Replicas of every trajectory (independent reset and randomisation draws)."""
  push_impulse: float = 40.0
  """Impulse (N s) of the scheduled pushes: 1.2 m/s on the 33.3 kg G1, about twice the largest training push."""
  envelope: Literal["full", "small", "none"] = "full"
  """Push-envelope grid: 8 directions x 5 impulses (30-150 N s), 2 x 2 for quick runs, or none."""
  envelope_speed: float = 0.5
  """Forward command (m/s) while the envelope pushes land (a tracking task follows its clip instead)."""
  envelope_push_s: float = 1.0
  """Time after the warm-up at which the envelope push lands."""
  envelope_watch_s: float = 3.0
  """Time after the envelope push within which a fall counts."""
  recovery_eps: float = 0.25
  """Planar velocity error (m/s) below which the robot has recovered."""
  recovery_hold_s: float = 0.2
  """How long the error must stay below the recovery threshold."""
  post_window_s: float = 1.0
  """Window after a disturbance of the post-disturbance velocity error."""
  fall_height: float = 0.4
  """Root height (m) below which the robot counts as fallen."""

  def check(self) -> None:
    """Refuse settings that leave nothing to measure (`EvalError`)."""
    if self.seeds < 1:
      raise EvalError(f"--seeds {self.seeds}: must be >= 1")
    if not self.duration_s > 0:
      raise EvalError(f"--duration-s {self.duration_s:g}: must be > 0")
    if self.warmup_s < 0:
      raise EvalError(f"--warmup-s {self.warmup_s:g}: must be >= 0")


@dataclass(frozen=True)
class RenderCfg:
  """Panel size, frame rates, camera and outputs of `render`."""

  width: int = 360
  """Pixels of one panel (one robot), even (H.264)."""
  height: int = 480
  """Pixels of one panel's height, even (H.264)."""
  fps: float = 25.0
  """Video frame rate, a divisor of the 50 Hz control rate (a whole number of steps between frames)."""
  distance: float = 2.4
  """Camera distance (m) from the root."""
  elevation: float = -20.0
  """Camera elevation (degrees, negative looks down)."""
  azimuth: float = -120.0
  """Camera azimuth (degrees) relative to the heading: 0 looks along it from behind, -90 from the robot's left, -120 from its front left."""
  smooth_s: float = 1.0
  """Moving-average window (s) of the camera's target and heading, so that the gait's sway does not shake the view."""
  shadows: bool = True
  """Cast shadows (the shadow map takes most of a CPU frame's time)."""
  reflections: bool = False
  """Keep the floor's reflections."""
  multisample: int = 0
  """Offscreen anti-aliasing samples (slow on a CPU)."""
  strip_frames: int = 6
  """Columns (evenly spaced times) of the filmstrip."""
  gif: bool = False
  """Also write a GIF of the tiled video, at --gif-fps and --gif-scale of its size."""
  gif_fps: float = 12.5
  """GIF frame rate, a divisor of --fps."""
  gif_scale: float = 0.5
  """GIF size relative to the video, in (0, 1]."""

  def check(self) -> None:
    """Refuse a size or rate that cannot be rendered (`RenderError`)."""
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
          f"--{name.replace('_', '-')} {getattr(self, name):g} must divide "
          f"{CONTROL_FPS if name == 'fps' else self.fps:g} (a whole step between frames)"
        )
    if self.strip_frames < 1 or not 0 < self.gif_scale <= 1:
      raise RenderError("--strip-frames must be >= 1 and --gif-scale in (0, 1]")

  @property
  def stride(self) -> int:
    """Control steps per video frame."""
    return round(CONTROL_FPS / self.fps)
