"""The multibody plant: MuJoCo moves the robot, our tyre-soil model pushes its wheels.

MuJoCo's wheel contact is off (``contype=0`` wheel geoms). Every physics step:
``mj_step1`` (positions, velocities) -> for each wheel read centre, spin axis, centre
velocity, angular velocity and spin rate from MjData -> the wheel-on-ground kernel
(`agro_mj.physics.wheel_ground.wheels_on_ground`: terrain, soil, ruts, tyre-soil contact)
-> write one wrench per wheel body into ``xfrc_applied`` (the force acts at the contact
point; its moment arm about the wheel's centre of mass ``xipos`` is included) -> the
chassis' embedded controllers (speed loop, brakes, steering lag/rate + Ackermann) write
``ctrl`` -> ``mj_step2`` (actuation, acceleration, constraints, integration).

Why ``mj_step1``/``mj_step2`` and not ``set_mjcb_control``: the control callback is
process-global, so two plants (or a sweep's runs) in one process would call each other's
code; the split step keeps every plant's forces its own. The steps between two driver
updates run in one compiled numba loop that calls ``mj_step1``/``mj_step2`` of
``libmujoco`` directly (linked by symbol name) on the model/data pointers, so a physics step costs
MuJoCo's step plus the compiled tyre-soil kernel, with no Python in between.
"""

from __future__ import annotations

import ctypes
import math
import os
from contextlib import contextmanager

import llvmlite.binding as llvm
import mujoco
import numpy as np
from numba import njit, types

from agro_mj import constants as C
from agro_mj.physics.aero import aero_body
from agro_mj.physics.drivetrain import CP_BF, CP_L, CS_DELTA, ackermann, speed_targets, steering_actuator, wheel_torques
from agro_mj.physics.hitch import HITCH_CLOCK, add_hitch_wrench
from agro_mj.physics.rotations import quat_to_mat, quat_to_rpy
from agro_mj.physics.wheel_ground import W_AXIS, W_CENTRE, W_FORCE, W_RATE, W_TORQUE, W_VEL, wheels_on_ground
from agro_mj.plants.base import TyreSoilPlant, wheel_columns, wheels_done
from agro_mj.plants.camber_hinges import camber_hinges, place_camber
from agro_mj.plants.hfield_sync import sync_hfield_block
from agro_mj.plants.initial_pose import InitialPose
from agro_mj.plants.loop_contract import LoopArgs
from agro_mj.plants.layout import (BAD_MUJOCO, BAD_STATE, CMD_MODE, CMD_SPEED, CMD_STEER, O_ACC, O_DELTA_FL,
                                   O_DELTA_FR, O_POS, O_RATE, O_RPY, O_STEER, O_VEL, OK, PS_BOGGED, PS_CODE, PS_STEP,
                                   state_columns)
from agro_mj.plants.mujoco_model import physics_model
from agro_mj.plants.mujoco_warnings import WarningWatch
from agro_mj.plants.multibody_loop import MultibodyKernel
from agro_mj.plants.sensor_tap import CTL_COUNT, TAP_ACCEL, TAP_ALPHA, TAP_GRAVITY, TAP_OMEGA, SensorTap, tap_due
from agro_mj.terrain.mujoco_hfield import write_hfield_data


# --------------------------------------------------------------------------- libmujoco for numba


def _libmujoco() -> str:
    """The path of libmujoco, whose symbols numba-compiled code calls (resolved by name, so
    the compiled loop can be cached on disk)."""
    folder = os.path.dirname(mujoco.__file__)
    names = sorted(n for n in os.listdir(folder) if n.startswith("libmujoco.so"))
    if not names:
        raise RuntimeError(f"libmujoco shared library not found in {folder}")
    return os.path.join(folder, names[-1])


_LIBMUJOCO = _libmujoco()
llvm.load_library_permanently(_LIBMUJOCO)
RUT_SYNC_MARGIN = 0.5
"""The rut sync's reach around the wheel centres [m] (`MultibodyPlant.sync_hfield`)."""
# mjModel* and mjData* passed as integers (MjModel._address): same ABI as pointers
_mj_step1 = types.ExternalFunction("mj_step1", types.void(types.intp, types.intp))
_mj_step2 = types.ExternalFunction("mj_step2", types.void(types.intp, types.intp))
_SENSORS_OFF = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
_TIMER = ctypes.c_void_p.in_dll(ctypes.CDLL(_LIBMUJOCO), "mjcb_time")


@contextmanager
def mujoco_timer_off():
    """MuJoCo's profiling timer callback (``mjcb_time``, process-global) off while the compiled
    loops run: it reads the clock some 20 times per step (about 1 µs of a 6 µs step here) for
    ``MjData.timer``, which no result uses. Restored afterwards, so ``MjData.timer`` works for
    any other MuJoCo code."""
    saved = _TIMER.value
    _TIMER.value = None
    try:
        yield
    finally:
        _TIMER.value = saved


