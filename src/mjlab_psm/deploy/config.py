"""sim2sim's settings beside eval's protocol: plain data, light to import (the CLI's help)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class Sim2SimCfg:
  task: str = "G1-Velocity-Vanilla"
  """The velocity task whose scene (robot and terrain), MuJoCo options and control rate the plant copies, and whose command limits and fall rule the trials use; the policy's inputs and outputs come from its ONNX file alone."""
  noise: bool = False
  """Corrupt the observations as the task's training does (its actor noise per term and a per-trajectory encoder bias), each replica with its own draws."""
  seed: int = 0
  """Seed of the noise draws."""
