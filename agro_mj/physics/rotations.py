"""Attitude conventions shared by both plants: unit quaternions (w, x, y, z), body -> world,
ZYX Tait-Bryan angles (roll about x, pitch about y, yaw about z; ISO 8855), row-major 3x3
rotation matrices stored as 9 floats.

The compiled helpers are scalar and allocation-free (they run inside the plants' loops).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def quat_to_mat(q, R):
    """Rotation matrix (row-major 9, into ``R``) of the unit quaternion q = (w, x, y, z)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    n = w * w + x * x + y * y + z * z
    s = 2.0 / n if n > 0.0 else 0.0
    R[0] = 1.0 - s * (y * y + z * z)
    R[1] = s * (x * y - w * z)
    R[2] = s * (x * z + w * y)
    R[3] = s * (x * y + w * z)
    R[4] = 1.0 - s * (x * x + z * z)
    R[5] = s * (y * z - w * x)
    R[6] = s * (x * z - w * y)
    R[7] = s * (y * z + w * x)
    R[8] = 1.0 - s * (x * x + y * y)


@njit(cache=True)
def quats_to_mats(quats, out):
    """Rotation matrices (n, 3, 3) into ``out`` of quaternions (n, 4), each by `quat_to_mat`."""
    R = np.empty(9)
    for i in range(quats.shape[0]):
        quat_to_mat(quats[i], R)
        for j in range(9):
            out[i, j // 3, j % 3] = R[j]


@njit(cache=True)
def quat_to_rpy(w, x, y, z):
    """(roll, pitch, yaw) [rad] of the unit quaternion (w, x, y, z)."""
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


def rpy_to_quat(roll: float, pitch: float, yaw: float) -> tuple[float, float, float, float]:
    """(w, x, y, z) of the attitude with these roll, pitch, yaw [rad] (inverse of `quat_to_rpy`)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy)


@njit(cache=True)
def quat_rate(q, w, out):
    """dq/dt = 1/2 q (x) (0, w) for the body rate w [rad/s], into ``out``."""
    out[0] = 0.5 * (-q[1] * w[0] - q[2] * w[1] - q[3] * w[2])
    out[1] = 0.5 * (q[0] * w[0] + q[2] * w[2] - q[3] * w[1])
    out[2] = 0.5 * (q[0] * w[1] + q[3] * w[0] - q[1] * w[2])
    out[3] = 0.5 * (q[0] * w[2] + q[1] * w[1] - q[2] * w[0])


@njit(cache=True)
def mat3_vec(M, off, x0, x1, x2):
    """M x for the row-major 3x3 M[off:off+9]."""
    return (M[off] * x0 + M[off + 1] * x1 + M[off + 2] * x2,
            M[off + 3] * x0 + M[off + 4] * x1 + M[off + 5] * x2,
            M[off + 6] * x0 + M[off + 7] * x1 + M[off + 8] * x2)


@njit(cache=True)
def mat3t_vec(M, off, x0, x1, x2):
    """M^T x for the row-major 3x3 M[off:off+9] (world -> body when M is a rotation)."""
    return (M[off] * x0 + M[off + 3] * x1 + M[off + 6] * x2,
            M[off + 1] * x0 + M[off + 4] * x1 + M[off + 7] * x2,
            M[off + 2] * x0 + M[off + 5] * x1 + M[off + 8] * x2)


@njit(cache=True)
def add_force_at(out, r0, r1, r2, f0, f1, f2):
    """Add the force f and its moment r x f about the reference point (``r``: the point the
    force acts at, from the reference point) to the wrench ``out[0:6]`` (force, moment)."""
    out[0] += f0
    out[1] += f1
    out[2] += f2
    out[3] += r1 * f2 - r2 * f1
    out[4] += r2 * f0 - r0 * f2
    out[5] += r0 * f1 - r1 * f0
