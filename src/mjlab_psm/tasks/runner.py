"""The PSM runner: mjlab's velocity runner, with an export that hides the style state.

The PSM state is a command term only so that it advances every step; the
policy never observes it. The exported ONNX metadata therefore lists the
commands a deployment must supply (the twist), exactly as Vanilla's does.
"""

from __future__ import annotations

from pathlib import Path

import onnx
from mjlab.tasks.velocity.rl import VelocityOnPolicyRunner

from mjlab_psm.tasks.style import STATE

TRAINING_ONLY_COMMANDS = (STATE,)


def drop_training_only_commands(onnx_path: Path) -> None:
  model = onnx.load(str(onnx_path))
  for entry in model.metadata_props:
    if entry.key == "command_names":
      names = [n for n in entry.value.split(",") if n not in TRAINING_ONLY_COMMANDS]
      entry.value = ",".join(names)
  onnx.save(model, str(onnx_path))


class PsmOnPolicyRunner(VelocityOnPolicyRunner):
  def save(self, path: str, infos=None):
    super().save(path, infos)
    _, _, onnx_path = self._get_export_paths(path)
    if onnx_path.exists():
      drop_training_only_commands(onnx_path)
