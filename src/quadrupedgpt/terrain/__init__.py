"""Terrains as data: a frozen dataclass of parameters per kind, built into a MuJoCo height field."""
