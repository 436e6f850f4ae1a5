"""MuJoCo's passive viewer on a running plant, paced to real time."""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING

from mjlab_psm.deploy.contract import DeployError

if TYPE_CHECKING:  # the display check stays light: no mjlab
  from mjlab_psm.deploy.plant import Plant
  from mjlab_psm.deploy.rollout import StepHook


def check_display() -> None:
  """Refuse the viewer where no display is set (Linux: DISPLAY, WAYLAND_DISPLAY)."""
  if sys.platform.startswith("linux") and not (
    os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
  ):
    raise DeployError(
      "--viewer: no display here (DISPLAY and WAYLAND_DISPLAY are unset); "
      "write a video with --video instead"
    )


@contextmanager
def live_viewer(plant: Plant) -> Iterator[StepHook]:
  """A step hook that shows `plant` in MuJoCo's passive viewer, paced to real
  time; once the window is closed the run goes on unseen."""
  import mujoco.viewer

  try:
    handle = mujoco.viewer.launch_passive(plant.model, plant.data)
  except RuntimeError as e:  # e.g. macOS outside mjpython
    raise DeployError(f"--viewer: {e}") from None
  clock = {"wall": time.monotonic(), "sim": 0.0}

  def hook(p: Plant) -> None:
    if not handle.is_running():
      return
    if p.data.time < clock["sim"]:  # a new trajectory
      clock["wall"] = time.monotonic() - p.data.time
    clock["sim"] = p.data.time
    handle.sync()
    ahead = p.data.time - (time.monotonic() - clock["wall"])
    if ahead > 0:
      time.sleep(ahead)

  with handle:
    yield hook
