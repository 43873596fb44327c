"""The travel forward along a robot's heading between rows (``stuck`` and
``traction_limited`` in `agro_mj.run.events`, the vectorised environment's row log in
`agro_mj.gym.episode_events`): one scalar function, `forward_step`, compiled, and its array
form `forward_travel`."""

from __future__ import annotations

import math

import numpy as np
from numba import njit, vectorize


def forward_travel(x, y, yaw) -> np.ndarray:
    """The travel [m] forward along the heading from each row to the next, along the last axis
    (`forward_step` of each pair of rows)."""
    with np.errstate(invalid="ignore"):  # the test of a non-finite travel, not an error
        return _forward_steps(x[..., :-1], y[..., :-1], yaw[..., :-1], x[..., 1:], y[..., 1:])


@njit(cache=True)
def forward_step(x0, y0, yaw0, x1, y1) -> float:
    """The travel [m] forward along the heading ``yaw0`` [rad] from (x0, y0) to (x1, y1) [m]
    (a robot dragged backward makes no progress); not finite: as ``np.nan_to_num`` (NaN 0, an
    infinity the largest float of its sign)."""
    forward = (x1 - x0) * math.cos(yaw0) + (y1 - y0) * math.sin(yaw0)
    if math.isnan(forward):
        return 0.0
    return forward if math.isfinite(forward) else math.copysign(_LARGEST, forward)


_LARGEST = float(np.finfo(np.float64).max)


@vectorize(["float64(float64, float64, float64, float64, float64)"], cache=True)
def _forward_steps(x0, y0, yaw0, x1, y1):
    return forward_step(x0, y0, yaw0, x1, y1)
