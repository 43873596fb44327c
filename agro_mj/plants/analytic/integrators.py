"""The analytic plant's integrators: the fixed-step loop and the ODE form for SciPy.

``"fixed"``: `advance_fixed`, n physics steps in one compiled call (semi-implicit Euler; the
sprung body's rotation by the kick-drift step of `agro_mj.plants.analytic.rigid_body`).
``"rk45"`` / ``"lsoda"``: `ode_rhs` is solve_ivp's right-hand side over one control period,
`commit_contacts` advances the tyre and soil states once at its end, `actuator_trajectory`
gives the steering actuator's values at the period's physics instants.

Bundles (built once by the plant): ``dynamics`` = `DynamicsScratch` (`new_dynamics`);
``ground``, ``tyres``, ``contact`` as `agro_mj.physics.wheel_ground` (`Ground`, `Tyres`,
`ContactState`); ``actuators``, ``environment`` as `agro_mj.plants.chassis_bundles`;
``tap`` = `agro_mj.plants.sensor_tap.TapArrays`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from agro_mj.physics.drivetrain import (BRAKE_DAMPING, CP_BF, CP_L, CP_TBRAKE, CS_DELTA, CS_INT0, ackermann,
                                        ackermann_rates, speed_targets, steering_actuator, wheel_torques)
from agro_mj.physics.hitch import HITCH_CLOCK
from agro_mj.physics.rotations import mat3_vec, mat3t_vec, quat_rate, quat_to_mat
from agro_mj.physics.wheel_ground import borrowed_ground
from agro_mj.plants.analytic.dynamics import accelerations, servo_torques
from agro_mj.plants.analytic.loads import body_loads
from agro_mj.plants.analytic.rigid_body import N_SCRATCH, rotation_step
from agro_mj.plants.analytic.wheels import road_wheel_angles, wheel_kinematics, wheel_wrenches
from agro_mj.plants.wheel_rows import wheels_done
from agro_mj.plants.sensor_tap import CTL_COUNT, TAP_ACCEL, TAP_ALPHA, TAP_GRAVITY, TAP_OMEGA, tap_due
from agro_mj.plants.layout import (A_F_SERVO, A_GRAV, A_IS, A_ISINV, A_IW, A_SJ, A_SKV, AUX_A, AUX_DDFL, AUX_DDFR,
                                   AUX_DFL, AUX_DFR, BAD_STATE, BAD_WHEEL, CMD_MODE, CMD_SPEED, CMD_STEER, N_X, N_Y, OK,
                                   PS_BOGGED, PS_CODE, PS_STEP, PS_WHEEL, X_DEL, X_DELD, X_OM, X_P, X_PHI, X_Q, X_S,
                                   X_SD, X_V, X_W, Y_INT)


class DynamicsScratch(NamedTuple):
    """The equations of motion's working arrays, reused every step."""

    work: np.ndarray
    """(4, N_WORK): the wheel rows ``W_*``, extended by their body-frame columns."""
    spin: np.ndarray
    """(4,): the wheels' spin rates [rad/s] as the contact sees them."""
    mass: np.ndarray
    """(10, 10): the mass-matrix scratch."""
    acc: np.ndarray
    """(10,): the body and travel accelerations."""
    spin_acc: np.ndarray
    """(4,): the wheels' spin accelerations [rad/s^2]."""
    aero: np.ndarray
    """(6,): the aerodynamic (and chassis-contact) wrench on the body."""
    torque: np.ndarray
    """(4,): the wheels' drive and brake torques [N m]."""


def new_dynamics(work: np.ndarray, spin: np.ndarray) -> DynamicsScratch:
    """The scratch of a plant whose wheel rows are ``work`` and spin rates ``spin``."""
    return DynamicsScratch(work, spin, np.zeros((10, 10)), np.zeros(10), np.zeros(4), np.zeros(6), np.zeros(4))


@njit(cache=True)
def _state_finite(X, n):
    for i in range(n):
        if not math.isfinite(X[i]):
            return False
    return True


@njit(cache=True)
def _spin_step(omega, omega_dot, brake, inertia, brake_limit, dt):
    """The spin rate [rad/s] after one step: explicit in every torque but the holding brake's
    damping (`agro_mj.physics.drivetrain.BRAKE_DAMPING`, while the hold is within the brake's
    limit), which is taken implicitly (backward Euler): explicit, a light wheel's brake
    (dt c / I > 2) would overshoot each step and chatter instead of holding."""
    explicit = omega + dt * omega_dot
    if brake == 0.0 or abs(brake) >= brake_limit:
        return explicit
    a = dt * BRAKE_DAMPING / inertia
    return (explicit + a * omega) / (1.0 + a)


