"""Training windows and normalisation statistics from a set of clips.

The saved .npz is the contract with `mjlab_psm.predictor` (which never imports
the simulator side): windows, channel names, mirror tables and statistics,
and per clip its source and which target channels its source measured
(`target_mask`: a joint the source lacks holds the channel's mean and is left
out of the statistics, the losses and the metrics).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import torch
from scipy.ndimage import uniform_filter1d
from tqdm import tqdm

from mjlab_psm.constants import CONTROL_FPS, HISTORY_LEN, HORIZON, STD_FLOOR
from mjlab_psm.features.gait import ContactRule
from mjlab_psm.features.layout import FEATURE_VERSION, FeatureLayout
from mjlab_psm.features.offline import clip_features, windows
from mjlab_psm.motion.atomic import atomic_open
from mjlab_psm.motion.clip import Clip, require_length
from mjlab_psm.motion.kinematics import RobotKinematics
from mjlab_psm.motion.load import clip_files, clip_sources, load_clips
from mjlab_psm.motion.resample import resample
from mjlab_psm.motion.walking import WalkingFilterCfg, walking_segments
from mjlab_psm.robots import G1, RobotSpec


@dataclass
class DatasetSummary:
  clips: list[str] = field(default_factory=list)
  sources: dict[str, str] = field(default_factory=dict)
  """Each clip's source."""
  minutes_total: dict[str, float] = field(default_factory=dict)
  minutes_kept: dict[str, float] = field(default_factory=dict)
  windows: dict[str, int] = field(default_factory=dict)
  upper_highpass_s: float | None = None
  """Moving-average window (s) removed from the upper-body targets; None: raw."""

  def table(self) -> str:
    width = max([24, *(len(c) + 2 for c in self.clips)])
    rows = [f"{'clip':<{width}}{'minutes':>9}{'kept':>9}{'windows':>10}  source"]
    for c in self.clips:
      rows.append(
        f"{c:<{width}}{self.minutes_total[c]:>9.2f}{self.minutes_kept[c]:>9.2f}"
        f"{self.windows[c]:>10d}  {self.sources.get(c, '')}"
      )
    rows.append(
      f"{'total':<{width}}{sum(self.minutes_total.values()):>9.2f}"
      f"{sum(self.minutes_kept.values()):>9.2f}{sum(self.windows.values()):>10d}"
    )
    if self.upper_highpass_s is not None:
      rows.append(
        f"upper-body targets: mean pose + swing ({self.upper_highpass_s:g} s "
        "moving average removed)"
      )
    return "\n".join(rows)


def slow_upper_body(
  target: torch.Tensor, num_upper: int, seconds: float
) -> torch.Tensor:
  """(T, num_upper) centred moving average of a segment's upper-body targets.

  The window is an odd number of frames, so it centres on the frame it
  smooths; reflected at the segment's ends, the average there stays near the
  local posture.
  """
  window = 2 * round(seconds * CONTROL_FPS / 2) + 1
  upper = target[:, :num_upper].double().numpy()
  return torch.from_numpy(uniform_filter1d(upper, window, axis=0, mode="reflect"))


def build_dataset(
  clips: Sequence[Clip],
  robot: RobotSpec = G1,
  walking: WalkingFilterCfg | None = None,
  rule: ContactRule | None = None,
  progress: bool = True,
  upper_highpass_s: float | None = None,
) -> tuple[dict[str, np.ndarray], DatasetSummary]:
  """Arrays in the predictor's dataset format, and what the filter kept.

  With `upper_highpass_s`, each upper-body target channel of a walking segment
  becomes mean + (y - its centred `upper_highpass_s` moving average), the mean
  (`upper_highpass_centre`) over all windows built: a swing-only target. A subject's static arm posture
  does not follow from its legs, the gait-locked swing does, and the model's
  output stays mean posture + swing. Gait descriptors and inputs are unchanged.
  """
  if upper_highpass_s is not None and upper_highpass_s <= 0:
    raise ValueError(f"upper_highpass_s must be positive, got {upper_highpass_s}")
  walking = walking or WalkingFilterCfg()
  rule = rule or ContactRule()
  layout = FeatureLayout.from_robot(robot)
  kin = RobotKinematics(robot)
  summary = DatasetSummary(upper_highpass_s=upper_highpass_s)
  nu = layout.num_upper
  hist, cmd, tgt, slow, idx, masks = [], [], [], [], [], []
  for ci, clip in enumerate(tqdm(clips, desc="clips", disable=not progress)):
    clip = resample(clip, CONTROL_FPS)
    require_length(clip, HISTORY_LEN + HORIZON)
    summary.clips.append(clip.name)
    summary.sources[clip.name] = clip.source_name or "-"
    masks.append(target_mask(clip, layout))
    summary.minutes_total[clip.name] = clip.num_frames / CONTROL_FPS / 60
    kept, count = 0, 0
    for seg in walking_segments(clip, walking):
      if seg.num_frames < HISTORY_LEN + HORIZON:
        continue
      feats = clip_features(seg, kin.forward(seg), layout, rule)
      h, c, t = windows(feats)
      if upper_highpass_s is not None:
        lo = slow_upper_body(feats.target, nu, upper_highpass_s)
        slow.append(windows(replace(feats, target=lo))[2])
      hist.append(h)
      cmd.append(c)
      tgt.append(t)
      idx.append(torch.full((h.shape[0],), ci, dtype=torch.int64))
      kept += seg.num_frames
      count += h.shape[0]
    summary.minutes_kept[clip.name] = kept / CONTROL_FPS / 60
    summary.windows[clip.name] = count
  if not hist:
    raise ValueError("no training windows: the walking filter kept nothing")
  h, c, t = torch.cat(hist), torch.cat(cmd), torch.cat(tgt)
  clip_index = torch.cat(idx)
  mask = torch.as_tensor(np.stack(masks))
  measured = mask[clip_index][:, None, :].expand_as(t)
  mean = _masked_mean(t, measured)
  if upper_highpass_s is not None:
    upper = t[..., :nu].double()
    t[..., :nu] = (upper - torch.cat(slow) + mean[:nu]).float()
  t = torch.where(measured, t, mean.float())
  data = {
    "history": h.numpy(),
    "command": c.numpy(),
    "target": t.numpy(),
    "clip_index": clip_index.numpy(),
    "clip_names": np.array(summary.clips),
    "clip_sources": np.array([summary.sources[n] for n in summary.clips]),
    "target_mask": mask.numpy(),
    "history_names": np.array(layout.history_names),
    "command_names": np.array(layout.command_names),
    "target_names": np.array(layout.target_names),
    "fps": np.array(CONTROL_FPS),
    "history_len": np.array(HISTORY_LEN),
    "horizon": np.array(HORIZON),
    "feature_version": np.array(FEATURE_VERSION),
    "robot": np.array(robot.name),
  }
  if upper_highpass_s is not None:
    data["upper_highpass_s"] = np.array(float(upper_highpass_s))
    data["upper_highpass_centre"] = mean[:nu].float().numpy()
  for block, arr, mirror in (
    ("history", h, layout.history_mirror),
    ("command", c, layout.command_mirror),
    ("target", t, layout.target_mirror),
  ):
    flat = arr.reshape(-1, arr.shape[-1]).double()
    if block == "target":
      keep = measured.reshape(flat.shape)
      mean = _masked_mean(flat, keep)
      var = ((flat - mean) ** 2 * keep).sum(0) / (keep.sum(0) - 1).clamp_min(1)
      data["target_mean"] = mean.float().numpy()
      data["target_std"] = var.sqrt().clamp_min(STD_FLOOR).float().numpy()
    else:
      data[f"{block}_mean"] = flat.mean(0).float().numpy()
      data[f"{block}_std"] = flat.std(0).clamp_min(STD_FLOOR).float().numpy()
    data[f"{block}_mirror_perm"] = np.array(mirror.perm, dtype=np.int64)
    data[f"{block}_mirror_sign"] = np.array(mirror.sign, dtype=np.float32)
  return data, summary


