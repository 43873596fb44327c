"""What the analytic plant reports: its observation row, the MJCF pose and velocity of its
state (to render and save it on the multibody plant's model), its mechanical energy."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from agro_mj.physics.drivetrain import CS_DELTA
from agro_mj.physics.rotations import mat3_vec, mat3t_vec, quat_to_mat, quat_to_rpy
from agro_mj.plants.analytic.dynamics import rot_z_sym
from agro_mj.plants.wheel_rows import wheel_columns
from agro_mj.plants.layout import (A_CAM0, A_CAMS, A_CAMT, A_CU, A_F_CAMBER, A_F_GYRO, A_F_SERVO, AUX_DDFL, AUX_DDFR,
                                   A_F_UINERTIA, A_G, A_GRAV, A_HST, A_IS, A_IW, A_JF, A_JS, A_KB, A_SIDE,
                                   A_KS, A_MS, A_MU, A_SMAX, A_SMIN, A_SREF, AUX_A, AUX_DFL, AUX_DFR, O_ACC,
                                   O_DELTA_FL, O_DELTA_FR, O_POS, O_RATE, O_RPY, O_STEER, O_VEL, X_DELD, X_OM, X_P,
                                   X_PHI, X_Q, X_S, X_SD, X_V, X_W)


@njit(cache=True)
def observe_row(AP, X, aux, cs, diag, motor, brakes, row):
    """The plant's signals in `agro_mj.plants.layout.PLANT_COLUMNS` order."""
    R = np.empty(9)
    quat_to_mat(X[X_Q:X_Q + 4], R)
    roll, pitch, yaw = quat_to_rpy(X[X_Q], X[X_Q + 1], X[X_Q + 2], X[X_Q + 3])
    row[O_RPY], row[O_RPY + 1], row[O_RPY + 2] = roll, pitch, yaw
    row[O_VEL], row[O_VEL + 1], row[O_VEL + 2] = mat3t_vec(R, 0, X[X_V], X[X_V + 1], X[X_V + 2])
    for i in range(3):
        row[O_POS + i] = X[X_P + i]
        row[O_RATE + i] = X[X_W + i]
        row[O_ACC + i] = aux[AUX_A + i]
    row[O_STEER] = cs[CS_DELTA]
    row[O_DELTA_FL] = aux[AUX_DFL]
    row[O_DELTA_FR] = aux[AUX_DFR]
    wheel_columns(row, diag, X[X_OM:X_OM + 4], X[X_S:X_S + 4], motor, brakes)


@njit(cache=True)
def camber_hinge(AP, k, s, sd, delta, ddelta):
    """(angle [rad], rate [rad/s]) of wheel k's MJCF camber hinge: Eq. 23's ISO-W inclination
    (`agro_mj.vehicle.camber`), 0 with the plant's camber off."""
    if AP[A_F_CAMBER] < 0.5:
        return 0.0, 0.0
    side = AP[A_SIDE + k]
    d = abs(delta)
    dd = ddelta if delta >= 0.0 else -ddelta
    angle = -side * (AP[A_CAM0 + k] + AP[A_CAMT + k] * (s + AP[A_HST + k] * d) + AP[A_CAMS + k] * d)
    return angle, -side * (AP[A_CAMT + k] * (sd + AP[A_HST + k] * dd) + AP[A_CAMS + k] * dd)


@njit(cache=True)
def mjcf_qpos(AP, X, aux, qadr_susp, qadr_steer, qadr_wheel, qadr_camber, out):
    """The MJCF qpos of the same pose: free joint of the chassis origin (= P - R g), slides,
    front steering hinges (the road-wheel angles), camber hinges (where the MJCF has them,
    ``qadr_camber`` >= 0), wheel spin angles."""
    R = np.empty(9)
    quat_to_mat(X[X_Q:X_Q + 4], R)
    c0, c1, c2 = mat3_vec(R, 0, AP[A_G], AP[A_G + 1], AP[A_G + 2])
    out[0], out[1], out[2] = X[X_P] - c0, X[X_P + 1] - c1, X[X_P + 2] - c2
    for i in range(4):
        out[3 + i] = X[X_Q + i]
    for k in range(4):
        out[qadr_susp[k]] = X[X_S + k]
        out[qadr_wheel[k]] = X[X_PHI + k]
    out[qadr_steer[0]] = aux[AUX_DFL]
    out[qadr_steer[1]] = aux[AUX_DFR]
    for k in range(4):
        if qadr_camber[k] >= 0:
            delta = aux[AUX_DFL] if k == 0 else aux[AUX_DFR] if k == 1 else 0.0
            out[qadr_camber[k]] = camber_hinge(AP, k, X[X_S + k], 0.0, delta, 0.0)[0]


