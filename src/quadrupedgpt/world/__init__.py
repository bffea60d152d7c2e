"""Simulated worlds: rooms, labelled objects and terrain patches, generated from a seed and a spec."""