@njit(cache=True)
def advance_fixed(n, dt, AP, X, aux, dynamics, ground, tyres, contact, actuators, environment, status, tap):
    """n physics steps of the analytic plant (semi-implicit Euler; rotation by kick-drift).

    Per step, as the multibody plant's loop: wheel kinematics -> terrain -> contact (state
    updated once) -> aerodynamics -> steering actuator and speed loop -> equations of
    motion -> (the sensor tap, `agro_mj.plants.sensor_tap`) -> velocities then positions.
    Returns the number of steps done (fewer on a fault: ``status``)."""
    ground = borrowed_ground(ground)  # robots of a batch share the terrain: counted once, not every step
    work, spin, Mm, acc = dynamics.work, dynamics.spin, dynamics.mass, dynamics.acc
    omd, aero_w, tau = dynamics.spin_acc, dynamics.aero, dynamics.torque
    tap_rows, tap_ctl = tap.rows, tap.ctl
    cp, cs, cmd, motor, brakes = actuators.cp, actuators.cs, actuators.cmd, actuators.motor, actuators.brakes
    R = np.empty(9)
    Rs = np.empty(9)
    scr = np.empty(N_SCRATCH)
    tq = np.empty(3)
    wv = np.empty(3)
    st = np.empty(2)
    angle = X[X_PHI:X_PHI + 4]
    om = X[X_OM:X_OM + 4]
    status[PS_CODE] = OK
    status[PS_BOGGED] = 0
    speed_targets(cp, cs, cmd[CMD_SPEED])
    servo = AP[A_F_SERVO] > 0.5
    nx = N_X if servo else X_DEL
    for step in range(n):
        if not _state_finite(X, nx):
            status[PS_CODE] = BAD_STATE
            status[PS_STEP] = step
            return step
        quat_to_mat(X[X_Q:X_Q + 4], R)
        dfl, dfr = road_wheel_angles(AP, X, cs, cp)
        ddfl, ddfr = (X[X_DELD], X[X_DELD + 1]) if servo else (aux[AUX_DDFL], aux[AUX_DDFR])
        wheel_kinematics(AP, X, R, dfl, dfr, ddfl, ddfr, work, spin)
        if wheels_done(status, step, *wheel_wrenches(R, ground, tyres, contact, work, spin, dt, True, True)):
            return step
        body_loads(AP, X, R, ground, environment, aero_w)
        delta_s = steering_actuator(cp, cs, cmd[CMD_STEER], dt)
        tfl, tfr = ackermann(delta_s, cp[CP_L], cp[CP_BF])
        wheel_torques(cp, cs, om, angle, int(cmd[CMD_MODE]), dt, motor, brakes)
        for k in range(4):
            tau[k] = motor[k] + brakes[k]
        if not accelerations(AP, X, R, work, aero_w, tau, dfl, dfr, ddfl, ddfr, Mm, acc, omd, scr):
            status[PS_CODE] = BAD_STATE
            status[PS_STEP] = step
            return step
        tapped = tap_due(tap_rows, tap_ctl)
        if tapped >= 0:
            row = tap_rows[tapped]
            g0, g1, g2 = mat3t_vec(R, 0, AP[A_GRAV], AP[A_GRAV + 1], AP[A_GRAV + 2])
            row[TAP_GRAVITY], row[TAP_GRAVITY + 1], row[TAP_GRAVITY + 2] = g0, g1, g2
            for i in range(3):
                row[TAP_OMEGA + i] = X[X_W + i]
                row[TAP_ALPHA + i] = acc[3 + i]
                row[TAP_ACCEL + i] = acc[i]
        tap_ctl[CTL_COUNT] += 1
        # semi-implicit Euler: velocities, then positions with the new velocities
        a0, a1, a2 = mat3_vec(R, 0, acc[0], acc[1], acc[2])
        X[X_V] += dt * a0
        X[X_V + 1] += dt * a1
        X[X_V + 2] += dt * a2
        for i in range(3):
            X[X_P + i] += dt * X[X_V + i]
        for k in range(4):
            X[X_SD + k] += dt * acc[6 + k]
            X[X_S + k] += dt * X[X_SD + k]
            X[X_OM + k] = _spin_step(X[X_OM + k], omd[k], brakes[k], AP[A_IW + k], cp[CP_TBRAKE], dt)
            X[X_PHI + k] += dt * X[X_OM + k]
        if servo:
            servo_torques(AP, X, work, tfl, tfr, acc[5], st)
            for j in range(2):
                J = AP[A_SJ + j]
                X[X_DELD + j] += dt * (st[j] - AP[A_SKV] * X[X_DELD + j]) / (J + dt * AP[A_SKV])
                X[X_DEL + j] += dt * X[X_DELD + j]
        else:
            aux[AUX_DDFL] = (tfl - dfl) / dt
            aux[AUX_DDFR] = (tfr - dfr) / dt
        # sprung body rotation: net torque on it, then kick-drift
        w0, w1, w2 = X[X_W], X[X_W + 1], X[X_W + 2]
        i0, i1, i2 = mat3_vec(AP, A_IS, w0, w1, w2)
        j0, j1, j2 = mat3_vec(AP, A_IS, acc[3], acc[4], acc[5])
        tq[0] = j0 + w1 * i2 - w2 * i1
        tq[1] = j1 + w2 * i0 - w0 * i2
        tq[2] = j2 + w0 * i1 - w1 * i0
        wv[0], wv[1], wv[2] = w0, w1, w2
        rotation_step(X[X_Q:X_Q + 4], wv, tq, AP[A_IS:A_IS + 9], AP[A_ISINV:A_ISINV + 9], dt, Rs, scr)
        X[X_W], X[X_W + 1], X[X_W + 2] = wv[0], wv[1], wv[2]
        for i in range(6):
            aux[AUX_A + i] = acc[i]
        aux[AUX_DFL], aux[AUX_DFR] = (X[X_DEL], X[X_DEL + 1]) if servo else (tfl, tfr)
        environment.hitch[HITCH_CLOCK] += dt  # the drawbar load's clock (`agro_mj.physics.hitch`)
    return n


