"""G1-Velocity-Vanilla and G1-Velocity-PSM."""