def disable_flags(model: mujoco.MjModel) -> np.ndarray:
    """An int32 view (1,) of ``model.opt.disableflags`` for the compiled loop, which turns
    MuJoCo's sensors off for the steps whose sensor values nothing reads (the observation
    reads the accelerometer after a control period's last step; the dynamics never read
    sensors). Found by probing the option struct's memory (from its ``gravity`` field on) and
    checked by writing through it; a scratch array (sensors always on) when that fails."""
    start = model.opt.gravity.ctypes.data
    words = np.ctypeslib.as_array((ctypes.c_int32 * 256).from_address(start))
    saved = model.opt.disableflags
    hits = None
    for probe in (0x2A5A5A5A, 0x13572468, 0x0F0F0F0F):
        model.opt.disableflags = probe
        found = set(np.flatnonzero(words == probe).tolist())
        hits = found if hits is None else hits & found
    model.opt.disableflags = saved
    if len(hits) == 1:
        view = np.ctypeslib.as_array((ctypes.c_int32 * 1).from_address(start + 4 * hits.pop()))
        view[0] = saved ^ _SENSORS_OFF
        works = model.opt.disableflags == saved ^ _SENSORS_OFF
        view[0] = saved
        if works:
            return view
    return np.array([saved], dtype=np.int32)


