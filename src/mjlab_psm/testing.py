"""Test and benchmark helpers: synthetic predictor datasets with a real gait
structure and exact mirror symmetry (no clips, no mjlab).

Tests and benchmarks need data in the documented layout without the motion
pipeline. Every channel is a smooth function of a gait phase and the velocity
command, built so that mirroring a window gives the window of the mirrored gait
(phase + pi, vy and wz negated). Commands are biased to one side (vy, wz >= 0),
so mirrored inputs lie off the training distribution and the symmetry loss has
something to do.
"""

from __future__ import annotations

import numpy as np

from mjlab_psm.constants import FOOT_CHANNELS, GAIT_NAMES, TWIST_CHANNELS
from mjlab_psm.robots import G1

HISTORY_NAMES = G1.history_joints + FOOT_CHANNELS + TWIST_CHANNELS
COMMAND_OFFSETS = (0, 2, 4, 6, 8, 10)
"""Control steps ahead at which the command block samples the velocity command."""
COMMAND_NAMES = tuple(
  f"cmd_{a}_t{k}" for k in COMMAND_OFFSETS for a in ("vx", "vy", "wz")
)
TARGET_NAMES = G1.upper_body_joints + GAIT_NAMES
_OFFSETS = {
  "left_foot_y": 0.12,
  "left_foot_z": -0.72,
  "left_knee_joint": 0.4,
  "left_elbow_joint": 0.3,
  "step_width": 0.2,
  "root_height": 0.75,
  "duty_cycle": 0.6,
}
_COMMAND_CHANNEL = {"root_vx": 0, "root_vy": 1, "root_wz": 2}
_M = np.array([1.0, -1.0, -1.0])
"""Mirror of a (vx, vy, wz) command."""


def mirror_table(names: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
  """(perm, sign): left/right swap; roll, yaw, lateral and turning channels flip."""
  perm = []
  for n in names:
    partner = n.replace("left_", "#").replace("right_", "left_").replace("#", "right_")
    perm.append(names.index(partner))
  flips = ("_roll", "_yaw", "vy", "wz")
  sign = [
    -1.0 if any(f in n for f in flips) or n.endswith("_y") else 1.0 for n in names
  ]
  return np.array(perm, dtype=np.int64), np.array(sign, dtype=np.float32)


class _Channels:
  """Random smooth channel functions c(phase, v), mirror-equivariant by construction.

  For a base function F: a self-mirrored channel with sign s is
  0.5 * (F(phi, v) + s F(phi + pi, Mv)); a left channel is F(phi, v) and its
  right partner s F(phi + pi, Mv).
  """

  def __init__(self, names: tuple[str, ...], rng: np.random.Generator):
    self.names = names
    self.perm, self.sign = mirror_table(names)
    k = len(names)
    self.amp = rng.uniform(0.05, 0.3, (k, 2)) * np.array([1.0, 0.4])
    self.phase = rng.uniform(0, 2 * np.pi, (k, 2))
    self.gain = rng.normal(0.0, 0.15, (k, 3))
    self.offset = np.array([_OFFSETS.get(n, 0.0) for n in names])

  def _base(self, i: int, phi: np.ndarray, v: np.ndarray) -> np.ndarray:
    a, p = self.amp[i], self.phase[i]
    out = a[0] * np.sin(phi + p[0]) + a[1] * np.sin(2 * phi + p[1]) + v @ self.gain[i]
    name = self.names[i]
    if name in _COMMAND_CHANNEL:
      out = 0.15 * out + v[..., _COMMAND_CHANNEL[name]]
    return out + self.offset[i]

  def __call__(self, phi: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(T,) phase and (T, 3) command -> (T, channels)."""
    out = np.empty(phi.shape + (len(self.names),))
    for i, n in enumerate(self.names):
      j, s = int(self.perm[i]), float(self.sign[i])
      if j == i:
        out[:, i] = 0.5 * (
          self._base(i, phi, v) + s * self._base(i, phi + np.pi, v * _M)
        )
      elif n.startswith("left_"):
        out[:, i] = self._base(i, phi, v)
        out[:, j] = s * self._base(i, phi + np.pi, v * _M)
    return out


def make_synthetic_dataset(
  num_clips: int = 4,
  seconds_per_clip: float = 20.0,
  seed: int = 0,
  fps: float = 50.0,
  history_len: int = 25,
  horizon: int = 10,
  history_noise: float = 0.005,
) -> dict[str, np.ndarray]:
  """A dataset dict in the .npz layout `load_dataset` expects (`np.savez(path, **d)`)."""
  rng = np.random.default_rng(seed)
  hist_fn, target_fn = _Channels(HISTORY_NAMES, rng), _Channels(TARGET_NAMES, rng)
  dt = 1.0 / fps
  frames = int(round(seconds_per_clip * fps))
  pad = max(COMMAND_OFFSETS)
  total = frames + history_len + max(horizon, pad)
  parts: dict[str, list[np.ndarray]] = {"history": [], "command": [], "target": []}
  clip_index = []
  for c in range(num_clips):
    t = np.arange(total) * dt
    freq = rng.uniform(0.05, 0.2, 3)
    shift = rng.uniform(0, 2 * np.pi, 3)
    wave = np.sin(2 * np.pi * freq * t[:, None] + shift)
    v = np.array([0.7, 0.15, 0.3]) + np.array([0.4, 0.1, 0.25]) * wave
    omega = 2 * np.pi * (1.4 + 0.6 * v[:, 0])
    phi = rng.uniform(0, 2 * np.pi) + np.cumsum(omega) * dt
    x = hist_fn(phi, v) + rng.normal(0.0, history_noise, (total, len(HISTORY_NAMES)))
    y = target_fn(phi, v)
    ends = np.arange(history_len - 1, history_len - 1 + frames)
    parts["history"].append(np.stack([x[e - history_len + 1 : e + 1] for e in ends]))
    cmd = np.stack([v[ends + k] for k in COMMAND_OFFSETS], axis=1).reshape(frames, -1)
    parts["command"].append(cmd)
    parts["target"].append(np.stack([y[e + 1 : e + 1 + horizon] for e in ends]))
    clip_index.append(np.full(frames, c, dtype=np.int64))

  data: dict[str, np.ndarray] = {
    k: np.concatenate(p).astype(np.float32) for k, p in parts.items()
  }
  data["clip_index"] = np.concatenate(clip_index)
  data["clip_names"] = np.array([f"clip_{c:02d}" for c in range(num_clips)])
  for group, names in (
    ("history", HISTORY_NAMES),
    ("command", COMMAND_NAMES),
    ("target", TARGET_NAMES),
  ):
    arr = data[group].reshape(-1, len(names))
    perm, sign = mirror_table(names)
    data[f"{group}_names"] = np.array(names)
    data[f"{group}_mirror_perm"] = perm
    data[f"{group}_mirror_sign"] = sign
    data[f"{group}_mean"] = arr.mean(0).astype(np.float32)
    data[f"{group}_std"] = np.maximum(arr.std(0), 1e-3).astype(np.float32)
  data["fps"] = np.array(fps)
  data["history_len"] = np.array(history_len)
  data["horizon"] = np.array(horizon)
  data["feature_version"] = np.array("synthetic-1")
  data["robot"] = np.array("unitree_g1")
  return data
