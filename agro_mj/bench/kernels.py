"""Compiled loops the benchmark times (kept out of the hot-path modules)."""

import math

import numpy as np
from numba import njit, prange, types

from agro_mj.driver import drive
from agro_mj.physics import contact as K
from agro_mj.physics.drivetrain import CP_BF, CP_L, ackermann, speed_targets, steering_actuator, wheel_torques
from agro_mj.physics.rotations import quat_to_rpy
from agro_mj.plants import multibody  # noqa: F401  (links libmujoco's symbols for mj_step)
from agro_mj.tyre.kernel import mf_forces, slip_state_step
from agro_mj.terrain.heightfield import hf_height_normal

_mj_step = types.ExternalFunction("mj_step", types.void(types.intp, types.intp))


@njit(cache=True)
def contact_loop(P, soil, r0, b, p_tyre, n, model):
    """n evaluations of four wheels rolling at 2 m/s on flat soil, 2 % slip, turning at 0.1 rad/s,
    sunk at rest height; ``p_tyre`` [Pa] the tyre's inflation plus carcass pressure; ``model``
    the law on soil (`agro_mj.physics.contact.SOIL_MODELS`)."""
    state = np.zeros((4, K.N_STATE))
    diag = np.zeros((4, K.N_DIAG))
    row = np.zeros(K.N_WHEEL_ROW)
    row[K.W_CENTRE + 2] = r0 - 0.01
    row[K.W_AXIS + 1] = 1.0
    row[K.W_VC], row[K.W_VC + 1] = 2.0, 0.05
    row[K.W_NORMAL + 2] = 1.0
    acc = 0.0
    for _ in range(n):
        for k in range(4):
            K.wheel_contact(P, soil, row, 2.0 * 1.02 / r0, 0.1, 0.0, r0, b, 0.0, p_tyre, 0.0, 1.0, 1e-3, state[k],
                            diag[k], model)
            acc += row[K.W_FORCE + 2]
    return acc


@njit(cache=True)
def mf_forces_loop(P, n):
    """n Magic Formula evaluations of a wheel at 1.5 kN, 2 % slip, 0.6° slip angle, 0.3°
    camber, 2 m/s, turning at 0.05 rad/s (`agro_mj.tyre.kernel.mf_forces`); returns a checksum."""
    acc = 0.0
    for i in range(n):
        f = mf_forces(P, 1500.0 + (i & 7), 0.02, 0.01, 0.005, 2.0, 0.0, 0.05, 14.0)
        acc += f[0] + f[1] + f[2] + f[3] + f[4]
    return acc


@njit(cache=True)
def slip_state_loop(P, n):
    """n transient-slip steps of the same wheel (`agro_mj.tyre.kernel.slip_state_step`)."""
    acc = 0.0
    for i in range(n):
        f = slip_state_step(P, 0.001, 0.0005, -0.04, 0.02, 2.0, 1500.0 + (i & 7), 0.005, 0.0, 1e-3)
        acc += f[0] + f[1] + f[2] + f[3]
    return acc


@njit(cache=True)
def atan_loop(xs, n):
    """n independent ``math.atan`` calls (libm; the unit of the Magic Formula's cost)."""
    acc = 0.0
    for i in range(n):
        acc += math.atan(xs[i & 1023])
    return acc


@njit(cache=True)
def terrain_queries(H, meta, xs, ys):
    """`agro_mj.terrain.heightfield.hf_height_normal` at every (xs[k], ys[k]); returns a checksum."""
    acc = 0.0
    for k in range(xs.size):
        h, a, b, c = hf_height_normal(H, meta, xs[k], ys[k])
        acc += h + a + b + c
    return acc


@njit(cache=True)
def mujoco_contact_rows(pm, pd, qpos, qvel, xipos, xmat, ctrl, ids, cp, cs, motor, brakes, driver, n_rows,
                        substeps, dt, rate, x_rear):
    """`agro_mj.bench.peer.MujocoContactRun`: n_rows control periods of the driver and the
    chassis controllers on a model whose wheels touch the ground through MuJoCo's contact
    (``ids``: `agro_mj.plants.multibody_loop.MultibodyIds`)."""
    chassis, wheel_qadr, wheel_dadr = ids.chassis, ids.wheel_qadr, ids.wheel_dadr
    act_steer, act_drive, act_brake = ids.act_steer, ids.act_drive, ids.act_brake
    omega = np.empty(4)
    angle = np.empty(4)
    for k in range(n_rows):
        R = xmat[chassis]
        yaw = quat_to_rpy(qpos[3], qpos[4], qpos[5], qpos[6])[2]
        vx = R[0] * qvel[0] + R[3] * qvel[1] + R[6] * qvel[2]
        x = xipos[chassis, 0] + x_rear * math.cos(yaw)
        y = xipos[chassis, 1] + x_rear * math.sin(yaw)
        speed, steer, mode = drive(driver, k / rate, x, y, yaw, vx)
        speed_targets(cp, cs, speed)
        for _ in range(substeps):
            delta_s = steering_actuator(cp, cs, steer, dt)
            dfl, dfr = ackermann(delta_s, cp[CP_L], cp[CP_BF])
            ctrl[act_steer[0]] = dfl
            ctrl[act_steer[1]] = dfr
            for w in range(4):
                omega[w] = qvel[wheel_dadr[w]]
                angle[w] = qpos[wheel_qadr[w]]
            wheel_torques(cp, cs, omega, angle, mode, dt, motor, brakes)
            for w in range(4):
                if act_drive[w] >= 0:
                    ctrl[act_drive[w]] = motor[w]
                ctrl[act_brake[w]] = brakes[w]
            _mj_step(pm, pd)


@njit(cache=True, parallel=True, nogil=True)
def arithmetic_batch(out, n):
    """``out.size`` items of ``n`` chained ``atan`` evaluations each, on numba's threads: no
    memory traffic and no serial part, so its thread scaling is the machine's own ceiling for a
    batched call's (`agro_mj.bench.vector_env`)."""
    for j in prange(out.size):
        acc = 0.0
        x = 1e-3 * (j + 1)
        for _ in range(n):
            acc += math.atan(x + 1e-9 * acc)
        out[j] = acc