def target_mask(clip: Clip, layout: FeatureLayout) -> np.ndarray:
  """(25,) bool: the upper-body joints the clip's source measured, then the
  gait descriptors (always: the legs are measured)."""
  upper = np.ones(layout.num_upper, dtype=bool)
  if clip.joint_mask is not None:
    upper = clip.joint_mask[list(layout.upper_body_joint_ids)]
  gait = np.ones(len(layout.target_names) - layout.num_upper, dtype=bool)
  return np.concatenate([upper, gait])


def _masked_mean(x: torch.Tensor, keep: torch.Tensor) -> torch.Tensor:
  """Per-channel (last axis) float64 mean of `x` where `keep`."""
  x, keep = x.double().reshape(-1, x.shape[-1]), keep.reshape(-1, x.shape[-1])
  return (x * keep).sum(0) / keep.sum(0).clamp_min(1)


def save_dataset(data: dict[str, np.ndarray], path: str | Path) -> None:
  """Write atomically, so a failed build never leaves a half-written file."""
  path = Path(path)
  path.parent.mkdir(parents=True, exist_ok=True)
  with atomic_open(path) as f:
    np.savez_compressed(f, **data)


def windows_from_clips(
  source: Path,
  names: Sequence[str] = (),
  exclude: Sequence[str] = (),
  upper_highpass_s: float | None = None,
) -> dict[str, np.ndarray]:
  """Windows of the clips in `source` (a directory, only `names` if given, or
  one clip file: `motion.load_clips`), printing what the walking filter kept,
  with each source's licence and whether it may be trained on."""
  clips = load_clips(source, names=tuple(names), exclude=tuple(exclude))
  data, summary = build_dataset(clips, upper_highpass_s=upper_highpass_s)
  infos = {i.name: i for i in clip_sources(source).values()}
  sources = sorted({c.source_name for c in clips})
  data["source_names"] = np.array(sources)
  data["source_licences"] = np.array([infos[s].licence for s in sources])
  data["source_trainable"] = np.array([infos[s].train for s in sources])
  print(summary.table())
  return data


def windows_source(
  source: Path,
  names: Sequence[str] = (),
  exclude: Sequence[str] = (),
) -> Path | dict[str, np.ndarray]:
  """An .npz of windows as is, or windows built from a directory of clips or
  one clip file (an .npz is taken for windows: clips in npz need a directory)."""
  if not source.exists():
    raise FileNotFoundError(
      f"{source}: no such windows file (.npz), clip file or clips directory"
    )
  if source.is_file() and source.suffix.lower() not in (".csv", ".pkl", ".npy"):
    return source
  return windows_from_clips(source, names, exclude)


def training_windows(source: Path, metadata: dict) -> Path | dict[str, np.ndarray]:
  """The windows of a predictor's own training clips (its `metadata`) in
  `source`, a clips directory (which may hold the evaluated clips too: they
  must not reach a baseline fitted here) or a windows .npz, taken as is."""
  if not source.is_dir():
    return windows_source(source)
  names = tuple(metadata["training"]["data"]["train_clips"])
  stems = {p.stem for p in clip_files(source)}
  missing = [n for n in names if n not in stems]
  if missing:
    raise FileNotFoundError(
      f"{source} lacks the predictor's training clips {missing}, which the "
      "linear baseline is fitted on: pass --train-data (clips directory or .npz)"
    )
  return windows_source(source, names=names)
