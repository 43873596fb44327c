"""Build a `Vehicle` from a ``vehicle.toml`` and the MJCF it names, in readable steps:
read the toml, compile the MJCF, take mass properties from the compiled model at design
ride height, read each section (suspension, steering, aero, drive), check, freeze."""

from __future__ import annotations

import hashlib
import math
from functools import lru_cache
from pathlib import Path

import mujoco
import numpy as np

from agro_mj import constants as C
from agro_mj.models_path import models_dir
from agro_mj.vehicle.errors import UnknownVehicleError, VehicleError
from agro_mj.vehicle.mass_properties import DesignPose, mass_properties
from agro_mj.vehicle.schema import Aero, Drive, Steering, Suspension, Vehicle
from agro_mj.vehicle.sensor_toml import derived_defaults, read_sensors
from agro_mj.vehicle.toml_fields import TomlFields
from agro_mj.vehicle.validation import (check_driven_wheels, check_envelope, check_geometry, check_motor_limits,
                                       check_tyre, compile_model, freeze)


def known_vehicles() -> list[str]:
    """Names of the robots shipped in ``models/``."""
    return sorted(p.parent.name for p in models_dir().glob("*/vehicle.toml"))


def load(name: str = C.DEFAULT_VEHICLE) -> Vehicle:
    """Load a shipped robot by name (``hunter_se_paper``, ``hunter_se``) or a ``vehicle.toml`` path
    (read once per process while its folder's files are unchanged: the same `Vehicle` object).
    Raises `VehicleError` (a ``ValueError``) naming the file and the field: an unknown name, a
    path that is no regular file, a misspelt or missing field, a tyre whose load range is
    empty (`check_tyre`), a centre of mass outside the robot's envelope."""
    if not isinstance(name, (str, Path)):
        raise VehicleError(f"vehicle = {name!r}: not a robot name or a vehicle.toml path; known vehicles: "
                           f"{', '.join(known_vehicles())}")
    path = Path(name)
    if path.suffix == ".toml":
        from agro_mj.terrain.input_files import InputFileError, input_file  # (the numerical stack: on use)

        try:
            toml_path = input_file(path, "vehicle")
        except InputFileError as exc:
            raise VehicleError(str(exc)) from exc
    else:
        toml_path = models_dir() / name / "vehicle.toml"
        if not toml_path.is_file():
            raise UnknownVehicleError(
                f"unknown vehicle {name!r}; known vehicles: {', '.join(known_vehicles())}"
            )
    return _load_cached(str(toml_path.resolve()), folder_version(toml_path.parent, (".toml", ".xml", ".tir")))


def folder_version(folder: Path, suffixes: tuple[str, ...]) -> str:
    """A digest of the files in ``folder`` ending in one of ``suffixes`` (names and contents,
    `agro_mj.terrain.input_files.content_digest`): what a cached vehicle or model is keyed by,
    so an edited file is read afresh."""
    from agro_mj.terrain.input_files import content_digest

    h = hashlib.sha1()
    for p in sorted(Path(folder).iterdir()):
        if p.suffix in suffixes and p.is_file():
            h.update(p.name.encode())
            h.update(content_digest(p, "vehicle", None).encode())
    return h.hexdigest()


@lru_cache(maxsize=16)
def _load_cached(toml_path: str, version: str) -> Vehicle:
    """`load_toml`, once per file version (a `Vehicle` is frozen, its arrays read-only)."""
    return load_toml(Path(toml_path))


def load_toml(toml_path: Path) -> Vehicle:
    """Build a `Vehicle` from a ``vehicle.toml`` and the MJCF it names."""
    fields = TomlFields.read(Path(toml_path))
    mjcf_path = fields.model_file("model.mjcf")
    scene_path = fields.model_file("model.scene")
    tyre_path = fields.model_file("model.tyre")
    check_tyre(tyre_path, f"{fields.path}: field 'model.tyre'")
    model = compile_model(mjcf_path)
    mass = mass_properties(model, DesignPose.of(model))
    suspension = read_suspension(fields, model)
    steering = read_steering(fields, model)
    aero = read_aero(fields)
    drive = read_drive(fields, model, mjcf_path)
    height = fields.positive("dimensions.height")
    site = model.site(C.IMU_SITE).pos if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, C.IMU_SITE) >= 0 \
        else mass["chassis_com"]
    sensors = read_sensors(fields.path, fields.doc, derived_defaults(site, height, mass["chassis_z0"]))
    fields.read_fields.add("sensors")  # read_sensors refuses its unknown keys itself
    vehicle = Vehicle(
        name=fields.string("model.name"),
        mjcf_path=mjcf_path,
        scene_path=scene_path,
        toml_path=fields.path,
        tyre_path=tyre_path,
        tyre_side=read_tyre_side(fields, tyre_path),
        length=fields.positive("dimensions.length"),
        width=fields.positive("dimensions.width"),
        height=height,
        **mass,
        steering=steering,
        suspension=suspension,
        aero=aero,
        drive=drive,
        sensors=sensors,
    )
    fields.check_unknown()
    check_geometry(vehicle, fields.path)
    check_envelope(vehicle, fields.path)
    return freeze(vehicle)


