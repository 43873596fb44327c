"""Rendering, videos, rerun recordings and plots. Reads results and MuJoCo state; computes no physics."""
