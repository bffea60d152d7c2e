"""Planning: cost maps, fast marching, frontier exploration and the navigator."""
