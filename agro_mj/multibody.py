"""The multibody plant: MuJoCo moves the robot, our tyre-soil model pushes its wheels.

MuJoCo's wheel contact is off (``contype=0`` wheel geoms). Every physics step:
``mj_step1`` (positions, velocities) -> for each wheel read centre, spin axis, centre
velocity and spin rate from MjData, query the terrain, run `agro_mj.contact.wheel_contact`
-> write one wrench per wheel body into ``xfrc_applied`` (the force acts at the contact
point; its moment arm about the wheel's centre of mass ``xipos`` is included) -> the
chassis' embedded controllers (wheel-speed PI, brakes, steering lag/rate + Ackermann) write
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
import os

import llvmlite.binding as llvm
import mujoco
import numpy as np
from numba import njit, types

from agro_mj import constants as C
from agro_mj import contact as K
from agro_mj.aero import aero_body, pack_aero
from agro_mj.drive import CP_BF, CP_L, CS_DELTA, ackermann, new_chassis_state, pack_chassis, steering_actuator, wheel_torques
from agro_mj.tyre import MagicFormula
from agro_mj.vehicle import Vehicle
from terrain.heightfield import hf_height_normal
from terrain.mujoco_hfield import add_hfield_to_spec
from terrain.presets import Terrain
from terrain.ruts import RutMap, rut_depth_k, imprint_k
from terrain.soil import N_SOIL_PARAMS
from terrain.soilmap import SoilMap, soilmap_params

# --------------------------------------------------------------------------- libmujoco for numba


def _link_libmujoco() -> None:
    """Make libmujoco's symbols visible to numba-compiled code (resolved by name, so the
    compiled loop can be cached on disk)."""
    folder = os.path.dirname(mujoco.__file__)
    names = sorted(n for n in os.listdir(folder) if n.startswith("libmujoco.so"))
    if not names:
        raise RuntimeError(f"libmujoco shared library not found in {folder}")
    llvm.load_library_permanently(os.path.join(folder, names[-1]))


_link_libmujoco()
# mjModel* and mjData* passed as integers (MjModel._address): same ABI as pointers
_mj_step1 = types.ExternalFunction("mj_step1", types.void(types.intp, types.intp))
_mj_step2 = types.ExternalFunction("mj_step2", types.void(types.intp, types.intp))

# status codes written by the compiled loop
OK, BAD_STATE, BAD_WHEEL = 0, 1, 2
ST_CODE, ST_STEP, ST_WHEEL, ST_BOGGED = 0, 1, 2, 3

# command vector read by the loop
CMD_STEER, CMD_MODE, CMD_OMEGA0 = 0, 1, 2
N_CMD = 6

# per-wheel options: scale of the rolling/compaction resistances (0 switches them off)
OPT_RESIST, OPT_RUTS, OPT_PRESSURE = 0, 1, 2
N_OPT = 3


def build_model(vehicle: Vehicle, terrain: Terrain | None = None, rut_reserve: float = 0.0) -> mujoco.MjModel:
    """The robot's scene with the terrain: a flat field keeps the scene's plane (moved to its
    height), any other becomes a MuJoCo heightfield, so physics, scene and render share the
    ground. ``rut_reserve`` [m] leaves room below the lowest node for ruts."""
    spec = mujoco.MjSpec.from_file(str(vehicle.scene_path))
    if terrain is not None:
        h = terrain.heightfield.heights
        floor = spec.geom(C.FLOOR_GEOM)
        if np.ptp(h) == 0.0 and rut_reserve == 0.0:
            floor.pos = [0.0, 0.0, float(h.flat[0])]
        else:
            material = floor.material
            spec.delete(floor)
            add_hfield_to_spec(spec, terrain.heightfield, name=C.FLOOR_GEOM, z_reserve=rut_reserve, material=material)
    return spec.compile()


class MultibodyPlant:
    """The Hunter SE in MuJoCo with Magic Formula tyres on Bekker soil.

    ``advance(n, steer_cmd, omega_targets, mode)`` runs n physics steps; the result table's
    row comes from `observe`. Tyre forces per wheel are in the ISO-W contact frame.
    """

    name = "multibody"

    def __init__(
        self,
        vehicle: Vehicle,
        terrain: Terrain,
        soil_map: SoilMap,
        dt: float = 1e-3,
        resistances: bool = True,
        ruts: bool = False,
        tyre_pressure: float | None = None,
        wind: tuple[float, float, float] = (0.0, 0.0, 0.0),
    ):
        self.vehicle = vehicle
        self.terrain = terrain
        self.soil_map = soil_map
        self.tyre = MagicFormula.from_tir(vehicle.tyre_path)
        self.ruts = RutMap.like(terrain.heightfield) if ruts else None
        self.model = build_model(vehicle, terrain, rut_reserve=0.3 if ruts else 0.0)
        self.model.opt.timestep = dt
        self.data = mujoco.MjData(self.model)
        self.dt = dt
        m = self.model
        self.chassis = m.body(C.CHASSIS_BODY).id
        self.wheel_body = np.array([m.body(C.WHEEL[w]).id for w in C.WHEELS], dtype=np.int64)
        self.wheel_qadr = np.array([m.jnt_qposadr[m.joint(C.WHEEL[w]).id] for w in C.WHEELS], dtype=np.int64)
        self.wheel_dadr = np.array([m.jnt_dofadr[m.joint(C.WHEEL[w]).id] for w in C.WHEELS], dtype=np.int64)
        self.susp_qadr = np.array([m.jnt_qposadr[m.joint(C.SUSPENSION[w]).id] for w in C.WHEELS], dtype=np.int64)
        self.steer_qadr = np.array([m.jnt_qposadr[m.joint(C.STEER[w]).id] for w in C.FRONT_WHEELS], dtype=np.int64)
        self.act_steer = np.array([m.actuator(C.STEER[w]).id for w in C.FRONT_WHEELS], dtype=np.int64)
        self.act_drive = np.array(
            [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, C.DRIVE_MOTOR[w]) for w in C.WHEELS], dtype=np.int64
        )
        self.act_brake = np.array([m.actuator(C.BRAKE[w]).id for w in C.WHEELS], dtype=np.int64)
        self.accel_adr = m.sensor_adr[m.sensor(C.SENSOR_ACCEL).id]
        self.hf = terrain.heightfield
        self.cp = pack_chassis(vehicle)
        self.cs = new_chassis_state()
        self.cmd = np.zeros(N_CMD)
        self.cstate = np.zeros((4, K.N_STATE))
        self.diag = np.zeros((4, K.N_DIAG))
        self.status = np.zeros(4, dtype=np.int64)
        self.motor = np.zeros(4)
        self.brake = np.zeros(4)
        self.opt = np.array([1.0 if resistances else 0.0, 1.0 if ruts else 0.0, tyre_pressure or 0.0])
        self.soil_buf = np.zeros((4, N_SOIL_PARAMS))
        self.aero = pack_aero(vehicle, resistances)
        self.wind = np.asarray(wind, dtype=float)
        self._rolling_radius = float(self.tyre.effective_radius(float(np.mean(vehicle.static_wheel_loads)), 0.0))
        self.rut_grid = self.ruts.depth if self.ruts is not None else np.zeros((2, 2))
        self.hfield_id = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_HFIELD, C.FLOOR_GEOM)
        self.hfield_dirty = False

    # ------------------------------------------------------------------ state

    def reset(self, x: float = 0.0, y: float = 0.0, yaw: float = 0.0, speed: float = 0.0) -> None:
        """Place the robot at rest-height equilibrium at (x, y) heading ``yaw`` [rad], rolling
        at ``speed`` [m/s]: each corner's tyre deflection and sinkage carry its static load,
        springs at their preload (zero travel)."""
        v, m, d = self.vehicle, self.model, self.data
        mujoco.mj_resetData(m, d)
        self.cs[:] = new_chassis_state()
        self.cstate[:] = 0.0
        self.diag[:] = 0.0
        self.status[:] = 0
        loads = v.static_wheel_loads
        c, s = math.cos(yaw), math.sin(yaw)
        heights = []
        for k in range(4):
            px, py = v.corner_positions[k, 0], v.corner_positions[k, 1]
            wx, wy = x + c * px - s * py, y + s * px + c * py
            ground = hf_height_normal(self.hf.heights, self.hf.meta, wx, wy)[0]
            soil = self.soil_map.soil_at(wx, wy)
            z, rho = K.static_sinkage(self.tyre.packed, soil, loads[k], v.wheel_radius, v.wheel_width)
            heights.append(ground + v.wheel_radius - rho - z)
            self.cstate[k, K.ST_Z] = z
            self.cstate[k, K.ST_ZMAX] = z if speed == 0.0 else 0.0
        z0 = float(np.mean(heights))
        d.qpos[0:3] = (x, y, z0)
        d.qpos[3:7] = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
        d.qvel[0:3] = (speed * c, speed * s, 0.0)
        for k in range(4):
            re = self.tyre.effective_radius(loads[k], speed / v.wheel_radius)
            d.qvel[self.wheel_dadr[k]] = speed / float(re)
        mujoco.mj_forward(m, d)

    def rolling_radius(self) -> float:
        """Effective rolling radius at the mean static load [m] (the chassis' speed scale)."""
        return self._rolling_radius

    @property
    def time(self) -> float:
        return float(self.data.time)

    def advance(self, n: int, steer_cmd: float, omega_targets: np.ndarray, mode: int) -> int:
        """Run n physics steps with the given commands (``mode``: `agro_mj.drive` MODE_*);
        returns the number of steps done (fewer than n when a fault stopped the run: `fault`)."""
        self.cmd[CMD_STEER] = steer_cmd
        self.cmd[CMD_MODE] = mode
        self.cmd[CMD_OMEGA0:CMD_OMEGA0 + 4] = omega_targets
        m, d = self.model, self.data
        sm = self.soil_map
        done = _advance(
            m._address, d._address, n, self.dt,
            d.xpos, d.xmat, d.xipos, d.cvel, d.subtree_com, d.qpos, d.qvel, d.xfrc_applied, d.ctrl,
            self.chassis, self.wheel_body, self.wheel_qadr, self.wheel_dadr,
            self.act_steer, self.act_drive, self.act_brake,
            self.hf.heights, self.hf.meta, sm.table, sm.field, sm.meta, sm.mode_int, self.rut_grid,
            self.tyre.packed, self.vehicle.wheel_radius, self.vehicle.wheel_width, self.opt,
            self.cp, self.cs, self.cmd, self.cstate, self.diag, self.status, self.soil_buf,
            self.motor, self.brake, self.aero, self.wind,
        )
        if self.ruts is not None and done:
            self.hfield_dirty = True
        return done

    @property
    def fault(self) -> str | None:
        """A description of the fault that stopped the last `advance`, or None."""
        code = self.status[ST_CODE]
        if code == OK:
            return None
        what = "state (qpos/qvel)" if code == BAD_STATE else f"wheel {C.WHEELS[self.status[ST_WHEEL]]} force"
        return f"non-finite {what} at t={self.time:.4f} s"

    @property
    def bogged(self) -> list[str]:
        """Wheels sunk deeper than their radius during the last `advance`."""
        return [w for k, w in enumerate(C.WHEELS) if self.status[ST_BOGGED] >> k & 1]

    def sync_hfield(self) -> None:
        """Copy the rutted heightfield into the MuJoCo model (collision and render)."""
        if self.hfield_dirty and self.hfield_id >= 0:
            from terrain.mujoco_hfield import write_hfield_data

            write_hfield_data(self.model, self.hfield_id, self.hf)
            self.hfield_dirty = False

    def observe(self) -> dict[str, float]:
        """The pinned result columns (but ``t``, ``steer``, commands) at the current state."""
        d = self.data
        rot = d.xmat[self.chassis].reshape(3, 3)
        w_body = d.qvel[3:6]
        v_origin = d.qvel[0:3]
        r = d.xipos[self.chassis] - d.xpos[self.chassis]
        v_com = rot.T @ (v_origin + np.cross(rot @ w_body, r))
        acc = d.sensordata[self.accel_adr:self.accel_adr + 3] + rot.T @ self.model.opt.gravity
        roll, pitch, yaw = quat_to_rpy(d.qpos[3:7])
        row = {
            "x": d.xipos[self.chassis, 0], "y": d.xipos[self.chassis, 1], "z": d.xipos[self.chassis, 2],
            "roll": roll, "pitch": pitch, "yaw": yaw,
            "vx": v_com[0], "vy": v_com[1], "vz": v_com[2],
            "wx": w_body[0], "wy": w_body[1], "wz": w_body[2],
            "ax": acc[0], "ay": acc[1], "az": acc[2],
            "delta_fl": d.qpos[self.steer_qadr[0]], "delta_fr": d.qpos[self.steer_qadr[1]],
            "steer": self.cs[CS_DELTA],
        }
        for k, w in enumerate(C.WHEELS):
            g = self.diag[k]
            row[f"fz_{w}"] = g[K.D_FZ]
            row[f"fx_{w}"] = g[K.D_FX]
            row[f"fy_{w}"] = g[K.D_FY]
            row[f"mz_{w}"] = g[K.D_MZ]
            row[f"kappa_{w}"] = g[K.D_KAPPA]
            row[f"alpha_{w}"] = g[K.D_ALPHA]
            row[f"sinkage_{w}"] = g[K.D_SINKAGE]
            row[f"omega_{w}"] = d.qvel[self.wheel_dadr[k]]
            row[f"susp_{w}"] = d.qpos[self.susp_qadr[k]]
            row[f"torque_{w}"] = self.motor[k]
            row[f"brake_{w}"] = self.brake[k]
        return row

    def qpos(self) -> np.ndarray:
        return self.data.qpos.copy()

    def energy(self) -> float:
        """Kinetic + gravitational + suspension spring energy [J] (MuJoCo's energy terms)."""
        m, d = self.model, self.data
        saved = m.opt.enableflags
        m.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
        mujoco.mj_forward(m, d)
        e = float(d.energy[0] + d.energy[1])
        m.opt.enableflags = saved
        return e


def quat_to_rpy(q) -> tuple[float, float, float]:
    """ZYX Tait-Bryan (roll, pitch, yaw) [rad] of a unit quaternion (w, x, y, z)."""
    w, x, y, z = q
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


@njit(cache=True)
def _advance(
    pm, pd, n, dt,
    xpos, xmat, xipos, cvel, subtree_com, qpos, qvel, xfrc, ctrl,
    chassis, wheel_body, wheel_qadr, wheel_dadr, act_steer, act_drive, act_brake,
    H, hmeta, soil_table, soil_field, soil_meta, soil_mode, rut_grid,
    P, r0, b, opt, cp, cs, cmd, cstate, diag, status, soil_buf, motor, brakes, aero, wind,
):
    centre = np.empty(3)
    axis = np.empty(3)
    vel = np.empty(3)
    normal = np.empty(3)
    force = np.empty(3)
    torque = np.empty(3)
    omega_meas = np.empty(4)
    angle = np.empty(4)
    omega_t = cmd[CMD_OMEGA0:CMD_OMEGA0 + 4]
    wrench = np.empty(6)
    status[ST_CODE] = OK
    status[ST_BOGGED] = 0
    root = chassis
    for step in range(n):
        _mj_step1(pm, pd)
        for i in range(qvel.shape[0]):
            if not math.isfinite(qvel[i]):
                status[ST_CODE] = BAD_STATE
                status[ST_STEP] = step
                return step
        for k in range(4):
            bdy = wheel_body[k]
            for i in range(3):
                centre[i] = xpos[bdy, i]
                axis[i] = xmat[bdy, 3 * i + 1]
            rx = centre[0] - subtree_com[root, 0]
            ry = centre[1] - subtree_com[root, 1]
            rz = centre[2] - subtree_com[root, 2]
            wx, wy, wz = cvel[bdy, 0], cvel[bdy, 1], cvel[bdy, 2]
            vel[0] = cvel[bdy, 3] + wy * rz - wz * ry
            vel[1] = cvel[bdy, 4] + wz * rx - wx * rz
            vel[2] = cvel[bdy, 5] + wx * ry - wy * rx
            spin = wx * axis[0] + wy * axis[1] + wz * axis[2]
            h, normal[0], normal[1], normal[2] = hf_height_normal(H, hmeta, centre[0], centre[1])
            soilmap_params(soil_table, soil_field, soil_meta, soil_mode, centre[0], centre[1], soil_buf[k])
            zg = rut_depth_k(rut_grid, hmeta, centre[0], centre[1]) if opt[OPT_RUTS] > 0.0 else 0.0
            K.wheel_contact(P, soil_buf[k], centre, axis, vel, spin, h, normal, r0, b, opt[OPT_PRESSURE],
                            zg, opt[OPT_RESIST], dt, cstate[k], force, torque, diag[k])
            ok = True
            for i in range(3):
                if not (math.isfinite(force[i]) and math.isfinite(torque[i])):
                    ok = False
            if not ok:
                status[ST_CODE] = BAD_WHEEL
                status[ST_STEP] = step
                status[ST_WHEEL] = k
                return step
            for i in range(3):
                xfrc[bdy, i] = force[i]
                xfrc[bdy, 3 + i] = torque[i]
            if diag[k, K.D_SINKAGE] > r0:
                status[ST_BOGGED] |= 1 << k
            if opt[OPT_RUTS] > 0.0 and diag[k, K.D_SINKAGE] > 0.0:
                heading = math.atan2(-axis[0], axis[1])
                imprint_k(H, rut_grid, hmeta, soil_buf[k], centre[0], centre[1], heading,
                          diag[k, K.D_SINKAGE], b, math.sqrt(2.0 * r0 * diag[k, K.D_SINKAGE]))
            omega_meas[k] = qvel[wheel_dadr[k]]
            angle[k] = qpos[wheel_qadr[k]]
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
            xfrc[root, i] = xmat[root, 3 * i] * wrench[0] + xmat[root, 3 * i + 1] * wrench[1] + xmat[root, 3 * i + 2] * wrench[2]
            xfrc[root, 3 + i] = xmat[root, 3 * i] * wrench[3] + xmat[root, 3 * i + 1] * wrench[4] + xmat[root, 3 * i + 2] * wrench[5]
        delta_s = steering_actuator(cp, cs, cmd[CMD_STEER], dt)
        dfl, dfr = ackermann(delta_s, cp[CP_L], cp[CP_BF])
        ctrl[act_steer[0]] = dfl
        ctrl[act_steer[1]] = dfr
        wheel_torques(cp, cs, omega_t, omega_meas, angle, int(cmd[CMD_MODE]), dt, motor, brakes)
        for k in range(4):
            if act_drive[k] >= 0:
                ctrl[act_drive[k]] = motor[k]
            ctrl[act_brake[k]] = brakes[k]
        _mj_step2(pm, pd)
    return n
