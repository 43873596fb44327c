"""Ruts into MuJoCo's heightfield as they form: the heights near the wheels, written into the
compiled model's hfield data each control period (both the plant's own loop and the compiled run
loop call it)."""

import math
from typing import NamedTuple

import numpy as np
from numba import njit


class HfieldSync(NamedTuple):
    """What the rut sync reads and writes: wheel centres, the ground, and the model's hfield
    as stored (normalised by its geom height ``z_low`` and elevation scale ``z_top``, row 0 at -y)."""

    xpos: np.ndarray
    """MjData's body positions [m]."""
    wheel_body: np.ndarray
    """The wheels' body ids (4,)."""
    heights: np.ndarray
    """The plant's heightfield heights [m] (ny, nx), ruts imprinted."""
    hmeta: np.ndarray
    """Their grid (`agro_mj.terrain.heightfield.Heightfield.meta`)."""
    data: np.ndarray
    """The model's hfield data (nrow, ncol), a view of ``MjModel.hfield_data``."""
    z_low: float
    """The hfield geom's height [m]."""
    z_top: float
    """The hfield's elevation scale [m]."""


def no_sync(xpos: np.ndarray, wheel_body: np.ndarray) -> HfieldSync:
    """The bundle of a plant with no ruts to copy (no heightfield, or ruts off): no heights,
    so `sync_hfield_block` writes nothing. Its fields have the types of a real one, so the
    compiled run loop has one specialisation per plant whether the ruts are synced or not."""
    return HfieldSync(xpos, wheel_body, np.zeros((0, 0)), np.zeros(4), np.zeros((0, 0), np.float32), 0.0, 1.0)


@njit(cache=True)
def sync_hfield_block(sync, margin):
    """Write the heights within ``margin`` [m] of the wheel centres into the model's hfield
    (``sync``: `HfieldSync`), normalised as `agro_mj.terrain.mujoco_hfield.write_hfield_data`
    does ((h - z_low) / z_top clipped to [0, 1]). Returns False, writing nothing, when a height
    leaves the model's elevation range by more than 1 µm; True, writing nothing, without
    heights (`no_sync`)."""
    xpos, wheel_body, heights, hmeta, data = sync.xpos, sync.wheel_body, sync.heights, sync.hmeta, sync.data
    if heights.size == 0:
        return True
    z_low, z_top = sync.z_low, sync.z_top
    x0, y0, dx, dy = hmeta[0], hmeta[1], hmeta[2], hmeta[3]
    ny, nx = heights.shape
    xmin, xmax, ymin, ymax = math.inf, -math.inf, math.inf, -math.inf
    for b in wheel_body:
        xmin, xmax = min(xmin, xpos[b, 0]), max(xmax, xpos[b, 0])
        ymin, ymax = min(ymin, xpos[b, 1]), max(ymax, xpos[b, 1])
    i0 = int(min(max(np.floor((xmin - margin - x0) / dx), 0.0), nx))
    i1 = int(min(max(np.ceil((xmax + margin - x0) / dx) + 1.0, 0.0), nx))
    j0 = int(min(max(np.floor((ymin - margin - y0) / dy), 0.0), ny))
    j1 = int(min(max(np.ceil((ymax + margin - y0) / dy) + 1.0, 0.0), ny))
    tol = 1e-6 / z_top
    for j in range(j0, j1):
        for i in range(i0, i1):
            u = (heights[j, i] - z_low) / z_top
            if u < -tol or u > 1.0 + tol:
                return False
    for j in range(j0, j1):
        for i in range(i0, i1):
            data[j, i] = min(max((heights[j, i] - z_low) / z_top, 0.0), 1.0)
    return True
