"""The left-right mirror as a signed permutation of feature channels."""

from __future__ import annotations

from dataclasses import dataclass

import torch


@dataclass(frozen=True)
class Mirror:
  """`mirror(x)[..., i] = sign[i] * x[..., perm[i]]` on the last axis.

  Built so that it is an involution: mirror(mirror(x)) == x.
  """

  perm: tuple[int, ...]
  sign: tuple[float, ...]

  def __post_init__(self):
    n = len(self.perm)
    if sorted(self.perm) != list(range(n)) or len(self.sign) != n:
      raise ValueError("mirror perm must be a permutation matching sign")
    for i, j in enumerate(self.perm):
      if self.perm[j] != i or self.sign[j] != self.sign[i]:
        raise ValueError(f"mirror is not an involution at channel {i}")

  def __call__(self, x: torch.Tensor) -> torch.Tensor:
    perm = torch.as_tensor(self.perm, device=x.device)
    sign = torch.as_tensor(self.sign, device=x.device, dtype=x.dtype)
    return x[..., perm] * sign

  @staticmethod
  def concat(*parts: Mirror) -> Mirror:
    """Mirror of the concatenation of blocks, each mirrored by its own part."""
    perm: list[int] = []
    sign: list[float] = []
    offset = 0
    for p in parts:
      perm += [offset + i for i in p.perm]
      sign += list(p.sign)
      offset += len(p.perm)
    return Mirror(tuple(perm), tuple(sign))

  @staticmethod
  def identity(n: int) -> Mirror:
    return Mirror(tuple(range(n)), (1.0,) * n)

  @staticmethod
  def pairs(n_pairs: int, sign: float) -> Mirror:
    """`n_pairs` (left, right) scalars laid out as [left..., right...], swapped."""
    perm = tuple(range(n_pairs, 2 * n_pairs)) + tuple(range(n_pairs))
    return Mirror(perm, (sign,) * (2 * n_pairs))
