"""Checks that a vehicle definition is usable, run before any simulation starts."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import mujoco
import numpy as np

from agro_mj import constants as C
from agro_mj.vehicle.errors import VehicleError
from agro_mj.vehicle.schema import Drive, Vehicle


def compile_model(mjcf_path: Path) -> mujoco.MjModel:
    """Compile the MJCF and check it has the bodies of `agro_mj.constants`, each with a mass."""
    try:
        model = mujoco.MjModel.from_xml_path(str(mjcf_path))
    except ValueError as exc:
        raise VehicleError(f"{mjcf_path}: MuJoCo cannot compile it: {exc}") from exc
    for body in (C.CHASSIS_BODY, *C.SUSPENSION.values(), *C.WHEEL.values()):
        if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, body) < 0:
            raise VehicleError(f"{mjcf_path}: body {body!r} missing (see agro_mj.constants)")
    for b in range(1, model.nbody):
        m = model.body_mass[b]
        if not np.isfinite(m) or m <= 0.0:
            raise VehicleError(f"{mjcf_path}: body {model.body(b).name!r}: mass {m} must be positive")
    return model


def check_driven_wheels(names: list, model: mujoco.MjModel, toml_path: Path, mjcf_path: Path) -> None:
    """Every name in ``drive.driven_wheels`` is a wheel with a motor in the MJCF."""
    for w in names:
        if w not in C.WHEELS:
            raise VehicleError(f"{toml_path}: field 'drive.driven_wheels': unknown wheel {w!r} (use {C.WHEELS})")
        if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, C.DRIVE_MOTOR[w]) < 0:
            raise VehicleError(
                f"{toml_path}: field 'drive.driven_wheels': {w!r} has no motor {C.DRIVE_MOTOR[w]!r} in {mjcf_path.name}"
            )


def check_motor_limits(drive: Drive, model: mujoco.MjModel, toml_path: Path, mjcf_path: Path) -> None:
    """``drive.max_torque`` fits each driven motor's ``ctrlrange`` in the MJCF."""
    for w, driven in zip(C.WHEELS, drive.driven):
        if not driven:
            continue
        limit = model.actuator(C.DRIVE_MOTOR[w]).ctrlrange[1]
        if drive.max_torque > limit + 1e-12:
            raise VehicleError(
                f"{toml_path}: field 'drive.max_torque' = {drive.max_torque} exceeds motor "
                f"{C.DRIVE_MOTOR[w]!r} ctrlrange {limit} in {mjcf_path.name}"
            )


def check_geometry(v: Vehicle, path: Path) -> None:
    """Tracks plus wheel width fit the chassis width, the kingpins too, the wheelbase its length."""
    for axle, track in (("front", v.track_front), ("rear", v.track_rear)):
        needed = track + v.wheel_width
        if needed > v.width + 1e-9:
            raise VehicleError(
                f"{path}: field 'dimensions.width' = {v.width}: the {axle} track {track:.3f} m plus "
                f"the wheel width {v.wheel_width:.3f} m ({needed:.3f} m) does not fit the chassis"
            )
    if v.steering.kingpin_track > v.width:
        raise VehicleError(
            f"{path}: field 'steering.kingpin_track' = {v.steering.kingpin_track} is wider than "
            f"the chassis ({v.width} m)"
        )
    if v.wheelbase <= 0.0 or v.wheelbase > v.length:
        raise VehicleError(f"{path}: wheelbase {v.wheelbase:.3f} m does not fit 'dimensions.length' = {v.length}")


def check_tyre(tyre_path: Path, where: str):
    """The parsed tyre file (`agro_mj.tyre.TirFile`), refused (`VehicleError` prefixed by
    ``where``, the field that names it) unless it reads and its sizes, nominal load and
    validity ranges are usable: UNLOADED_RADIUS, WIDTH, FNOMIN, LONGVL > 0, FZMIN < FZMAX
    (`agro_mj.tyre.probe.check_ranges`, the check the plants' tyre makes)."""
    from agro_mj.tyre.packing import pack
    from agro_mj.tyre.probe import check_ranges
    from agro_mj.tyre.tir import TirError, read_tir

    try:
        tir = read_tir(tyre_path)
        check_ranges(tir, pack(tir))
    except TirError as exc:
        raise VehicleError(f"{where}: {exc}") from exc
    return tir


def check_envelope(v: Vehicle, path: Path) -> None:
    """The centre of mass lies inside the robot: above the ground and below the envelope's
    height, between the axles (both static axle loads positive) and within half the width."""
    h = v.cog_height
    if not 0.0 < h < v.height:
        raise VehicleError(f"{path}: field 'dimensions.height' = {v.height}: the centre of mass is {h:.4g} m above "
                           f"the ground, outside the envelope (0 < height of the centre of mass < {v.height:g} m)")
    if not (v.lf > 0.0 and v.lr > 0.0):
        raise VehicleError(f"{path}: the centre of mass is {v.lf:.4g} m behind the front axle and {v.lr:.4g} m ahead "
                           f"of the rear axle: it must lie between the axles (wheelbase {v.wheelbase:.4g} m) so that "
                           "both axles carry load")
    if abs(v.com[1]) >= 0.5 * v.width:
        raise VehicleError(f"{path}: field 'dimensions.width' = {v.width}: the centre of mass is {v.com[1]:+.4g} m to "
                           f"the side, outside the envelope (|y| < {0.5 * v.width:g} m)")


def freeze(v: Vehicle) -> Vehicle:
    """Make every array of the (frozen) dataclass tree read-only."""

    def walk(obj):
        for f in dataclasses.fields(obj):
            value = getattr(obj, f.name)
            if isinstance(value, np.ndarray):
                value.setflags(write=False)
            elif dataclasses.is_dataclass(value):
                walk(value)

    walk(v)
    return v