class MultibodyPlant(TyreSoilPlant):
    """The Hunter SE in MuJoCo with Magic Formula tyres on Bekker soil.

    Constructor: `agro_mj.plants.base.TyreSoilPlant`, with its own keyword option ``camber``
    (True: the MJCF's camber hinges follow Eq. 23, `agro_mj.vehicle.camber`; False: held at
    zero, as the analytic plant's ``camber=False``). ``advance(n, steer_cmd, speed_cmd,
    mode)`` runs n physics steps; the result table's row comes from `observe` (by name:
    `observation`). Tyre forces per wheel are in the ISO-W contact frame.
    """

    name = "multibody"
    mechanics_options = ("camber",)

    def _build(self, camber: bool = True) -> None:
        self.model = physics_model(self.vehicle, self.ground_source, rut_reserve=0.3 if self.ruts is not None else 0.0)
        self.model.opt.timestep = self.dt
        self.data = mujoco.MjData(self.model)
        m, d = self.model, self.data
        self.state_columns = state_columns(m)
        self.sensor_tap = SensorTap(np.zeros(3))  # the free joint's qacc: the chassis frame's origin
        self.chassis = m.body(C.CHASSIS_BODY).id
        self.wheel_body = np.array([m.body(C.WHEEL[w]).id for w in C.WHEELS], dtype=np.int64)
        self.wheel_dadr = np.array([m.jnt_dofadr[m.joint(C.WHEEL[w]).id] for w in C.WHEELS], dtype=np.int64)
        self.susp_qadr = np.array([m.jnt_qposadr[m.joint(C.SUSPENSION[w]).id] for w in C.WHEELS], dtype=np.int64)
        self.steer_qadr = np.array([m.jnt_qposadr[m.joint(C.STEER[w]).id] for w in C.FRONT_WHEELS], dtype=np.int64)
        self.accel_adr = m.sensor_adr[m.sensor(C.SENSOR_ACCEL).id]
        self._camber, self._camber_qadr = camber_hinges(m, self.vehicle, self.steer_qadr, bool(camber))
        self.hfield_id = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_HFIELD, C.FLOOR_GEOM)
        self._warnings = WarningWatch(m, d)
        self._warning_fault = ""
        self.warnings = self._warnings.counts  # MuJoCo's warning counts (a view of MjData)
        self._hfield = None
        if self.hfield_id >= 0:
            # what the rut sync reads: wheel centres, the ground, and the model's hfield as stored
            # (normalised by its geom height z_low and elevation scale z_top, row 0 at -y)
            hid = self.hfield_id
            nrow, ncol = int(m.hfield_nrow[hid]), int(m.hfield_ncol[hid])
            geom = int(np.flatnonzero((m.geom_type == mujoco.mjtGeom.mjGEOM_HFIELD) & (m.geom_dataid == hid))[0])
            adr = int(m.hfield_adr[hid])
            self._hfield = (d.xpos, self.wheel_body, self.hf.heights, self.hf.meta,
                            m.hfield_data[adr:adr + nrow * ncol].reshape(nrow, ncol),
                            float(m.geom_pos[geom, 2]), float(m.hfield_size[hid, 2]))
        # what the compiled loop reads and writes of MuJoCo: model/data pointers, data arrays
        # (views of MjData's memory), and the addresses of the chassis, wheels and actuators
        self._mj = (m._address, d._address, d.xpos, d.xmat, d.xipos, d.cvel, d.subtree_com, d.qpos, d.qvel,
                    d.xfrc_applied, d.ctrl, disable_flags(m))
        self._ids = (
            self.chassis, self.wheel_body,
            np.array([m.jnt_qposadr[m.joint(C.WHEEL[w]).id] for w in C.WHEELS], dtype=np.int64),
            self.wheel_dadr,
            np.array([m.actuator(C.STEER[w]).id for w in C.FRONT_WHEELS], dtype=np.int64),
            np.array([mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, C.DRIVE_MOTOR[w]) for w in C.WHEELS],
                     dtype=np.int64),
            np.array([m.actuator(C.BRAKE[w]).id for w in C.WHEELS], dtype=np.int64),
        )

    # ------------------------------------------------------------------ state

    def _place(self, pose: InitialPose, x: float, y: float, yaw: float, speed: float, spin: np.ndarray) -> None:
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        d.qpos[0:3] = (x, y, pose.z)
        d.qpos[3:7] = pose.quaternion()
        d.qpos[self.susp_qadr] = pose.travel
        place_camber(d.qpos, self._camber, self._camber_qadr, pose.travel)
        c, s = math.cos(yaw), math.sin(yaw)
        d.qvel[0:3] = (speed * c, speed * s, 0.0)
        d.qvel[self.wheel_dadr] = spin
        mujoco.mj_forward(m, d)

    def _set_motion(self, yaw: float, speed: float, spin: np.ndarray) -> None:
        m, d = self.model, self.data
        d.qvel[0:3] = (speed * math.cos(yaw), speed * math.sin(yaw), 0.0)
        d.qvel[self.wheel_dadr] = spin
        mujoco.mj_forward(m, d)

    def _kinetic_energy(self) -> float:
        """1/2 sum(M_ii qvel_i^2) with the mass matrix's diagonal at the reference pose (dof_M0)."""
        qvel = self.data.qvel
        return 0.5 * float(np.dot(self.model.dof_M0, qvel * qvel))

    def _stop(self) -> None:
        self.data.qvel[:] = 0.0

    def _restart_clock(self) -> None:
        self.data.time = 0.0

    def _mechanics_state(self) -> tuple:
        """All of MjData (`mujoco.mj_copyData`), the camber hinges' equality data the loop
        writes into the model, and the warning's description."""
        data = mujoco.MjData(self.model)
        mujoco.mj_copyData(data, self.model, self.data)
        return data, self.model.eq_data.copy(), self._warning_fault

    def _restore_mechanics(self, state: tuple) -> None:
        data, eq_data, self._warning_fault = state
        mujoco.mj_copyData(self.data, self.model, data)  # into this plant's MjData: its views stay valid
        self.model.eq_data[...] = eq_data

    @property
    def time(self) -> float:
        return float(self.data.time)

    def _advance(self, n: int) -> int:
        t0 = self.data.time
        with mujoco_timer_off():
            done = _advance(n, *self.loop_args().kernel.advance)
        return self.check_warnings(n, t0, done)

    def check_warnings(self, n: int, t0: float, done: int) -> int:
        """After ``done`` of n physics steps from time ``t0`` [s]: the steps done, or fewer when
        MuJoCo recorded a warning (then a ``BAD_MUJOCO`` fault: `fault` says which)."""
        warned = self._warnings.fault(n, t0, self.dt)
        if warned is None:
            return done
        step, self._warning_fault = warned
        self.status[PS_CODE], self.status[PS_STEP] = BAD_MUJOCO, step
        return min(done, step)

    @property
    def fault(self) -> str | None:
        """A description of the fault that stopped the last `advance` (a MuJoCo warning
        among them: `agro_mj.plants.mujoco_warnings`), or None."""
        return self._warning_fault if self.status[PS_CODE] == BAD_MUJOCO else super().fault

    def _bad_state(self) -> str:
        return "qpos/qvel"

    def sync_hfield(self, margin: float = RUT_SYNC_MARGIN) -> None:
        """Copy the ruts into the MuJoCo model's heightfield (collision and render): the grid
        block within ``margin`` [m] of the wheels, which holds every node imprinted since the
        last sync when it is called once per control period (at 5 m/s a wheel moves 5 cm)."""
        if not (self.hfield_dirty and self.hfield_id >= 0):
            return
        if not sync_hfield_block(*self._hfield, margin):
            # out of the model's elevation range: write_hfield_data names the range and the fix
            write_hfield_data(self.model, self.hfield_id, self.hf)
        self.hfield_dirty = False

    def loop_args(self) -> LoopArgs:
        """What the compiled run loop (`agro_mj.run.loop`) hands this plant: its kernels'
        arguments (`MultibodyKernel`) and the arrays the loop reads (`LoopArgs`)."""
        d = self.data
        observe = (self.model.body_ipos, d.xmat, d.qpos, d.qvel, d.sensordata, self.accel_adr, self.model.opt.gravity,
                   self.chassis, self.wheel_dadr, self.susp_qadr, self.steer_qadr, self.cs, self.diag,
                   self.motor, self.brake, self._row)
        tap = (self.sensor_tap.rows, self.sensor_tap.ctl, d.qacc, self.model.opt.gravity)
        advance = (self.dt, self._mj, self._ids, self.ground, self.tyres, self.contact, self.actuators,
                   self.environment, self.status, self.wheel_rows, self.spin, self._camber, tap)
        sync = self._hfield if self.ruts is not None and self.hfield_id >= 0 else None
        return LoopArgs(MultibodyKernel(advance, observe), self.cmd, self._row, d.qpos, d.qvel, self.status,
                        self.warnings, sync)

    def observe(self) -> np.ndarray:
        """The plant's signals at the current state, in `PLANT_COLUMNS` order."""
        _observe(*self.loop_args().kernel.observe)
        return self._row

    def qpos(self) -> np.ndarray:
        return self.data.qpos.copy()

    def qvel(self) -> np.ndarray:
        return self.data.qvel.copy()

    def energy(self) -> float:
        """Kinetic + gravitational + suspension spring energy [J] (MuJoCo's energy terms)."""
        m, d = self.model, self.data
        saved = m.opt.enableflags
        m.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
        mujoco.mj_forward(m, d)
        e = float(d.energy[0] + d.energy[1])
        m.opt.enableflags = saved
        return e


