"""QuadrupedGPT: a quadruped agent with LMM reasoning, terrain-adaptive locomotion and cost-map planning."""

__version__ = "0.1.0"