# --------------------------------------------------------------------------- ODE right-hand side


@njit(cache=True)
def ode_rhs(t, y, t0, dt, delta_traj, AP, dynamics, ground, tyres, contact, contact_s, actuators, cs_s, environment,
            status, period):
    """dy/dt of the analytic plant for SciPy's solve_ivp over one control period starting at t0.

    Tyre slip and soil memory states are frozen at their period-start values (``contact``):
    the contact is evaluated on a scratch copy (``contact_s``) with dt = ``period`` (the state it would reach at
    the period's end under the instantaneous slip velocities) and the tyre's penetration-rate
    damping off. The actuated delta_s follows ``delta_traj`` (the steering actuator's values
    at the physics steps of the period, interpolated). The speed loops' PI integrators are
    states (rate = what `wheel_torques` adds per unit dt)."""
    work, spin, Mm, acc = dynamics.work, dynamics.spin, dynamics.mass, dynamics.acc
    omd, aero_w, tau = dynamics.spin_acc, dynamics.aero, dynamics.torque
    cp, cs, cmd, motor, brakes = actuators.cp, actuators.cs, actuators.cmd, actuators.motor, actuators.brakes
    cstate, cstate_s = contact.state, contact_s.state
    dy = np.zeros(N_Y)
    R = np.empty(9)
    scr = np.empty(N_SCRATCH)
    q = np.empty(4)
    nq = math.sqrt(y[X_Q] ** 2 + y[X_Q + 1] ** 2 + y[X_Q + 2] ** 2 + y[X_Q + 3] ** 2)
    for i in range(4):
        q[i] = y[X_Q + i] / nq
    quat_to_mat(q, R)
    u = (t - t0) / dt
    i0 = min(max(int(math.floor(u)), 0), delta_traj.size - 2)
    f = min(max(u - i0, 0.0), 1.0)
    delta_s = delta_traj[i0] + f * (delta_traj[i0 + 1] - delta_traj[i0])
    rate_s = (delta_traj[i0 + 1] - delta_traj[i0]) / dt
    servo = AP[A_F_SERVO] > 0.5
    if servo:
        dfl, dfr = y[X_DEL], y[X_DEL + 1]
        ddfl, ddfr = y[X_DELD], y[X_DELD + 1]
    else:
        dfl, dfr, ddfl, ddfr = ackermann_rates(delta_s, rate_s, cp[CP_L], cp[CP_BF])
    wheel_kinematics(AP, y, R, dfl, dfr, ddfl, ddfr, work, spin)
    for k in range(4):
        for i in range(cstate.shape[1]):
            cstate_s[k, i] = cstate[k, i]
    bad, _ = wheel_wrenches(R, ground, tyres, contact_s, work, spin, period, False, False)
    if bad >= 0:
        status[PS_CODE] = BAD_WHEEL
        status[PS_WHEEL] = bad
        for i in range(N_Y):
            dy[i] = math.nan
        return dy
    body_loads(AP, y, R, ground, environment, aero_w)
    for i in range(cs.size):
        cs_s[i] = cs[i]
    for k in range(4):
        cs_s[CS_INT0 + k] = y[Y_INT + k]
    wheel_torques(cp, cs_s, y[X_OM:X_OM + 4], y[X_PHI:X_PHI + 4], int(cmd[CMD_MODE]), 1.0, motor, brakes)
    for k in range(4):
        tau[k] = motor[k] + brakes[k]
        dy[Y_INT + k] = cs_s[CS_INT0 + k] - y[Y_INT + k]
    if not accelerations(AP, y, R, work, aero_w, tau, dfl, dfr, ddfl, ddfr, Mm, acc, omd, scr):
        for i in range(N_Y):
            dy[i] = math.nan
        return dy
    for i in range(3):
        dy[X_P + i] = y[X_V + i]
    dy[X_V], dy[X_V + 1], dy[X_V + 2] = mat3_vec(R, 0, acc[0], acc[1], acc[2])
    quat_rate(y[X_Q:X_Q + 4], y[X_W:X_W + 3], dy[X_Q:X_Q + 4])
    for i in range(3):
        dy[X_W + i] = acc[3 + i]
    for k in range(4):
        dy[X_S + k] = y[X_SD + k]
        dy[X_SD + k] = acc[6 + k]
        dy[X_PHI + k] = y[X_OM + k]
        dy[X_OM + k] = omd[k]
    if servo:
        tfl, tfr = ackermann(delta_s, cp[CP_L], cp[CP_BF])
        st = np.empty(2)
        servo_torques(AP, y, work, tfl, tfr, acc[5], st)
        for j in range(2):
            dy[X_DEL + j] = y[X_DELD + j]
            dy[X_DELD + j] = (st[j] - AP[A_SKV] * y[X_DELD + j]) / AP[A_SJ + j]
    return dy


