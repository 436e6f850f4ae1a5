"""Robot specs: the only place that knows a particular humanoid."""

from mjlab_psm.robots.g1 import G1
from mjlab_psm.robots.spec import MirrorSpec, RobotSpec

ROBOTS: dict[str, RobotSpec] = {G1.name: G1}
"""Robot specs by name, for configs that must stay plain data."""

__all__ = ["G1", "ROBOTS", "MirrorSpec", "RobotSpec"]
