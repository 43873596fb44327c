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

import math

import mujoco
import numpy as np

from agro_mj import constants as C
from agro_mj.plants.base import TyreSoilPlant
from agro_mj.plants.camber_hinges import camber_hinges, place_camber
from agro_mj.plants.hfield_sync import HfieldSync, no_sync, sync_hfield_block
from agro_mj.plants.initial_pose import InitialPose
from agro_mj.plants.layout import BAD_MUJOCO, PS_CODE, PS_STEP, state_columns
from agro_mj.plants.libmujoco import disable_flags, mujoco_timer_off
from agro_mj.plants.loop_contract import LoopArgs
from agro_mj.plants.mujoco_model import physics_model
from agro_mj.plants.mujoco_warnings import WarningWatch
from agro_mj.plants.multibody_loop import (MujocoArrays, MultibodyKernel, MultibodyObserve, advance_multibody,
                                           multibody_ids, observe_multibody)
from agro_mj.plants.sensor_tap import SensorTap
from agro_mj.terrain.mujoco_hfield import write_hfield_data


RUT_SYNC_MARGIN = 0.5
"""The rut sync's reach around the wheel centres [m] (`MultibodyPlant.sync_hfield`)."""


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
        self._ids = multibody_ids(m)
        self.chassis, self.wheel_body, self.wheel_dadr = self._ids.chassis, self._ids.wheel_body, self._ids.wheel_dadr
        self.susp_qadr = np.array([m.jnt_qposadr[m.joint(C.SUSPENSION[w]).id] for w in C.WHEELS], dtype=np.int64)
        self.steer_qadr = np.array([m.jnt_qposadr[m.joint(C.STEER[w]).id] for w in C.FRONT_WHEELS], dtype=np.int64)
        self.accel_adr = m.sensor_adr[m.sensor(C.SENSOR_ACCEL).id]
        self._camber, self._camber_qadr = camber_hinges(m, self.vehicle, self.steer_qadr, bool(camber))
        self.hfield_id = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_HFIELD, C.FLOOR_GEOM)
        self._warnings = WarningWatch(m, d)
        self._warning_fault = ""
        self.warnings = self._warnings.counts  # MuJoCo's warning counts (a view of MjData)
        self._hfield = None
        self._no_sync = no_sync(d.xpos, self.wheel_body)  # the loop's bundle while no ruts are copied
        if self.hfield_id >= 0:
            # what the rut sync reads (`HfieldSync`)
            hid = self.hfield_id
            nrow, ncol = int(m.hfield_nrow[hid]), int(m.hfield_ncol[hid])
            geom = int(np.flatnonzero((m.geom_type == mujoco.mjtGeom.mjGEOM_HFIELD) & (m.geom_dataid == hid))[0])
            adr = int(m.hfield_adr[hid])
            self._hfield = HfieldSync(d.xpos, self.wheel_body, self.hf.heights, self.hf.meta,
                                      m.hfield_data[adr:adr + nrow * ncol].reshape(nrow, ncol),
                                      float(m.geom_pos[geom, 2]), float(m.hfield_size[hid, 2]))
        # what the compiled loop reads and writes of MuJoCo (views of MjData's memory)
        self._mj = MujocoArrays(m._address, d._address, d.xpos, d.xmat, d.xipos, d.cvel, d.subtree_com, d.qpos,
                                d.qvel, d.qacc, d.xfrc_applied, d.ctrl, m.opt.gravity, disable_flags(m))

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
            done = advance_multibody(n, self.loop_args().kernel)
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
        if not sync_hfield_block(self._hfield, margin):
            # out of the model's elevation range: write_hfield_data names the range and the fix
            write_hfield_data(self.model, self.hfield_id, self.hf)
        self.hfield_dirty = False

    def loop_args(self) -> LoopArgs:
        """What the compiled run loop (`agro_mj.run.loop`) hands this plant: its kernels'
        arguments (`MultibodyKernel`) and the arrays the loop reads (`LoopArgs`)."""
        d = self.data
        observe = MultibodyObserve(self.model.body_ipos, d.xmat, d.qpos, d.qvel, d.sensordata, self.accel_adr,
                                   self.model.opt.gravity, self.chassis, self.wheel_dadr, self.susp_qadr,
                                   self.steer_qadr, self.cs, self.diag, self.motor, self.brake, self._row)
        kernel = MultibodyKernel(self.dt, self._mj, self._ids, self.ground, self.tyres, self.contact, self.actuators,
                                 self.environment, self.status, self.wheel_rows, self.spin, self._camber,
                                 self.sensor_tap.arrays(), observe)
        sync = self._hfield if self.ruts is not None and self.hfield_id >= 0 else self._no_sync
        return LoopArgs(kernel, self.cmd, self._row, d.qpos, d.qvel, self.status, self.warnings, sync)

    def observe(self) -> np.ndarray:
        """The plant's signals at the current state, in `PLANT_COLUMNS` order."""
        observe_multibody(self.loop_args().kernel.observe)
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
