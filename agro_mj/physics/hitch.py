"""A horizontal load at the robot's hitch (the ``drawbar`` scenario), the same in both plants:
its pull over the plant's time and its wrench on the chassis.

The pull P acts at the hitch point (chassis frame), horizontally, backward along the robot's
heading (the chassis x axis projected on the horizontal plane). P is 0 before ``start``, then
rises linearly to ``pull`` over ``ramp`` seconds (``ramp`` = 0: a step). The plants count their
physics steps in the bundle's clock (a run's pass starts it at 0); the ODE integrators of the
analytic plant hold P over a control period.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from agro_mj.physics.rotations import add_force_at, mat3t_vec

# the packed hitch: final pull [N], its start [s] and ramp [s], the hitch point in the chassis
# frame [m], the plant's clock [s]
HITCH_PULL, HITCH_START, HITCH_RAMP, HITCH_X, HITCH_Y, HITCH_Z, HITCH_CLOCK = range(7)
N_HITCH = 7


def pack_hitch(pull: float = 0.0, start: float = 0.0, ramp: float = 0.0, point=(0.0, 0.0, 0.0)) -> np.ndarray:
    """The packed hitch (``HITCH_*``): ``pull`` [N] reached ``ramp`` [s] after ``start`` [s] at
    ``point`` (chassis frame) [m]; zeros: no load."""
    h = np.zeros(N_HITCH)
    h[HITCH_PULL], h[HITCH_START], h[HITCH_RAMP] = pull, start, ramp
    h[HITCH_X], h[HITCH_Y], h[HITCH_Z] = point
    return h


@njit(cache=True)
def hitch_pull(h, t):
    """The pull [N] at time t [s] (module docstring)."""
    if t < h[HITCH_START] or h[HITCH_PULL] == 0.0:
        return 0.0
    if h[HITCH_RAMP] <= 0.0:
        return h[HITCH_PULL]
    return h[HITCH_PULL] * min((t - h[HITCH_START]) / h[HITCH_RAMP], 1.0)


def pull_history(h: np.ndarray, t) -> np.ndarray:
    """`hitch_pull` at the times ``t`` [s] (NumPy, for the run's report)."""
    return np.array([hitch_pull(h, float(x)) for x in np.atleast_1d(t)])


@njit(cache=True)
def hitch_force(h, R):
    """(fx, fy, fz) [N]: the load at the plant's clock as a world-frame force; ``R`` the chassis
    rotation (row-major 9, body -> world). None when the heading is vertical."""
    p = hitch_pull(h, h[HITCH_CLOCK])
    hx, hy = R[0], R[3]  # the chassis x axis in the world, its horizontal part
    n = math.sqrt(hx * hx + hy * hy)
    scale = -p / n if n > 1e-9 else 0.0
    return scale * hx, scale * hy, 0.0


@njit(cache=True)
def add_hitch_wrench(h, R, origin, com, xfrc):
    """Add the load (`hitch_force`) and its moment about the centre of mass ``com`` [m, world] to
    ``xfrc`` (force, torque; world frame), the hitch point at ``origin`` + R·point (``origin``
    the chassis frame's world position, ``R`` its rotation, row-major 9): the multibody plant's."""
    fx, fy, fz = hitch_force(h, R)
    if fx == 0.0 and fy == 0.0:
        return
    a0 = origin[0] + R[0] * h[HITCH_X] + R[1] * h[HITCH_Y] + R[2] * h[HITCH_Z] - com[0]
    a1 = origin[1] + R[3] * h[HITCH_X] + R[4] * h[HITCH_Y] + R[5] * h[HITCH_Z] - com[1]
    a2 = origin[2] + R[6] * h[HITCH_X] + R[7] * h[HITCH_Y] + R[8] * h[HITCH_Z] - com[2]
    add_force_at(xfrc, a0, a1, a2, fx, fy, fz)


@njit(cache=True)
def add_hitch_body_wrench(h, R, g0, g1, g2, out):
    """Add the load (`hitch_force`) in body axes and its moment about the centre of mass at
    (g0, g1, g2) [m, chassis frame] to ``out[0:6]`` (force, moment; body axes): the analytic
    plant's."""
    fx, fy, fz = hitch_force(h, R)
    if fx == 0.0 and fy == 0.0:
        return
    b0, b1, b2 = mat3t_vec(R, 0, fx, fy, fz)
    add_force_at(out, h[HITCH_X] - g0, h[HITCH_Y] - g1, h[HITCH_Z] - g2, b0, b1, b2)
