"""The single-wheel rig's compiled loop: the plants' own wheel-on-ground kernel
(`agro_mj.physics.wheel_ground.wheels_on_ground`) driven with imposed kinematics, step by step."""

from __future__ import annotations

import math

from numba import njit

from agro_mj.physics.contact import D_RE, D_SINKAGE, D_THRUST
from agro_mj.physics.wheel_ground import W_AXIS, W_CENTRE, W_FORCE, W_RATE, W_TORQUE, W_VEL, wheels_on_ground

# one row of the rig's trace per step: load, force along the travel, side force (the wheel's
# left), driving torque about the axle, thrust, sinkage, slip radius, spin, travel speed,
# penetration of the rim
(H_LOAD, H_DRAWBAR, H_SIDE, H_TORQUE, H_THRUST, H_SINKAGE, H_RADIUS, H_OMEGA, H_SPEED, H_DELTA) = range(10)
N_TRACE = 10


@njit(cache=True)
def rig_steps(ground, tyres, contact, rows, spin, dt, n, speed, tan_alpha, slip, load, gain, delta, hold, trace):
    """n steps of one wheel (the first row of ``rows``) on level ground at the origin: the rim
    ``delta`` [m] into the ground, its spin axis the world's y, its travel at ``tan_alpha`` to
    its heading (the slip angle, lateral velocity positive to its left); Wong's slip
    i = 1 − V_x/(ω r_s) = ``slip`` imposed on the travel's component along the heading V_x at the
    slip radius r_s the contact reports (D_RE): below i = 1 the axle travels at ``speed`` [m/s]
    and the wheel spins at V_x/((1 − i) r_s), from i = 1 on the tread runs at ``speed`` and the
    axle at (1 − i) times it. Unless ``hold`` (sinkage imposed), the
    rim's depth follows the load, delta += ``gain`` (``load`` − F_z) dt each step.
    Writes ``trace`` (n, N_TRACE); returns the final delta."""
    r0 = tyres.radius
    diag = contact.diag
    row = rows[0]
    cos_a = 1.0 / math.sqrt(1.0 + tan_alpha * tan_alpha)
    for k in range(n):
        r_s = diag[0, D_RE] if diag[0, D_RE] > 0.0 else r0
        if slip < 1.0:
            v = speed
            omega = speed * cos_a / ((1.0 - slip) * r_s)
        else:
            omega = speed / r_s
            v = (1.0 - slip) * speed / cos_a
        vx, vy = v * cos_a, v * cos_a * tan_alpha
        for i in range(3):
            row[W_AXIS + i] = 0.0
            row[W_RATE + i] = 0.0
        row[W_CENTRE], row[W_CENTRE + 1], row[W_CENTRE + 2] = 0.0, 0.0, r0 - delta
        row[W_VEL], row[W_VEL + 1], row[W_VEL + 2] = vx, vy, 0.0
        row[W_AXIS + 1] = 1.0
        row[W_RATE + 1] = omega
        spin[0] = omega
        wheels_on_ground(ground, tyres, contact, rows, spin, dt, True)
        fx, fy, fz = row[W_FORCE], row[W_FORCE + 1], row[W_FORCE + 2]
        h = trace[k]
        h[H_LOAD] = fz
        h[H_DRAWBAR] = (fx * vx + fy * vy) / v if v != 0.0 else fx
        h[H_SIDE] = fy
        h[H_TORQUE] = -row[W_TORQUE + 1]
        h[H_THRUST] = diag[0, D_THRUST]
        h[H_SINKAGE] = diag[0, D_SINKAGE]
        h[H_RADIUS] = r_s
        h[H_OMEGA] = omega
        h[H_SPEED] = v
        h[H_DELTA] = delta
        if not hold:
            delta = min(max(delta + gain * (load - fz) * dt, 0.0), r0)
    return delta
