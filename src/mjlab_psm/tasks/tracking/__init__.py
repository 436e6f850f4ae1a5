"""G1-Tracking and G1-Tracking-FullBody: the clip-tracking baselines."""
