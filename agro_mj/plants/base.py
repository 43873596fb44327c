"""What both plants hold around the one wheel-on-ground path (`agro_mj.physics.wheel_ground`).

`TyreSoilPlant` keeps the bundles the compiled loops of both plants read and write: the
ground (terrain, soil map, ruts), the tyres and contact options, the per-wheel contact state
and diagnostics, the chassis controllers and their commands, the aerodynamics and wind, the
fault status. It owns the parts of the interface that do not depend on the mechanics:
`reset` (the settled start), `advance` (commands in), `observation` (named signals out),
`fault`, `bogged`, and the one constructor of both. A plant subclasses it and adds its
mechanics: ``_build`` (its own options, `mechanics_options`), ``_place`` (put the robot in a
settled pose), ``_set_motion``, ``_kinetic_energy``, ``_stop``, ``_restart_clock`` (what
`settle` needs), ``_advance`` (n physics steps), ``observe`` (the row), ``qpos`` and ``qvel``
(MJCF state; names and units in ``state_columns``, `agro_mj.plants.layout.state_columns`),
``energy``.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Mapping

import numpy as np

from agro_mj import constants as C
from agro_mj.physics.aero import pack_aero
from agro_mj.physics.contact import (SOIL_MODELS, ST_DUG, ST_GEOM, ST_JM_X, ST_JM_Y, ST_JR_X, ST_JR_Y, ST_RC, ST_SLIP,
                                     ST_ZMAX)
from agro_mj.physics.drivetrain import MODE_BRAKE, new_chassis_state, pack_chassis
from agro_mj.physics.hitch import HITCH_CLOCK, pack_hitch
from agro_mj.physics.wheel_ground import N_WHEEL_ROW, OPT_PRESSURE, pack_contact, pack_ground, pack_tyres
from agro_mj.plants.chassis_bundles import Actuators, Environment
from agro_mj.plants.initial_pose import InitialPose, settled_pose
from agro_mj.plants.fresh_state import copy_state, restore_state
from agro_mj.plants.parked_soil import parked_shear
from agro_mj.plants.settled_starts import SettledStarts, plant_inputs, start_key
from agro_mj.plants.layout import (BAD_STATE, BAD_WHEEL, CMD_MODE, CMD_SPEED, CMD_STEER, N_CMD, N_OBS, N_STATUS,
                                   N_WARNINGS, O_POS, OBSERVATION_INDEX, OK, PLANT_COLUMNS, PS_BOGGED, PS_CODE,
                                   PS_WHEEL)
from agro_mj.tyre import MagicFormula
from agro_mj.tyre.mirror import mounted_packed
from agro_mj.vehicle import Vehicle
from agro_mj.terrain.presets import Terrain
from agro_mj.terrain.ruts import RutMap
from agro_mj.terrain.soilmap import SoilMap


class Observation(Mapping):
    """A plant's signals by name (`PLANT_COLUMNS`), e.g. ``obs["vx"]``; ``row`` is the packed
    row itself (the plant's buffer: copy it to keep it past the next step)."""

    def __init__(self, row: np.ndarray):
        self.row = row

    def __getitem__(self, name: str) -> float:
        return float(self.row[OBSERVATION_INDEX[name]])

    def __iter__(self):
        return iter(PLANT_COLUMNS)

    def __len__(self) -> int:
        return N_OBS


SETTLE_TIME = 2.0
"""Most simulated time [s] a start settles for before t = 0 (`TyreSoilPlant.settle`)."""
SETTLE_CHUNK = 2e-3
"""Physics time [s] between two looks at the kinetic energy while settling."""
SETTLE_SPEED = 1e-5
"""Speed [m/s] (of the robot's kinetic energy as if all its mass moved at it) below which it is settled..."""
SETTLE_HOLD = 0.05
"""... for this long [s]."""
SETTLE_SLIDE = 0.1
"""Horizontal travel [m] while settling beyond which the robot slid (the ground cannot hold it):
the run then starts from the solved pose."""


class TyreSoilPlant:
    """State shared by the multibody and analytic plants (see the module docstring).

    ``vehicle`` on ``terrain`` with ``soil_map``; ``dt`` physics step [s]; ``resistances``:
    rolling and compaction resistances and aerodynamics on; ``ruts``: the wheels leave ruts
    that later passes meet; ``tyre_pressure`` [Pa] (None: the tyre file's); ``wind`` [m/s],
    world frame; ``speed_control`` and ``torque_split``: the chassis' speed loop
    (`agro_mj.physics.drivetrain`: ``"vehicle"`` with ``"equal"`` or ``"load"`` split,
    or ``"wheel"``), options of both plants (`DRIVE_OPTIONS`); ``slip_point``: where the
    tyre's slips are taken, ``"contact"`` (the contact centre, as the Magic Formula defines
    them) or ``"centre"`` (the wheel centre, the earlier model; `agro_mj.physics.wheel_ground`);
    ``turn_slip``: MF 6.1 turn slip on or off (None: on when the tyre file has the turn-slip
    coefficients); ``soil_model``: the law of a wheel on soil, ``"wong_reece"`` or ``"uniform"``
    (`agro_mj.physics.contact.SOIL_MODELS`); ``hitch``: a drawbar load (pull [N], start [s],
    ramp [s], hitch point in the chassis frame [m]; `agro_mj.physics.hitch`), None: none;
    ``mechanics``: the plant's own options (`mechanics_options`).
    """

    name = ""
    mechanics_options: tuple[str, ...] = ()
    DRIVE_OPTIONS = ("speed_control", "torque_split")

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
        speed_control: str = "vehicle",
        torque_split: str = "equal",
        slip_point: str = "contact",
        turn_slip: bool | None = None,
        soil_model: str = "wong_reece",
        hitch: tuple | None = None,
        **mechanics,
    ):
        if not (dt > 0.0 and math.isfinite(dt)):
            raise ValueError(f"dt = {dt!r} must be a positive number of seconds")
        unknown = sorted(set(mechanics) - set(self.mechanics_options))
        if unknown:
            known = ", ".join(self.mechanics_options) or "none"
            raise ValueError(f"{self.name} plant: unknown option(s) {', '.join(unknown)}; its own options: {known}")
        self.vehicle = vehicle
        self.ground_source = terrain  # the terrain as given (models are cached by it)
        if ruts:  # ruts edit the ground in place: work on this plant's own copy
            terrain = dataclasses.replace(terrain, heightfield=terrain.heightfield.copy())
        self.terrain = terrain
        self.soil_map = soil_map
        self.dt = float(dt)
        self.tyre = self.tyre_source = MagicFormula.shared(vehicle.tyre_path)  # the file's, as read
        if turn_slip is not None:
            if not isinstance(turn_slip, (bool, np.bool_)):
                raise ValueError(f"turn_slip = {turn_slip!r}: must be True, False or None (the tyre file's)")
            self.tyre = self.tyre.with_turn_slip(turn_slip)
        self.ruts = RutMap.like(terrain.heightfield) if ruts else None
        self.hf = terrain.heightfield
        self._rolling_radius = float(self.tyre.effective_radius(float(np.mean(vehicle.static_wheel_loads)), 0.0))
        # the bundles the compiled loops read (arrays shared with the attributes below)
        self.ground = pack_ground(self.hf, soil_map, self.ruts)
        self.ground_pressure = self.tyre.ground_pressure(tyre_pressure)
        self.tyres = pack_tyres(mounted_packed(self.tyre, vehicle.tyre_side), vehicle.wheel_radius,
                                vehicle.wheel_width, resistances, ruts, tyre_pressure, self.ground_pressure,
                                vehicle.static_wheel_loads, slip_point=slip_point, soil_model=soil_model)
        self.soil_model = soil_model
        self.contact = pack_contact()
        self.cstate, self.diag, self.soil_buf = self.contact.state, self.contact.diag, self.contact.soil
        self.cp = pack_chassis(vehicle, self._rolling_radius, speed_control, torque_split)
        self.cs = new_chassis_state()
        self.cmd = np.zeros(N_CMD)
        self.motor = np.zeros(4)
        self.brake = np.zeros(4)
        self.actuators = Actuators(self.cp, self.cs, self.cmd, self.motor, self.brake)
        self.hitch = pack_hitch(*hitch) if hitch is not None else pack_hitch()
        self.environment = Environment(pack_aero(vehicle, resistances), np.asarray(wind, dtype=float), self.hitch)
        self.status = np.zeros(N_STATUS, dtype=np.int64)
        self.warnings = np.zeros(N_WARNINGS, dtype=np.int32)  # MuJoCo's warning counts (none here)
        self.wheel_rows = np.zeros((4, N_WHEEL_ROW))
        self.spin = np.zeros(4)
        self._row = np.zeros(N_OBS)
        self.hfield_dirty = False
        options = {"resistances": resistances, "ruts": ruts, "tyre_pressure": tyre_pressure,
                   "wind": wind, "speed_control": speed_control, "torque_split": torque_split,
                   "slip_point": slip_point, "turn_slip": turn_slip, "soil_model": soil_model, "hitch": hitch,
                   **mechanics}
        self._start_options = None if ruts else options  # ruts change the ground while it settles
        self.settled_starts: SettledStarts | None = None  # shared by a batch's plants (`reset`)
        self._resets = 0
        self._spins: dict = {}  # `_rolling_spin` by speed
        self._build(**mechanics)

    @functools.cached_property
    def start_inputs(self) -> tuple | None:
        """What its settled start depends on besides the start pose (`agro_mj.plants.settled_starts.
        plant_inputs`), found when a batch first asks; None with ruts (they change the ground while
        it settles) or an option that cannot be keyed."""
        if self._start_options is None:
            return None
        return plant_inputs(type(self), self.vehicle, self.ground_source.heightfield, self.soil_map, self.dt,
                            self._sources(), self._start_options)

    def _sources(self) -> tuple:
        """The shared objects the plant was built from (`agro_mj.plants.settled_starts.plant_inputs`)."""
        return (self.tyre_source,)

    def _build(self, **mechanics) -> None:
        raise NotImplementedError

    def rolling_radius(self) -> float:
        """Effective rolling radius at the mean static load [m] (the chassis' speed scale)."""
        return self._rolling_radius

    # ------------------------------------------------------------------ interface

    def reset(self, x: float = 0.0, y: float = 0.0, yaw: float = 0.0, speed: float = 0.0) -> None:
        """Place the robot at rest in static equilibrium on the ground at (x, y) heading ``yaw``
        [rad] (`agro_mj.plants.initial_pose.settled_pose`), let it settle the rest of the way in
        its own physics before t = 0 (`settle`: none of it is logged), then set it rolling at
        ``speed`` [m/s], the wheels spinning at speed / Re.

        With ``settled_starts`` set (a `agro_mj.plants.settled_starts.SettledStarts`), the reset
        takes the settled state a plant of the same `start_key` left there (the same bits its own
        settle would give: the settle starts from nothing the plant kept, so a reset after a run
        settles as a fresh plant's first), or leaves its own for the next one."""
        self._resets += 1
        key = None
        if self.settled_starts is not None and self.start_inputs is not None:
            key = start_key(self.start_inputs, x, y, yaw)
        saved = self.settled_starts.get(key) if key is not None else None
        if saved is not None:
            self._restore_start(saved)
        else:
            self._settle_start(x, y, yaw)
            if key is not None and not self.settle_fault:
                self.settled_starts.put(key, self._start_state())
        if speed != 0.0:
            self.cs[:] = new_chassis_state()
            # rolling onto fresh ground: no sinkage memory, no soil sheared or dug out yet
            for i in (ST_ZMAX, ST_JM_X, ST_JM_Y, ST_JR_X, ST_JR_Y, ST_SLIP, ST_DUG):
                self.cstate[:, i] = 0.0
            rolling = math.copysign(1.0, speed)
            self.cstate[:, ST_RC] = rolling  # rolling: Rc mobilised, the tread's arc shear built up
            self.cstate[:, ST_GEOM] = rolling
            self._set_motion(yaw, speed, self._rolling_spin(speed))
        self.sensor_tap.new_pass()

    def _rolling_spin(self, speed: float) -> np.ndarray:
        """The wheels' spin rates [rad/s] rolling at ``speed`` [m/s] at their static loads: speed /
        Re (kept per speed: a reset at the same speed takes the same numbers)."""
        spin = self._spins.get(speed)
        if spin is None:
            v = self.vehicle
            spin = self._spins[speed] = speed / np.asarray(
                self.tyre.effective_radius(v.static_wheel_loads, speed / v.wheel_radius), dtype=float)
        return spin.copy()

    def _settle_start(self, x: float, y: float, yaw: float) -> None:
        """`reset` up to t = 0: the solved pose, the settle, the clock and the counters restarted."""
        v = self.vehicle
        self.cs[:] = new_chassis_state()
        for a in (self.cstate, self.diag, self.status, self.motor, self.brake):
            a[:] = 0
        self.hitch[HITCH_CLOCK] = 0.0
        pose = settled_pose(v, self.tyre.packed, self.hf, self.soil_map, x, y, yaw, self.ground_pressure,
                            self.tyres.opt[OPT_PRESSURE], SOIL_MODELS[self.soil_model])
        self._put(pose, x, y, yaw)
        self.settle_time, slid = 0.0, 0.0
        if pose.equilibrium:
            placed = self.observe()[O_POS:O_POS + 2].copy()
            with self.sensor_tap.paused():  # the settling steps are not sensed
                self.settle_time = self.settle()
            slid = math.dist(placed, self.observe()[O_POS:O_POS + 2])
        self.start_equilibrium = pose.equilibrium
        self.settle_fault = self.fault  # a fault while settling stops the run (`agro_mj.run.simulation`)
        if not self.settle_fault and (slid > SETTLE_SLIDE or self.status[PS_BOGGED]):
            # no rest in its own physics (it slides, or the soil cannot carry a wheel): the run
            # starts from the solved pose and shows what happens
            self.cs[:] = new_chassis_state()
            self._put(pose, x, y, yaw)
        self._restart_clock()
        self.hitch[HITCH_CLOCK] = 0.0
        kept = (self.diag, self.motor, self.brake) if self.settle_fault else (
            self.diag, self.status, self.motor, self.brake, self.warnings)
        for a in kept:
            a[:] = 0

    def _state_arrays(self) -> tuple:
        """Every array of the shared state that a settle may change (`_start_state`)."""
        return (*self.contact, self.cs, self.status, self.motor, self.brake, self.hitch, self.cmd, self.wheel_rows,
                self.spin, self._row, self.warnings)

    def _start_state(self) -> tuple:
        """A copy of the whole state `_settle_start` leaves (`copy_state`) and the settle's results."""
        return copy_state(self), (self.settle_time, self.start_equilibrium, self.settle_fault)

    def _restore_start(self, state) -> None:
        """Back to a `_start_state` copy of a plant of the same `start_key`."""
        copied, (self.settle_time, self.start_equilibrium, self.settle_fault) = state
        restore_state(self, copied)

    def _mechanics_state(self):
        """A copy of the plant's own mechanics' state (`_restore_mechanics` takes it back)."""
        raise NotImplementedError

    def _restore_mechanics(self, state) -> None:
        raise NotImplementedError

    def _put(self, pose: InitialPose, x: float, y: float, yaw: float) -> None:
        """The robot at rest in ``pose``: its soil's memory at the pose's sinkage and (Wong–Reece)
        its soil already carrying the weight along the slope (`parked_shear`)."""
        self.cstate[:] = 0.0
        self.cstate[:, ST_ZMAX] = pose.sinkage
        if self.soil_model == "wong_reece":
            parked_shear(self.cstate, self.vehicle, pose, self.hf, self.soil_map, x, y, yaw, self.ground_pressure)
        self._place(pose, x, y, yaw, 0.0, np.zeros(4))

    def settle(self) -> float:
        """Let the robot, placed at rest, settle into its own physics' static equilibrium,
        brakes on: kinetic damping (every velocity zeroed each time the kinetic energy passes
        a peak: dynamic relaxation to a static equilibrium), over chunks of `SETTLE_CHUNK`,
        until the kinetic energy stays below that of the robot moving at `SETTLE_SPEED` for
        `SETTLE_HOLD`, or `SETTLE_TIME` has passed; it stops early at a fault (`fault`) or a
        wheel the soil cannot carry (`bogged`: the run reports it). Returns the simulated
        settling time [s] (the caller restarts the clock)."""
        chunk = max(int(round(SETTLE_CHUNK / self.dt)), 1)
        chunks = int(round(SETTLE_TIME / (chunk * self.dt)))
        hold = max(int(round(SETTLE_HOLD / (chunk * self.dt))), 1)
        quiet_energy = 0.5 * self.vehicle.mass * SETTLE_SPEED ** 2
        last, rising, quiet, steps = 0.0, False, 0, 0
        for _ in range(chunks):
            done = self._settle_steps(chunk)
            steps += done
            if done < chunk or self.status[PS_BOGGED]:
                break
            energy = self._kinetic_energy()
            if energy < last and rising:
                self._stop()
                energy, rising = 0.0, False
            else:
                rising = energy > last
            last = energy
            quiet = quiet + 1 if energy < quiet_energy else 0
            if quiet >= hold:
                break
        self._stop()
        return steps * self.dt

    def _place(self, pose: InitialPose, x: float, y: float, yaw: float, speed: float, spin: np.ndarray) -> None:
        raise NotImplementedError

    def _set_motion(self, yaw: float, speed: float, spin: np.ndarray) -> None:
        """Set the robot rolling at ``speed`` [m/s] along ``yaw``, the wheels at ``spin`` [rad/s]."""
        raise NotImplementedError

    def _kinetic_energy(self) -> float:
        """The kinetic energy [J] (or a quadratic form as large): what `settle` damps."""
        raise NotImplementedError

    def _stop(self) -> None:
        """Every velocity to zero (the positions, the tyres' and soil's states kept)."""
        raise NotImplementedError

    def _restart_clock(self) -> None:
        """Time back to 0 (after `settle`)."""
        raise NotImplementedError

    def _settle_steps(self, n: int) -> int:
        """n physics steps at rest, brakes on (`settle`); the steps done."""
        return self.advance(n, 0.0, 0.0, MODE_BRAKE)

    def advance(self, n: int, steer_cmd: float, speed_cmd: float, mode: int) -> int:
        """Run n physics steps (one control period) with the steering command delta_s [rad],
        the speed command [m/s] (the speed loop's targets follow from it and the actuated
        delta_s at the period's start) and ``mode`` (`agro_mj.physics.drivetrain` MODE_*).
        Returns the number of steps done (fewer than n when a fault stopped the run: `fault`)."""
        self.cmd[CMD_STEER] = steer_cmd
        self.cmd[CMD_MODE] = mode
        self.cmd[CMD_SPEED] = speed_cmd
        done = self._advance(n)
        if self.ruts is not None and done:
            self.hfield_dirty = True
        return done

    def _advance(self, n: int) -> int:
        raise NotImplementedError

    def observe(self) -> np.ndarray:
        raise NotImplementedError

    def observation(self) -> Observation:
        """The plant's signals at the current state by name: ``plant.observation()["vx"]``."""
        return Observation(self.observe())

    @property
    def time(self) -> float:
        raise NotImplementedError

    @property
    def fault(self) -> str | None:
        """A description of the fault that stopped the last `advance`, or None."""
        code = self.status[PS_CODE]
        if code == OK:
            return None
        if code == BAD_WHEEL:
            return f"non-finite wheel {C.WHEELS[self.status[PS_WHEEL]]} force at t={self.time:.4f} s"
        if code == BAD_STATE:
            return f"non-finite state ({self._bad_state()}) at t={self.time:.4f} s"
        return f"fault code {code} at t={self.time:.4f} s"

    def _bad_state(self) -> str:
        """Which state turned non-finite (after a ``BAD_STATE`` fault)."""
        raise NotImplementedError

    @property
    def bogged(self) -> list[str]:
        """Wheels sunk deeper than their radius during the last ``advance``."""
        mask = int(self.status[PS_BOGGED])
        return [w for k, w in enumerate(C.WHEELS) if mask >> k & 1] if mask else []
