"""Scenes: scenario configs, the world (ground, sky, props), cameras and actors."""
