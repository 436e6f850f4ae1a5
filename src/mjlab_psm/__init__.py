"""Predictive Style Matching (PSM) for humanoid locomotion, as an mjlab plugin."""

__version__ = "0.2.0"
