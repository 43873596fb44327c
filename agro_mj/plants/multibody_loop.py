"""The multibody plant's compiled kernels and its side of the compiled run loop
(`agro_mj.plants.loop_contract`): its kernel arguments as named bundles (`MultibodyKernel` of
`MujocoArrays`, `MultibodyIds`, `MultibodyObserve` and the plant's shared bundles), the
physics steps (`advance_multibody`, `agro_mj.plants.multibody`'s module docstring), the
observation row (`observe_multibody`) and its compiled `plant_observe` / `plant_advance` for them."""

from __future__ import annotations

import math
from typing import NamedTuple

import mujoco
import numpy as np
from numba import njit
from numba.extending import overload

from agro_mj import constants as C
from agro_mj.physics.aero import aero_body
from agro_mj.physics.drivetrain import CP_BF, CP_L, CS_DELTA, ackermann, speed_targets, steering_actuator, wheel_torques
from agro_mj.physics.hitch import HITCH_CLOCK, add_hitch_wrench
from agro_mj.physics.rotations import quat_to_mat, quat_to_rpy
from agro_mj.physics.wheel_ground import (W_AXIS, W_CENTRE, W_FORCE, W_RATE, W_TORQUE, W_VEL, ContactState, Ground,
                                          Tyres, borrowed_ground, wheels_on_ground)
from agro_mj.plants.wheel_rows import wheel_columns, wheels_done
from agro_mj.plants.camber_hinges import CamberHinges
from agro_mj.plants.chassis_bundles import Actuators, Environment
from agro_mj.plants.layout import (BAD_STATE, CMD_MODE, CMD_SPEED, CMD_STEER, O_ACC, O_DELTA_FL, O_DELTA_FR, O_POS,
                                   O_RATE, O_RPY, O_STEER, O_VEL, OK, PS_BOGGED, PS_CODE, PS_STEP)
from agro_mj.plants.libmujoco import SENSORS_OFF, mj_step1, mj_step2
from agro_mj.plants.loop_contract import kernel_of, plant_advance, plant_observe
from agro_mj.plants.sensor_tap import CTL_COUNT, TAP_ACCEL, TAP_ALPHA, TAP_GRAVITY, TAP_OMEGA, TapArrays, tap_due


class MujocoArrays(NamedTuple):
    """What the compiled loop reads and writes of MuJoCo: the model and data pointers
    (``MjModel._address``, ``MjData._address``) and views of their memory."""

    model: int
    data: int
    xpos: np.ndarray
    xmat: np.ndarray
    xipos: np.ndarray
    cvel: np.ndarray
    subtree_com: np.ndarray
    qpos: np.ndarray
    qvel: np.ndarray
    qacc: np.ndarray
    xfrc_applied: np.ndarray
    ctrl: np.ndarray
    gravity: np.ndarray
    """``model.opt.gravity`` [m/s^2]."""
    disable_flags: np.ndarray
    """An int32 view (1,) of ``model.opt.disableflags`` (`agro_mj.plants.libmujoco.disable_flags`)."""


class MultibodyIds(NamedTuple):
    """The model's addresses of the chassis, the wheels and the actuators (fl fr rl rr; the
    steering: fl fr; an id of -1: no such actuator)."""

    chassis: int
    wheel_body: np.ndarray
    wheel_qadr: np.ndarray
    wheel_dadr: np.ndarray
    act_steer: np.ndarray
    act_drive: np.ndarray
    act_brake: np.ndarray


def multibody_ids(model: mujoco.MjModel) -> MultibodyIds:
    """The `MultibodyIds` of a model of the robot's MJCF (the plant's, or the benchmark's with
    MuJoCo's wheel contact: the same names)."""
    m = model
    return MultibodyIds(
        m.body(C.CHASSIS_BODY).id,
        np.array([m.body(C.WHEEL[w]).id for w in C.WHEELS], dtype=np.int64),
        np.array([m.jnt_qposadr[m.joint(C.WHEEL[w]).id] for w in C.WHEELS], dtype=np.int64),
        np.array([m.jnt_dofadr[m.joint(C.WHEEL[w]).id] for w in C.WHEELS], dtype=np.int64),
        np.array([m.actuator(C.STEER[w]).id for w in C.FRONT_WHEELS], dtype=np.int64),
        np.array([mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, C.DRIVE_MOTOR[w]) for w in C.WHEELS],
                 dtype=np.int64),
        np.array([m.actuator(C.BRAKE[w]).id for w in C.WHEELS], dtype=np.int64),
    )


