"""Locomotion: gait scheduler, controllers, rewards and the episode runner."""
