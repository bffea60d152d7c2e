"""The skill registry and the built-in skills."""