class MultibodyObserve(NamedTuple):
    """What `observe_multibody` makes the observation row of (the MjData views and addresses)."""

    body_ipos: np.ndarray
    xmat: np.ndarray
    qpos: np.ndarray
    qvel: np.ndarray
    sensordata: np.ndarray
    accel_adr: int
    """The accelerometer's address in ``sensordata``."""
    gravity: np.ndarray
    chassis: int
    wheel_dadr: np.ndarray
    susp_qadr: np.ndarray
    steer_qadr: np.ndarray
    cs: np.ndarray
    """The chassis controllers' state (``CS_*``)."""
    diag: np.ndarray
    """The contact diagnostics (``D_*``)."""
    motor: np.ndarray
    brakes: np.ndarray
    row: np.ndarray
    """The observation row written."""


class MultibodyKernel(NamedTuple):
    """What the multibody plant's kernels read (`agro_mj.plants.multibody.MultibodyPlant.loop_args`)."""

    dt: float
    """Physics step [s]."""
    mj: MujocoArrays
    ids: MultibodyIds
    ground: Ground
    tyres: Tyres
    contact: ContactState
    actuators: Actuators
    environment: Environment
    status: np.ndarray
    """The plant's status ``PS_*``."""
    rows: np.ndarray
    """The wheel rows ``W_*`` (4, N_WHEEL_ROW)."""
    spin: np.ndarray
    """Each wheel's spin rate about its axis [rad/s] (4,)."""
    camber: CamberHinges
    tap: TapArrays
    observe: MultibodyObserve


