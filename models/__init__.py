"""Robot models shipped as package data (MJCF, vehicle.toml, .tir); no code."""