@njit(cache=True)
def mjcf_qvel(AP, X, aux, dadr_susp, dadr_steer, dadr_wheel, dadr_camber, out):
    """The MJCF qvel of the same motion: the free joint's world velocity of the chassis origin
    (V - R (W x g)) and body rates W, slide rates, front steering rates, camber hinge rates,
    wheel spin rates."""
    R = np.empty(9)
    quat_to_mat(X[X_Q:X_Q + 4], R)
    w0, w1, w2 = X[X_W], X[X_W + 1], X[X_W + 2]
    g0, g1, g2 = AP[A_G], AP[A_G + 1], AP[A_G + 2]
    c0, c1, c2 = mat3_vec(R, 0, w1 * g2 - w2 * g1, w2 * g0 - w0 * g2, w0 * g1 - w1 * g0)
    out[0], out[1], out[2] = X[X_V] - c0, X[X_V + 1] - c1, X[X_V + 2] - c2
    out[3], out[4], out[5] = w0, w1, w2
    for k in range(4):
        out[dadr_susp[k]] = X[X_SD + k]
        out[dadr_wheel[k]] = X[X_OM + k]
    servo = AP[A_F_SERVO] > 0.5
    out[dadr_steer[0]] = X[X_DELD] if servo else aux[AUX_DDFL]
    out[dadr_steer[1]] = X[X_DELD + 1] if servo else aux[AUX_DDFR]
    for k in range(4):
        if dadr_camber[k] >= 0:
            delta = aux[AUX_DFL] if k == 0 else aux[AUX_DFR] if k == 1 else 0.0
            ddelta = out[dadr_steer[k]] if k < 2 else 0.0
            out[dadr_camber[k]] = camber_hinge(AP, k, X[X_S + k], X[X_SD + k], delta, ddelta)[1]


@njit(cache=True)
def energy_of(AP, X, aux):
    """Kinetic + gravitational + spring (and bump-stop) energy [J] of the model."""
    R = np.empty(9)
    quat_to_mat(X[X_Q:X_Q + 4], R)
    w0, w1, w2 = X[X_W], X[X_W + 1], X[X_W + 2]
    i0, i1, i2 = mat3_vec(AP, A_IS, w0, w1, w2)
    v2 = X[X_V] ** 2 + X[X_V + 1] ** 2 + X[X_V + 2] ** 2
    ke = 0.5 * AP[A_MS] * v2 + 0.5 * (w0 * i0 + w1 * i1 + w2 * i2)
    gx, gy, gz = AP[A_GRAV], AP[A_GRAV + 1], AP[A_GRAV + 2]
    pe = -AP[A_MS] * (gx * X[X_P] + gy * X[X_P + 1] + gz * X[X_P + 2])
    vb0, vb1, vb2 = mat3t_vec(R, 0, X[X_V], X[X_V + 1], X[X_V + 2])
    g0, g1, g2 = AP[A_G], AP[A_G + 1], AP[A_G + 2]
    Jk = np.empty(9)
    for k in range(4):
        m = AP[A_MU + k]
        s = X[X_S + k]
        p0 = AP[A_CU + 3 * k] - g0
        p1 = AP[A_CU + 3 * k + 1] - g1
        p2 = AP[A_CU + 3 * k + 2] + s - g2
        u0 = vb0 + w1 * p2 - w2 * p1
        u1 = vb1 + w2 * p0 - w0 * p2
        u2 = vb2 + w0 * p1 - w1 * p0 + X[X_SD + k]
        ke += 0.5 * m * (u0 * u0 + u1 * u1 + u2 * u2)
        c0, c1, c2 = mat3_vec(R, 0, p0, p1, p2)
        pe -= m * (gx * (X[X_P] + c0) + gy * (X[X_P + 1] + c1) + gz * (X[X_P + 2] + c2))
        delta = aux[AUX_DFL] if k == 0 else aux[AUX_DFR] if k == 1 else 0.0
        comp = s + AP[A_HST + k] * abs(delta)
        pe += 0.5 * AP[A_KS + k] * (comp - AP[A_SREF + k]) ** 2
        if s > AP[A_SMAX + k]:
            pe += 0.5 * AP[A_KB] * (s - AP[A_SMAX + k]) ** 2
        elif s < AP[A_SMIN + k]:
            pe += 0.5 * AP[A_KB] * (s - AP[A_SMIN + k]) ** 2
        om = X[X_OM + k]
        if AP[A_F_GYRO] > 0.5:
            a0, a1 = -math.sin(delta), math.cos(delta)
            om = om + w0 * a0 + w1 * a1
        ke += 0.5 * AP[A_IW + k] * om * om
        if AP[A_F_UINERTIA] > 0.5:
            for i in range(9):
                Jk[i] = AP[A_JF + 9 * k + i]
            Jt = np.empty(9)
            rot_z_sym(AP, A_JS + 9 * k, delta, Jt)
            for i in range(9):
                Jk[i] += Jt[i]
            j0, j1, j2 = mat3_vec(Jk, 0, w0, w1, w2)
            ke += 0.5 * (w0 * j0 + w1 * j1 + w2 * j2)
    return ke + pe