@njit(cache=True)
def advance_multibody(n, kernel):
    """n MuJoCo steps with our wheel forces, aerodynamics and chassis controllers between
    ``mj_step1`` and ``mj_step2`` (`agro_mj.plants.multibody`'s module docstring) on the
    plant's `MultibodyKernel`; returns the steps done."""
    mj, ids, camber, act, env = kernel.mj, kernel.ids, kernel.camber, kernel.actuators, kernel.environment
    dt, status, rows, spin = kernel.dt, kernel.status, kernel.rows, kernel.spin
    # robots of a batch share the terrain: its references counted once, not every step
    ground, tyres, contact = borrowed_ground(kernel.ground), kernel.tyres, kernel.contact
    pm, pd, flags = mj.model, mj.data, mj.disable_flags
    xpos, xmat, xipos, cvel, subtree_com = mj.xpos, mj.xmat, mj.xipos, mj.cvel, mj.subtree_com
    qpos, qvel, qacc, xfrc, ctrl, gravity = mj.qpos, mj.qvel, mj.qacc, mj.xfrc_applied, mj.ctrl, mj.gravity
    tap_rows, tap_ctl = kernel.tap.rows, kernel.tap.ctl
    root, wheel_body, wheel_qadr, wheel_dadr = ids.chassis, ids.wheel_body, ids.wheel_qadr, ids.wheel_dadr
    act_steer, act_drive, act_brake = ids.act_steer, ids.act_drive, ids.act_brake
    eq_data, camber_eq, camber_steer_qadr = camber.eq_data, camber.eq, camber.steer_qadr
    camber_g0, camber_gd = camber.g0, camber.g_steer
    cp, cs, cmd, motor, brakes = act.cp, act.cs, act.cmd, act.motor, act.brakes
    aero, wind, hitch = env.aero, env.wind, env.hitch
    omega_meas = np.empty(4)
    angle = np.empty(4)
    wrench = np.empty(6)
    status[PS_CODE] = OK
    status[PS_BOGGED] = 0
    speed_targets(cp, cs, cmd[CMD_SPEED])
    flags_given = flags[0]
    for step in range(n):
        # MuJoCo's sensors only for the period's last step, the one the observation reads
        flags[0] = flags_given if step + 1 == n else flags_given | SENSORS_OFF
        for k in range(4):  # Eq. 23's steering part of the camber hinges, at this step's steer angles
            if camber_eq[k] >= 0:
                delta = abs(qpos[camber_steer_qadr[k]]) if k < 2 else 0.0
                eq_data[camber_eq[k], 0] = camber_g0[k] + camber_gd[k] * delta
        mj_step1(pm, pd)
        for i in range(qvel.shape[0]):
            if not math.isfinite(qvel[i]):
                status[PS_CODE] = BAD_STATE
                status[PS_STEP] = step
                flags[0] = flags_given
                return step
        for k in range(4):
            bdy = wheel_body[k]
            row = rows[k]
            for i in range(3):
                row[W_CENTRE + i] = xpos[bdy, i]
                row[W_AXIS + i] = xmat[bdy, 3 * i + 1]
            rx = row[W_CENTRE] - subtree_com[root, 0]
            ry = row[W_CENTRE + 1] - subtree_com[root, 1]
            rz = row[W_CENTRE + 2] - subtree_com[root, 2]
            wx, wy, wz = cvel[bdy, 0], cvel[bdy, 1], cvel[bdy, 2]
            row[W_RATE], row[W_RATE + 1], row[W_RATE + 2] = wx, wy, wz
            row[W_VEL] = cvel[bdy, 3] + wy * rz - wz * ry
            row[W_VEL + 1] = cvel[bdy, 4] + wz * rx - wx * rz
            row[W_VEL + 2] = cvel[bdy, 5] + wx * ry - wy * rx
            spin[k] = wx * row[W_AXIS] + wy * row[W_AXIS + 1] + wz * row[W_AXIS + 2]
            omega_meas[k] = qvel[wheel_dadr[k]]
            angle[k] = qpos[wheel_qadr[k]]
        if wheels_done(status, step, *wheels_on_ground(ground, tyres, contact, rows, spin, dt, True)):
            flags[0] = flags_given
            return step
        for k in range(4):
            for i in range(3):
                xfrc[wheel_body[k], i] = rows[k, W_FORCE + i]
                xfrc[wheel_body[k], 3 + i] = rows[k, W_TORQUE + i]
        # aerodynamics on the chassis centre of mass (Eqs. 33-35), body axes -> world
        rx = xipos[root, 0] - subtree_com[root, 0]
        ry = xipos[root, 1] - subtree_com[root, 1]
        rz = xipos[root, 2] - subtree_com[root, 2]
        wx, wy, wz = cvel[root, 0], cvel[root, 1], cvel[root, 2]
        ux = cvel[root, 3] + wy * rz - wz * ry - wind[0]
        uy = cvel[root, 4] + wz * rx - wx * rz - wind[1]
        uz = cvel[root, 5] + wx * ry - wy * rx - wind[2]
        bx = xmat[root, 0] * ux + xmat[root, 3] * uy + xmat[root, 6] * uz
        by = xmat[root, 1] * ux + xmat[root, 4] * uy + xmat[root, 7] * uz
        bz = xmat[root, 2] * ux + xmat[root, 5] * uy + xmat[root, 8] * uz
        aero_body(aero, bx, by, bz, wrench)
        for i in range(3):
            row0, row1, row2 = xmat[root, 3 * i], xmat[root, 3 * i + 1], xmat[root, 3 * i + 2]
            xfrc[root, i] = row0 * wrench[0] + row1 * wrench[1] + row2 * wrench[2]
            xfrc[root, 3 + i] = row0 * wrench[3] + row1 * wrench[4] + row2 * wrench[5]
        add_hitch_wrench(hitch, xmat[root], xpos[root], xipos[root], xfrc[root])  # the drawbar load
        hitch[HITCH_CLOCK] += dt
        delta_s = steering_actuator(cp, cs, cmd[CMD_STEER], dt)
        dfl, dfr = ackermann(delta_s, cp[CP_L], cp[CP_BF])
        ctrl[act_steer[0]] = dfl
        ctrl[act_steer[1]] = dfr
        wheel_torques(cp, cs, omega_meas, angle, int(cmd[CMD_MODE]), dt, motor, brakes)
        for k in range(4):
            if act_drive[k] >= 0:
                ctrl[act_drive[k]] = motor[k]
            ctrl[act_brake[k]] = brakes[k]
        tapped = tap_due(tap_rows, tap_ctl)
        if tapped >= 0:
            for i in range(3):
                tap_rows[tapped, TAP_OMEGA + i] = qvel[3 + i]
        mj_step2(pm, pd)
        if tapped >= 0:
            row = tap_rows[tapped]
            for i in range(3):  # the free joint's qacc: origin acceleration (world), angular (body)
                row[TAP_ALPHA + i] = qacc[3 + i]
                row[TAP_ACCEL + i] = xmat[root, i] * qacc[0] + xmat[root, 3 + i] * qacc[1] + xmat[root, 6 + i] * qacc[2]
                row[TAP_GRAVITY + i] = (xmat[root, i] * gravity[0] + xmat[root, 3 + i] * gravity[1]
                                        + xmat[root, 6 + i] * gravity[2])
        tap_ctl[CTL_COUNT] += 1
    flags[0] = flags_given
    return n