def read_tyre_side(fields: TomlFields, tyre_path: Path) -> str:
    """``[model] tyre_side``, the side the tyre file was measured on, which must agree with the
    file's TYRESIDE; without it (a vehicle.toml written before the field existed), TYRESIDE."""
    from agro_mj.tyre.mirror import SIDES, measured_side  # (the numerical stack: on use)
    from agro_mj.tyre.tir import TirError, read_tir

    try:
        file_side = measured_side(read_tir(tyre_path))
    except TirError as exc:
        raise VehicleError(f"{fields.path}: field 'model.tyre': {exc}") from exc
    model = fields.doc.get("model")
    if not (isinstance(model, dict) and "tyre_side" in model):
        if file_side is None:
            raise VehicleError(f"{fields.path}: missing field 'model.tyre_side' and {tyre_path.name} has no "
                               "TYRESIDE: say which side of the vehicle the tyre was measured on ('left' or 'right')")
        return file_side
    side = fields.string("model.tyre_side")
    if side not in SIDES:
        raise VehicleError(f"{fields.path}: field 'model.tyre_side' = {side!r} must be 'left' or 'right'")
    if file_side is not None and side != file_side:
        raise VehicleError(f"{fields.path}: field 'model.tyre_side' = {side!r} contradicts TYRESIDE = "
                           f"{file_side.upper()!r} in {tyre_path.name}")
    return side


def read_suspension(fields: TomlFields, model: mujoco.MjModel) -> Suspension:
    """Springs, dampers and travel from the MJCF slide joints; camber law from ``[suspension]``."""
    joints = [model.joint(C.SUSPENSION[w]) for w in C.WHEELS]
    ranges = np.array([model.jnt_range[j.id] for j in joints])
    return Suspension(
        stiffness=np.array([model.jnt_stiffness[j.id] for j in joints], dtype=float),
        damping=model.dof_damping[[model.jnt_dofadr[j.id] for j in joints]].copy(),
        springref=model.qpos_spring[[model.jnt_qposadr[j.id] for j in joints]].copy(),
        travel_min=ranges[:, 0].copy(),
        travel_max=ranges[:, 1].copy(),
        bump_stop_stiffness=fields.positive("suspension.bump_stop_stiffness"),
        camber_static=np.radians(fields.per_axle("suspension.camber_static_deg")),
        camber_per_travel=fields.per_axle("suspension.camber_per_travel"),
        camber_per_steer=fields.per_axle("suspension.camber_per_steer"),
        travel_per_steer=fields.per_axle("suspension.travel_per_steer"),
    )


def read_steering(fields: TomlFields, model: mujoco.MjModel) -> Steering:
    """Ackermann geometry and actuator from ``[steering]``; servo gains from the MJCF actuator."""
    servo = model.actuator(C.STEER["fl"])
    return Steering(
        kingpin_track=fields.positive("steering.kingpin_track"),
        max_inner_angle=math.radians(fields.positive("steering.max_inner_angle_deg")),
        lag=fields.positive("steering.lag"),
        rate_limit=math.radians(fields.positive("steering.rate_limit_deg_s")),
        servo_kp=float(servo.gainprm[0]),
        servo_kv=float(-servo.biasprm[2]),
    )


def read_aero(fields: TomlFields) -> Aero:
    """Coefficients and air state of ``[aero]`` (paper Eqs. 33-35)."""
    return Aero(
        cd=fields.number("aero.cd"),
        cs=fields.number("aero.cs"),
        cl=fields.number("aero.cl"),
        c_roll=fields.number("aero.c_roll"),
        c_pitch=fields.number("aero.c_pitch"),
        c_yaw=fields.number("aero.c_yaw"),
        frontal_area=fields.positive("aero.frontal_area"),
        air_pressure=fields.positive("aero.air_pressure"),
        air_temperature=fields.positive("aero.air_temperature"),
        gas_constant=fields.positive("aero.gas_constant"),
    )


def read_drive(fields: TomlFields, model: mujoco.MjModel, mjcf_path: Path) -> Drive:
    """Motors, wheel-speed controller and brakes of ``[drive]``, checked against the MJCF motors."""
    driven_names = fields.value("drive.driven_wheels", list)
    check_driven_wheels(driven_names, model, fields.path, mjcf_path)
    drive = Drive(
        driven=tuple(w in driven_names for w in C.WHEELS),
        max_torque=fields.positive("drive.max_torque"),
        max_power=fields.positive("drive.max_power"),
        max_speed=fields.positive("drive.max_speed"),
        speed_kp=fields.positive("drive.speed_kp"),
        speed_ki=fields.nonnegative("drive.speed_ki"),
        brake_torque=fields.positive("drive.brake_torque"),
    )
    check_motor_limits(drive, model, fields.path, mjcf_path)
    return drive
