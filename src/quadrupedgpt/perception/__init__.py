"""Perception: the camera model, segmenters and depth projection."""