@njit(cache=True)
def observe_multibody(view):
    """The row at the state after the last step (``view``: `MultibodyObserve`): positions and
    velocities from qpos/qvel (MjData's xpos, xmat are those of the step's start until the next
    mj_step1); the accelerometer's reading and the frame it is taken in (xmat) are the step's
    start, as the analytic plant's accelerations."""
    body_ipos, xmat, qpos, qvel, sensordata = view.body_ipos, view.xmat, view.qpos, view.qvel, view.sensordata
    accel_adr, gravity, chassis, row = view.accel_adr, view.gravity, view.chassis, view.row
    wheel_dadr, susp_qadr, steer_qadr = view.wheel_dadr, view.susp_qadr, view.steer_qadr
    cs, diag, motor, brakes = view.cs, view.diag, view.motor, view.brakes
    R = np.empty(9)
    quat_to_mat(qpos[3:7], R)
    Ra = xmat[chassis]
    # body-frame velocity of the chassis centre of mass: origin velocity + w x r, rotated
    wb0, wb1, wb2 = qvel[3], qvel[4], qvel[5]
    ww0 = R[0] * wb0 + R[1] * wb1 + R[2] * wb2
    ww1 = R[3] * wb0 + R[4] * wb1 + R[5] * wb2
    ww2 = R[6] * wb0 + R[7] * wb1 + R[8] * wb2
    i0, i1, i2 = body_ipos[chassis, 0], body_ipos[chassis, 1], body_ipos[chassis, 2]
    r0 = R[0] * i0 + R[1] * i1 + R[2] * i2
    r1 = R[3] * i0 + R[4] * i1 + R[5] * i2
    r2 = R[6] * i0 + R[7] * i1 + R[8] * i2
    v0 = qvel[0] + ww1 * r2 - ww2 * r1
    v1 = qvel[1] + ww2 * r0 - ww0 * r2
    v2 = qvel[2] + ww0 * r1 - ww1 * r0
    roll, pitch, yaw = quat_to_rpy(qpos[3], qpos[4], qpos[5], qpos[6])
    row[O_POS], row[O_POS + 1], row[O_POS + 2] = qpos[0] + r0, qpos[1] + r1, qpos[2] + r2
    for i in range(3):
        row[O_VEL + i] = R[i] * v0 + R[3 + i] * v1 + R[6 + i] * v2
        row[O_ACC + i] = (sensordata[accel_adr + i] + Ra[i] * gravity[0] + Ra[3 + i] * gravity[1]
                          + Ra[6 + i] * gravity[2])
    row[O_RPY], row[O_RPY + 1], row[O_RPY + 2] = roll, pitch, yaw
    row[O_RATE], row[O_RATE + 1], row[O_RATE + 2] = wb0, wb1, wb2
    row[O_STEER] = cs[CS_DELTA]
    row[O_DELTA_FL] = qpos[steer_qadr[0]]
    row[O_DELTA_FR] = qpos[steer_qadr[1]]
    omega = np.empty(4)
    travel = np.empty(4)
    for k in range(4):
        omega[k] = qvel[wheel_dadr[k]]
        travel[k] = qpos[susp_qadr[k]]
    wheel_columns(row, diag, omega, travel, motor, brakes)


@overload(plant_observe, jit_options={"cache": True})
def _observe_row(kernel):
    if kernel_of(kernel, MultibodyKernel):
        return lambda kernel: observe_multibody(kernel.observe)  # qpos and qvel: MjData's own arrays
    return None


@overload(plant_advance, jit_options={"cache": True})
def _advance_row(n, kernel):
    if kernel_of(kernel, MultibodyKernel):
        return lambda n, kernel: advance_multibody(n, kernel)
    return None