@njit(cache=True)
def commit_contacts(AP, X, aux, dynamics, ground, tyres, contact, actuators, cs_s, environment, status, period,
                    ddfl, ddfr):
    """End of an ODE control period: advance the tyre/soil states once with dt = ``period`` at
    the final state (diagnostics, ruts), and the observed torques and accelerations there.
    Returns -1 or the index of a wheel whose wrench is not finite."""
    work, spin, Mm, acc = dynamics.work, dynamics.spin, dynamics.mass, dynamics.acc
    omd, aero_w, tau = dynamics.spin_acc, dynamics.aero, dynamics.torque
    cp, cs, cmd, motor, brakes = actuators.cp, actuators.cs, actuators.cmd, actuators.motor, actuators.brakes
    R = np.empty(9)
    scr = np.empty(N_SCRATCH)
    quat_to_mat(X[X_Q:X_Q + 4], R)
    dfl, dfr = road_wheel_angles(AP, X, cs, cp)
    wheel_kinematics(AP, X, R, dfl, dfr, ddfl, ddfr, work, spin)
    bad, bogged = wheel_wrenches(R, ground, tyres, contact, work, spin, period, True, True)
    status[PS_BOGGED] |= bogged
    if bad >= 0:
        return bad
    body_loads(AP, X, R, ground, environment, aero_w)
    for i in range(cs.size):
        cs_s[i] = cs[i]
    wheel_torques(cp, cs_s, X[X_OM:X_OM + 4], X[X_PHI:X_PHI + 4], int(cmd[CMD_MODE]), 0.0, motor, brakes)
    for k in range(4):
        tau[k] = motor[k] + brakes[k]
    accelerations(AP, X, R, work, aero_w, tau, dfl, dfr, ddfl, ddfr, Mm, acc, omd, scr)
    for i in range(6):
        aux[AUX_A + i] = acc[i]
    aux[AUX_DFL], aux[AUX_DFR] = dfl, dfr
    return -1


@njit(cache=True)
def actuator_trajectory(cp, cs, command, dt, n, out):
    """delta_s at the n + 1 physics instants of a control period (advances ``cs``)."""
    out[0] = cs[CS_DELTA]
    for i in range(n):
        out[i + 1] = steering_actuator(cp, cs, command, dt)