@njit(cache=True)
def _advance(n, dt, mj, ids, ground, tyres, contact, actuators, environment, status, rows, spin, camber, tap):
    """n MuJoCo steps with our wheel forces, aerodynamics and chassis controllers between
    ``mj_step1`` and ``mj_step2`` (see the module docstring); returns the steps done.
    ``tap``: the sensor tap's rows, control, ``qacc`` and gravity (`agro_mj.plants.sensor_tap`)."""
    pm, pd, xpos, xmat, xipos, cvel, subtree_com, qpos, qvel, xfrc, ctrl, flags = mj
    tap_rows, tap_ctl, qacc, gravity = tap
    root, wheel_body, wheel_qadr, wheel_dadr, act_steer, act_drive, act_brake = ids
    eq_data, camber_eq, camber_steer_qadr, camber_g0, camber_gd = camber
    cp, cs, cmd, motor, brakes = actuators
    aero, wind, hitch = environment
    omega_meas = np.empty(4)
    angle = np.empty(4)
    wrench = np.empty(6)
    status[PS_CODE] = OK
    status[PS_BOGGED] = 0
    speed_targets(cp, cs, cmd[CMD_SPEED])
    flags_given = flags[0]
    for step in range(n):
        # MuJoCo's sensors only for the period's last step, the one the observation reads
        flags[0] = flags_given if step + 1 == n else flags_given | _SENSORS_OFF
        for k in range(4):  # Eq. 23's steering part of the camber hinges, at this step's steer angles
            if camber_eq[k] >= 0:
                delta = abs(qpos[camber_steer_qadr[k]]) if k < 2 else 0.0
                eq_data[camber_eq[k], 0] = camber_g0[k] + camber_gd[k] * delta
        _mj_step1(pm, pd)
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
        _mj_step2(pm, pd)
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
def _observe(body_ipos, xmat, qpos, qvel, sensordata, accel_adr, gravity, chassis, wheel_dadr, susp_qadr,
             steer_qadr, cs, diag, motor, brakes, row):
    """The row at the state after the last step: positions and velocities from qpos/qvel (MjData's
    xpos, xmat are those of the step's start until the next mj_step1); the accelerometer's
    reading and the frame it is taken in (xmat) are the step's start, as the analytic plant's
    accelerations."""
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


_mj_step = types.ExternalFunction("mj_step", types.void(types.intp, types.intp))


@njit(cache=True)
def _bare(pm, pd, n):
    for _ in range(n):
        _mj_step(pm, pd)


def bare_steps(model: mujoco.MjModel, data: mujoco.MjData, n: int, timer: bool = False) -> None:
    """n plain ``mj_step`` calls from compiled code (the benchmark's reference step), with
    MuJoCo's timer callback off as the plant's loop runs it (``timer``: on, MuJoCo's default)."""
    if timer:
        _bare(model._address, data._address, n)
        return
    with mujoco_timer_off():
        _bare(model._address, data._address, n)
