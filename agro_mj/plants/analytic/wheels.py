"""The analytic plant's wheels: road-wheel angles, wheel kinematics from the body state, and
the wheels' wrenches by the one wheel-on-ground kernel (`agro_mj.physics.wheel_ground`)."""

from __future__ import annotations

import math

from numba import njit

from agro_mj.physics.contact import ST_DELTA
from agro_mj.physics.drivetrain import CP_BF, CP_L, CS_DELTA, ackermann
from agro_mj.physics.rotations import mat3_vec, mat3t_vec
from agro_mj.physics.wheel_ground import wheels_on_ground
from agro_mj.plants.layout import (A_CAM0, A_CAMS, A_CAMT, A_CW, A_F_CAMBER, A_F_SERVO, A_G, A_HST, A_SIDE, W_AXIS,
                                   W_AXIS_B, W_CENTRE, W_FB, W_FORCE, W_RATE, W_TB, W_TORQUE, W_VEL, X_DEL, X_OM, X_P,
                                   X_S, X_SD, X_V, X_W)


@njit(cache=True)
def road_wheel_angles(AP, X, cs, cp):
    """(delta_fl, delta_fr) [rad]: the servo states with ``steer_servo``, else Ackermann of the
    actuated delta_s (kinematic steering)."""
    if AP[A_F_SERVO] > 0.5:
        return X[X_DEL], X[X_DEL + 1]
    return ackermann(cs[CS_DELTA], cp[CP_L], cp[CP_BF])


@njit(cache=True)
def wheel_kinematics(AP, X, R, dfl, dfr, ddfl, ddfr, work, spin):
    """Per wheel: world centre, world centre velocity, spin axis (body and world, with Eq. 23's
    camber when enabled) and the wheel carrier's angular velocity (world: body rates, steering
    rate about the body z axis, Eq. 23's camber rate about the steered heading) into ``work``
    rows, and the absolute spin rate about the axis into ``spin`` (the rate the contact sees:
    relative spin + body rate + steer rate components)."""
    g0, g1, g2 = AP[A_G], AP[A_G + 1], AP[A_G + 2]
    vb0, vb1, vb2 = mat3t_vec(R, 0, X[X_V], X[X_V + 1], X[X_V + 2])
    w0, w1, w2 = X[X_W], X[X_W + 1], X[X_W + 2]
    for k in range(4):
        s = X[X_S + k]
        r0 = AP[A_CW + 3 * k] - g0
        r1 = AP[A_CW + 3 * k + 1] - g1
        r2 = AP[A_CW + 3 * k + 2] + s - g2
        c0, c1, c2 = mat3_vec(R, 0, r0, r1, r2)
        work[k, W_CENTRE] = X[X_P] + c0
        work[k, W_CENTRE + 1] = X[X_P + 1] + c1
        work[k, W_CENTRE + 2] = X[X_P + 2] + c2
        u0 = vb0 + w1 * r2 - w2 * r1
        u1 = vb1 + w2 * r0 - w0 * r2
        u2 = vb2 + w0 * r1 - w1 * r0 + X[X_SD + k]
        work[k, W_VEL], work[k, W_VEL + 1], work[k, W_VEL + 2] = mat3_vec(R, 0, u0, u1, u2)
        delta = dfl if k == 0 else dfr if k == 1 else 0.0
        ddelta = ddfl if k == 0 else ddfr if k == 1 else 0.0
        sd, cd = math.sin(delta), math.cos(delta)
        a0, a1, a2 = -sd, cd, 0.0
        gam_rate = 0.0
        if AP[A_F_CAMBER] > 0.5:
            ad = abs(delta)
            # Eq. 23 gives the vehicle camber (top outward > 0); ISO-W inclination of the wheel
            # is minus it on the left, plus it on the right.
            camber = AP[A_CAM0 + k] + AP[A_CAMT + k] * (s + AP[A_HST + k] * ad) + AP[A_CAMS + k] * ad
            gam = -AP[A_SIDE + k] * camber
            cg, sg = math.cos(gam), math.sin(gam)
            a0, a1, a2 = cg * a0, cg * a1, sg
            add = ddelta if delta >= 0.0 else -ddelta
            gam_rate = -AP[A_SIDE + k] * (AP[A_CAMT + k] * (X[X_SD + k] + AP[A_HST + k] * add) + AP[A_CAMS + k] * add)
        work[k, W_AXIS_B], work[k, W_AXIS_B + 1], work[k, W_AXIS_B + 2] = a0, a1, a2
        work[k, W_AXIS], work[k, W_AXIS + 1], work[k, W_AXIS + 2] = mat3_vec(R, 0, a0, a1, a2)
        # the carrier's rates: the camber turns the axis about the steered heading (cos, sin, 0)
        work[k, W_RATE], work[k, W_RATE + 1], work[k, W_RATE + 2] = mat3_vec(
            R, 0, w0 + gam_rate * cd, w1 + gam_rate * sd, w2 + ddelta)
        spin[k] = X[X_OM + k] + w0 * a0 + w1 * a1 + w2 * a2 + ddelta * a2


@njit(cache=True)
def wheel_wrenches(R, ground, tyres, contact, work, spin, dt, commit, penetration_damping):
    """Every wheel's tyre-soil wrench at the kinematics in ``work`` by
    `agro_mj.physics.wheel_ground.wheels_on_ground` (as the multibody plant), then the force
    and its moment about the wheel centre in body axes into ``work`` (``W_FB``, ``W_TB``).
    ``commit``: a step the plant keeps (bogged flags, ruts); with ``penetration_damping``
    False the tyre's penetration-rate damping is off (ODE right-hand sides).
    Returns (bad wheel or -1, bogged-wheel mask) as the kernel."""
    if not penetration_damping:
        cstate = contact.state
        for k in range(4):
            cstate[k, ST_DELTA] = 0.0
    bad, bogged = wheels_on_ground(ground, tyres, contact, work, spin, dt, commit)
    if bad < 0:
        for k in range(4):
            work[k, W_FB], work[k, W_FB + 1], work[k, W_FB + 2] = mat3t_vec(
                R, 0, work[k, W_FORCE], work[k, W_FORCE + 1], work[k, W_FORCE + 2])
            work[k, W_TB], work[k, W_TB + 1], work[k, W_TB + 2] = mat3t_vec(
                R, 0, work[k, W_TORQUE], work[k, W_TORQUE + 1], work[k, W_TORQUE + 2])
    return bad, bogged
