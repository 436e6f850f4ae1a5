"""Resampling to the control rate: linear for positions and joints, slerp for rotation."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from mjlab_psm.motion.clip import Clip


def slerp(q0: np.ndarray, q1: np.ndarray, tau: np.ndarray) -> np.ndarray:
  """Spherical interpolation of unit quaternions (..., 4), shortest arc."""
  dot = np.sum(q0 * q1, axis=-1, keepdims=True)
  q1 = np.where(dot < 0.0, -q1, q1)
  dot = np.clip(np.abs(dot), -1.0, 1.0)
  theta = np.arccos(dot)
  sin = np.sin(theta)
  tau = tau[..., None]
  small = sin < 1e-6
  w0 = np.where(small, 1.0 - tau, np.sin((1.0 - tau) * theta) / np.where(small, 1, sin))
  w1 = np.where(small, tau, np.sin(tau * theta) / np.where(small, 1, sin))
  out = w0 * q0 + w1 * q1
  return out / np.linalg.norm(out, axis=-1, keepdims=True)


def resample(clip: Clip, fps: float = 50.0) -> Clip:
  """The clip at `fps`, spanning the same time (the last frame may fall short)."""
  if clip.fps == fps:
    return clip
  n_out = int(np.floor(clip.duration * fps + 1e-9)) + 1
  t = np.arange(n_out) / fps * clip.fps
  i0 = np.minimum(np.floor(t).astype(int), clip.num_frames - 2)
  i1 = i0 + 1
  tau = t - i0

  def lerp(x: np.ndarray) -> np.ndarray:
    return x[i0] + (x[i1] - x[i0]) * tau[:, None]

  return replace(
    clip,
    fps=float(fps),
    root_pos=lerp(clip.root_pos),
    root_quat=slerp(clip.root_quat[i0], clip.root_quat[i1], tau),
    joint_pos=lerp(clip.joint_pos),
  )
