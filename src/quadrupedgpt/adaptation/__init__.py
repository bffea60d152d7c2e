"""Location-Simulation-Selection (LSS) and its baselines."""
