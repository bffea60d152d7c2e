"""Mapping: the 2D semantic instance map (K x M x M, 5 cm cells) and the instance memory."""
