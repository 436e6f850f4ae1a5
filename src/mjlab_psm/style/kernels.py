"""The upper-body matching kernel, shared by PSM, the tracking baseline and evaluation."""

from __future__ import annotations

from collections.abc import Sequence

import torch
from mjlab.utils.lab_api.string import resolve_matching_names_values


def joint_sigmas(sigma: dict[str, float] | float, names: Sequence[str]) -> list[float]:
  """Kernel width (rad) of each joint in `names`, from name patterns or one float."""
  if isinstance(sigma, float | int):
    sigma = {".*": float(sigma)}
  # Default order: values follow `names`, not the patterns.
  _, matched, values = resolve_matching_names_values(
    data=sigma, list_of_strings=list(names)
  )
  if len(matched) != len(names):
    missing = sorted(set(names) - set(matched))
    raise ValueError(f"sigma gives no width for joints {missing}")
  bad = {n: v for n, v in zip(matched, values, strict=True) if not v > 0}
  if bad:
    raise ValueError(f"sigma must be positive (rad), got {bad}")
  return list(values)


def pose_kernel(
  q: torch.Tensor, target: torch.Tensor, sigma: torch.Tensor
) -> torch.Tensor:
  """exp(-(1/J) sum_j (q_j - target_j)^2 / sigma_j^2) over the last axis."""
  return torch.exp(-((q - target) / sigma).square().mean(-1))
