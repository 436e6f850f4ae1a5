"""Facts the offline and online code share, in one place (no mjlab, no torch).

`features/` computes them, `predictor/` checks a trained file against them,
the style terms and evaluation run at them.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path
from typing import Literal

CONTROL_FPS = 50.0
"""mjlab's env step rate (decimation 4 x 5 ms): clips, features and the
predictor all run at it."""

HISTORY_LEN = 25
"""Control steps of lower-body history the predictor reads (0.5 s)."""

HORIZON = 10
"""Control steps the predictor forecasts (0.2 s)."""

GAIT_NAMES = (
  "step_length",
  "step_width",
  "left_foot_pitch",
  "right_foot_pitch",
  "left_foot_yaw",
  "right_foot_yaw",
  "root_height",
  "duty_cycle",
)
"""The gait descriptors, the last 8 target channels in this order
(`features.gait` says how each is measured)."""

GAIT_UNITS = dict(
  zip(GAIT_NAMES, ("m", "m", "rad", "rad", "rad", "rad", "m", "fraction"), strict=True)
)
"""Unit of each gait descriptor, by name."""

FOOT_CHANNELS = tuple(f"{side}_foot_{a}" for side in ("left", "right") for a in "xyz")
"""History channels of the sole positions in the root's yaw frame (m)."""

TWIST_CHANNELS = ("root_vx", "root_vy", "root_wz")
"""The last history channels: the root's yaw-frame twist (m/s, rad/s)."""

STD_FLOOR = 1e-3
"""Floor on a channel's normalisation std, so constant channels do not blow up."""

PredictorFormat = Literal["torchscript", "state_dict"]
"""The predictor file formats `predictor.export_predictor` writes."""

BUNDLED_PREDICTOR = "predictor_g1_sources.pt"
"""The LAFAN1-G1 network with a posture head fitted on LAFAN1, TWIST2 and
ProtoMotions (its model card lies beside it)."""

LAFAN1_PREDICTOR = "predictor_g1.pt"
"""The network alone, trained on LAFAN1-G1 walking: the bundled predictor of
mjlab-psm 0.1, kept beside it and loadable by path."""


def bundled_predictor_path(name: str = BUNDLED_PREDICTOR) -> Path:
  """The packaged predictor file `name` (default: the bundled predictor)."""
  return Path(str(files("mjlab_psm") / "assets" / name))
