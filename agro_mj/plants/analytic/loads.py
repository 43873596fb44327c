"""External loads on the analytic plant's sprung body besides the wheels: aerodynamics
(`agro_mj.physics.aero`), the drawbar load at the hitch (`agro_mj.physics.hitch`) and, with the
``chassis_contact`` effect, the belly on the ground."""

from __future__ import annotations

import math

from numba import njit

from agro_mj.physics.aero import aero_body
from agro_mj.physics.hitch import add_hitch_body_wrench
from agro_mj.physics.rotations import add_force_at, mat3_vec, mat3t_vec
from agro_mj.plants.layout import A_CB_C, A_CB_K, A_CB_MU, A_CB_POS, A_CB_SIZE, A_F_CHASSIS, A_G, X_P, X_V, X_W
from agro_mj.terrain.heightfield import hf_height_normal

CB_NX, CB_NY = 5, 3  # sample grid on the collision box's bottom face
CB_V_SLIP = 0.05  # speed below which the chassis' Coulomb friction is regularised [m/s]


@njit(cache=True)
def aero_wrench(X, R, aero, wind, out):
    """Eqs. 33-35 at the sprung CoM (body axes) with the relative wind, by `agro_mj.physics.aero`."""
    ux, uy, uz = X[X_V] - wind[0], X[X_V + 1] - wind[1], X[X_V + 2] - wind[2]
    bx, by, bz = mat3t_vec(R, 0, ux, uy, uz)
    aero_body(aero, bx, by, bz, out)


@njit(cache=True)
def chassis_contact(AP, X, R, H, hmeta, out):
    """``chassis_contact`` effect: penalty contact of the MJCF's chassis collision box with the
    ground (the multibody plant's belly contact), sampled at a CB_NX x CB_NY grid on its bottom
    face: normal force k pen + c pen_rate (never pulling), regularised Coulomb friction.
    Adds the body-frame force and moment about the sprung CoM to out[0:6]."""
    g0, g1, g2 = AP[A_G], AP[A_G + 1], AP[A_G + 2]
    w0, w1, w2 = X[X_W], X[X_W + 1], X[X_W + 2]
    vb0, vb1, vb2 = mat3t_vec(R, 0, X[X_V], X[X_V + 1], X[X_V + 2])
    k, c, mu = AP[A_CB_K], AP[A_CB_C], AP[A_CB_MU]
    for i in range(CB_NX):
        for j in range(CB_NY):
            r0 = AP[A_CB_POS] + AP[A_CB_SIZE] * (2.0 * i / (CB_NX - 1) - 1.0) - g0
            r1 = AP[A_CB_POS + 1] + AP[A_CB_SIZE + 1] * (2.0 * j / (CB_NY - 1) - 1.0) - g1
            r2 = AP[A_CB_POS + 2] - AP[A_CB_SIZE + 2] - g2
            p0, p1, p2 = mat3_vec(R, 0, r0, r1, r2)
            px, py, pz = X[X_P] + p0, X[X_P + 1] + p1, X[X_P + 2] + p2
            h, nx, ny, nz = hf_height_normal(H, hmeta, px, py)
            pen = nz * (h - pz)
            if not (pen > 0.0):
                continue
            u0 = vb0 + w1 * r2 - w2 * r1
            u1 = vb1 + w2 * r0 - w0 * r2
            u2 = vb2 + w0 * r1 - w1 * r0
            v0, v1, v2 = mat3_vec(R, 0, u0, u1, u2)
            vn = v0 * nx + v1 * ny + v2 * nz
            fn = max(k * pen - c * vn, 0.0)
            t0, t1, t2 = v0 - vn * nx, v1 - vn * ny, v2 - vn * nz
            vt = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
            ft = mu * fn / max(vt, CB_V_SLIP)
            F0, F1, F2 = fn * nx - ft * t0, fn * ny - ft * t1, fn * nz - ft * t2
            b0, b1, b2 = mat3t_vec(R, 0, F0, F1, F2)
            add_force_at(out, r0, r1, r2, b0, b1, b2)


@njit(cache=True)
def body_loads(AP, X, R, ground, environment, out):
    """The sprung body's external wrench besides the wheels (body axes, about its CoM) into
    out[0:6]: aerodynamics, the drawbar load, plus the chassis contact with the
    ``chassis_contact`` effect."""
    aero_wrench(X, R, environment.aero, environment.wind, out)
    add_hitch_body_wrench(environment.hitch, R, AP[A_G], AP[A_G + 1], AP[A_G + 2], out)
    if AP[A_F_CHASSIS] > 0.5:
        chassis_contact(AP, X, R, ground.heights, ground.meta, out)
