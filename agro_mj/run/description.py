"""The resolved description of one run: `describe(...) -> RunDescription`.

A run is described once, from the scenario, the vehicle, the terrain, the soil, the plant
options and the overrides, with every default resolved (the scenario's real speed, duration,
start pose, terrain and soil). The same frozen object is then handed to `agro_mj.simulate`,
`agro_mj.run.compare.compare`, `agro_mj.sweep.sweep` (built in the worker) and
``agro_mj.viz.playback.play``; `RunDescription.to_json` is what a run's ``run.json`` sidecar holds
(``Result.meta["run"]``).

    >>> from agro_mj.run.description import describe
    >>> run = describe("dlc", soil="sandy_loam", speed=2.5)                 # doctest: +SKIP
    >>> run.speed, run.duration, run.terrain_name                          # doctest: +SKIP
    (2.5, 10.0, 'flat')
    >>> agro_mj.simulate(run.for_plant("analytic", {"integrator": "rk45"}))  # doctest: +SKIP

Plant options are the keyword options of the plant's constructor that the run does not set
itself (both plants: ``speed_control``, ``torque_split``; analytic: ``integrator``,
``camber``, ``effects``);
``plant_edit(plant)`` is a measurement hook called on each new plant before the run (the
effect budget switches effects off in the multibody plant's MjModel with it).

``tyre_pressure`` [Pa] is a run value (a scenario parameter common to every scenario, so
``--set tyre_pressure=2.4e5`` and sweeps reach it): it goes to both plants' Magic Formula
(MF 6.1 pressure terms); None keeps the tyre file's INFLPRES. Values outside the file's
PRESMIN..PRESMAX are refused (the kernel would clip them silently).

``slip_point`` (``"contact"``, default, or ``"centre"``) and ``turn_slip`` are run values
too (``--set slip_point=centre --set turn_slip=off`` is the tyre model before the contact
centre and turn slip were added): where both plants take the tyre's slips
(`agro_mj.physics.wheel_ground`), and MF 6.1 turn slip on or off. ``turn_slip="auto"``
resolves to the tyre file's (on when it has the turn-slip coefficients); "on" for a file
without them is refused, naming the missing keys. ``soil_model`` (``"wong_reece"``, default,
or ``"uniform"``, `agro_mj.physics.contact.SOIL_MODELS`) is the law of a wheel on soil.

Bad input is refused here, before any work, with `agro_mj.checks.InputError` (the scenario's
parameters by their tables, `agro_mj.scenarios.parameters`): ``dt`` within `MIN_DT`..`MAX_DT`,
``output_rate`` dividing the physics rate (when it is not given, `default_output_rate` picks
one that does, so every ``dt`` of the range can be used), at most `agro_mj.scenarios.MAX_DURATION` of
simulated time and `MAX_ROWS` rows per run.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import MappingProxyType
from collections.abc import Callable, Mapping

from agro_mj import constants as C
from agro_mj import scenarios
from agro_mj.checks import InputError, number
from agro_mj.plants import registry
from agro_mj.run_values import check as check_run_value
from agro_mj.scenarios import MAX_DURATION
from agro_mj.run.sensor_run import resolve_sensors
from agro_mj.vehicle import Vehicle, load
from agro_mj.vehicle.sensor_spec import SensorSuite
from agro_mj.run.ground import resolve_ground, scenario_ground
from agro_mj.run.terrain_files import split_terrain_options
from agro_mj.terrain.presets import Terrain, is_file_terrain
from agro_mj.terrain.soil import Soil
from agro_mj.terrain.soilmap import SoilMap

RUN_SET_OPTIONS = ("vehicle", "terrain", "soil_map", "dt", "resistances", "ruts", "tyre_pressure", "wind",
                   "slip_point", "turn_slip", "soil_model", "hitch")
"""Plant constructor arguments the description sets itself (never plant options)."""


MIN_DT, MAX_DT = C.MIN_DT, C.MAX_DT
"""Physics step range [s]."""
MAX_ROWS = 1_000_000
"""Rows one run's table may hold, all passes (`MAX_DURATION` at the default 100 Hz is 360 001)."""
BYTES_PER_ROW = 8 * 90
"""Memory of one row [B]: the signals, the commands and the MJCF pose, float64."""


@dataclass(frozen=True)
class RunDescription:
    """One run with every value resolved (build it with `describe`).

    ``speed`` is the target speed the command source drives at, ``speed0`` the initial speed
    [m/s]; ``start`` = (x0 [m], y0 [m], yaw0 [rad]) of the reference point; ``duration`` per
    pass [s]; ``dt`` physics step [s]; ``output_rate`` rows per second [Hz]; ``wind`` world
    velocity [m/s]; ``tyre_pressure`` [Pa] (None: the tyre file's INFLPRES); ``slip_point``
    where the tyre slips are taken; ``turn_slip`` MF 6.1 turn slip on (resolved); ``params`` the
    scenario's resolved parameters. ``driver`` is the scenario's command source as built,
    never run: each run drives a fresh copy (`new_driver`)."""

    scenario: str
    model: str
    vehicle: Vehicle = field(repr=False)
    terrain: Terrain = field(repr=False)
    soil_map: SoilMap = field(repr=False)
    terrain_name: str
    terrain_args: Mapping
    terrain_seed: int | None
    speed: float
    speed0: float
    start: tuple[float, float, float]
    duration: float
    passes: int
    dt: float
    output_rate: float
    resistances: bool
    ruts: bool
    wind: tuple[float, float, float]
    tyre_pressure: float | None
    slip_point: str
    turn_slip: bool
    params: Mapping
    course: dict | None = field(repr=False)
    driver: Callable = field(repr=False)
    plant_options: Mapping = field(default_factory=lambda: MappingProxyType({}))
    plant_edit: Callable | None = None
    soil_model: str = "wong_reece"
    hitch: tuple | None = None
    sensors: SensorSuite | None = field(default=None, repr=False)

    @property
    def soil(self) -> str:
        """The soil's name, or ``"map"`` for a soil map of several soils."""
        return self.soil_map.soils[0].name if len(self.soil_map.soils) == 1 else "map"

    @property
    def terrain_file(self) -> str | None:
        """The heightfield file the terrain was read from (absolute), or None."""
        source = self.terrain.heightfield.source
        return str(Path(source).resolve()) if source and is_file_terrain(source) and Path(source).is_file() else None

    @property
    def substeps(self) -> int:
        """Physics steps per output row."""
        return int(round(1.0 / (self.output_rate * self.dt)))

    @property
    def rows(self) -> int:
        """Output rows per pass, after the first."""
        return int(round(self.duration * self.output_rate))

    def new_driver(self) -> Callable:
        """A fresh copy of the scenario's command source (drivers keep state as they run)."""
        return copy.deepcopy(self.driver)

    def plant_kwargs(self) -> dict:
        """The keyword options of the plant's constructor (besides vehicle, terrain, soil map, dt)."""
        return {"resistances": self.resistances, "ruts": self.ruts, "tyre_pressure": self.tyre_pressure,
                "wind": self.wind, "slip_point": self.slip_point, "turn_slip": self.turn_slip,
                "soil_model": self.soil_model, "hitch": self.hitch, **self.plant_options}

    def for_plant(self, model: str, plant_options: Mapping | None = None,
                  plant_edit: Callable | None = None) -> RunDescription:
        """The same run on plant ``model``, with ``plant_options`` and ``plant_edit`` (checked).
        This description's drive options (``speed_control``, ``torque_split``: options of both
        plants) go with it to any plant unless ``plant_options`` sets them; its other options
        and its edit are kept only when ``model`` is its own."""
        same = model == self.model
        drive = {k: v for k, v in self.plant_options.items() if k in plant_class(model).DRIVE_OPTIONS}
        own = {k: v for k, v in self.plant_options.items() if k not in drive}
        options = {**drive, **(plant_options if plant_options is not None else (own if same else {}))}
        edit = plant_edit if plant_edit is not None else (self.plant_edit if same else None)
        options = _check_plant_options(model, options)
        resolve_sensors(self.vehicle, self.sensors, self.dt, model, options)
        return replace(self, model=_check_model(model), plant_options=options, plant_edit=edit)

    def with_dt(self, dt: float) -> RunDescription:
        """The same run with physics step ``dt`` [s] (checked against the output rate)."""
        _check_rates(dt, self.output_rate)
        resolve_sensors(self.vehicle, self.sensors, float(dt), self.model, self.plant_options)
        return replace(self, dt=float(dt))

    def resolved_params(self) -> dict:
        """The scenario's parameters with the values the run really uses (``speed``,
        ``duration``, ``terrain``, ``soil`` and ``tyre_pressure`` [Pa], the tyre file's
        INFLPRES when not given) instead of None, and ``turn_slip`` as resolved ("on" or "off")."""
        pressure = self.tyre_pressure if self.tyre_pressure is not None else _inflation_pressure(self.vehicle)
        return {**self.params, "speed": self.speed, "duration": self.duration, "terrain": self.terrain_name,
                "soil": self.soil, "tyre_pressure": pressure, "turn_slip": "on" if self.turn_slip else "off"}

    def to_json(self) -> dict:
        """The description as a JSON-serialisable dict (what ``run.json`` holds under ``run``)."""
        return {
            "scenario": self.scenario, "model": self.model,
            "vehicle": self.vehicle.name, "vehicle_file": str(self.vehicle.toml_path),
            "terrain": self.terrain_name, "terrain_args": _plain(self.terrain_args), "terrain_seed": self.terrain_seed,
            "terrain_file": self.terrain_file,
            "georeference": None if self.terrain.georeference is None else self.terrain.georeference.as_dict(),
            "soil": self.soil, "soils": [s.name for s in self.soil_map.soils],
            "speed": self.speed, "speed0": self.speed0, "start": list(self.start), "duration": self.duration,
            "passes": self.passes, "dt": self.dt, "output_rate": self.output_rate,
            "resistances": self.resistances, "ruts": self.ruts, "wind": list(self.wind),
            "tyre_pressure": self.tyre_pressure, "slip_point": self.slip_point, "turn_slip": self.turn_slip,
            "soil_model": self.soil_model, "hitch": _plain(self.hitch),
            "params": _plain(self.resolved_params()),
            "plant_options": _plain(self.plant_options),
            "plant_edit": None if self.plant_edit is None else getattr(self.plant_edit, "__name__",
                                                                       repr(self.plant_edit)),
            "driver": type(self.driver).__name__,
        } | ({} if self.sensors is None else {"sensors": self.sensors.to_json()})


def describe(
    scenario: str,
    model: str = "multibody",
    vehicle: str | Vehicle = C.DEFAULT_VEHICLE,
    terrain: str | Terrain | None = None,
    soil: str | Soil | None = None,
    speed: float | None = None,
    duration: float | None = None,
    dt: float = 1e-3,
    output_rate: float | None = None,
    plant_options: Mapping | None = None,
    plant_edit: Callable | None = None,
    terrain_seed: int | None = None,
    terrain_options: Mapping | None = None,
    sensors=False,
    **params,
) -> RunDescription:
    """Resolve one run; refuse bad input before any work (the message names the option).

    Arguments as `agro_mj.simulate`; ``plant_options``: keyword options of the plant
    (module docstring); ``plant_edit(plant)``: called on each new plant; ``terrain_seed``:
    generate the scenario's (or ``terrain``'s) random terrain with this seed;
    ``terrain_options``: the options of a terrain file (`agro_mj.run.terrain_files`: a
    GeoTIFF's ``resolution``, ``window``, ``nodata``, ``soil_map`` ...; also as ``terrain_<option>``
    parameters, as ``--set terrain_resolution=0.25`` gives them); ``sensors``: the robot's
    sensors on (True, a `SensorSuite` or overrides of its keys:
    `agro_mj.run.sensor_run.resolve_sensors`); ``params``: the scenario's parameters
    (``agro-mj run --list``; values may be strings, as ``--set`` gives).
    """
    params, file_options = split_terrain_options(params, terrain_options)
    model = _check_model(model)
    options = _check_plant_options(model, plant_options or {})
    output_rate = default_output_rate(dt) if output_rate is None else output_rate
    _check_rates(dt, output_rate)
    _check_kinds(vehicle, terrain, soil)
    v = vehicle if isinstance(vehicle, Vehicle) else load(vehicle)
    suite = resolve_sensors(v, sensors, float(dt), model, options)
    params = scenarios.resolve(scenario, {"speed": speed, "duration": duration, **params}, scenarios.Limits.of(v))
    setup = scenarios.build(scenario, v, params)
    duration = float(setup.duration if params["duration"] is None else params["duration"])
    passes = int(setup.passes)
    _check_size(duration, passes, float(output_rate))
    turn_slip = _resolve_turn_slip(v, params["turn_slip"])
    ground, soil_map, name, args = resolve_ground(scenario_ground(setup, params), terrain, soil, terrain_seed,
                                                  file_options)
    return RunDescription(
        scenario=scenario, model=model, vehicle=v, terrain=ground, soil_map=soil_map, terrain_name=name,
        terrain_args=MappingProxyType(dict(args)), terrain_seed=None if terrain_seed is None else int(terrain_seed),
        speed=float(setup.speed), speed0=float(setup.speed0), start=(float(setup.x0), float(setup.y0),
                                                                     float(setup.yaw0)),
        duration=duration, passes=passes, dt=float(dt), output_rate=float(output_rate),
        resistances=bool(params["resistances"]), ruts=bool(setup.ruts),
        wind=(float(params["wind_x"]), float(params["wind_y"]), 0.0),
        tyre_pressure=params["tyre_pressure"], slip_point=str(params["slip_point"]), turn_slip=turn_slip,
        params=MappingProxyType(dict(params)), course=setup.course,
        driver=setup.driver, plant_options=options, plant_edit=plant_edit, sensors=suite,
        soil_model=str(params["soil_model"]), hitch=setup.hitch,
    )


def plant_class(model: str):
    """The plant class named ``model`` (imported on first use: each pulls in its compiled code)."""
    return registry.plant_class(_check_model(model))


def default_output_rate(dt) -> float:
    """The output rate of a run whose rate is not given: `agro_mj.constants.DEFAULT_OUTPUT_RATE`
    (100 Hz) when a whole number of ``dt`` steps makes its period, else the rate of the whole
    number of steps nearest to it (at least one: ``dt`` = 0.02 s gives 50 Hz) [Hz]."""
    dt = check_run_value("dt", dt)
    steps = max(1, round(1.0 / (C.DEFAULT_OUTPUT_RATE * dt)))
    if abs(steps * dt * C.DEFAULT_OUTPUT_RATE - 1.0) <= 1e-9:
        return C.DEFAULT_OUTPUT_RATE
    return 1.0 / (steps * dt)


def _check_rates(dt, output_rate) -> None:
    dt = check_run_value("dt", dt)
    output_rate = number("output_rate", output_rate, 0.0, 1.0 / dt, unit="Hz", low_open=True,
                         why="at most one row per physics step")
    substeps = int(round(1.0 / (output_rate * dt)))
    if substeps < 1 or abs(substeps * dt * output_rate - 1.0) > 1e-9:
        raise InputError("output_rate", output_rate, f"must divide the physics rate {1 / dt:g} Hz",
                         f"{1 / dt:g} Hz / n for a whole number n", "Hz")


def _check_kinds(vehicle, terrain, soil) -> None:
    """Refuse a vehicle, terrain or soil argument of the wrong type (naming it) before anything
    is loaded."""
    kinds = (("vehicle", vehicle, (str, Path, Vehicle), "a robot name, a vehicle.toml path or a Vehicle"),
             ("terrain", terrain, (str, Path, Terrain, type(None)),
              "a terrain preset, a .tif / .png / .npy heightfield path, a Terrain or None"),
             ("soil", soil, (str, Path, Soil, type(None)), "a soil preset, a SOIL.toml path, a Soil or None"))
    for name, value, types, allowed in kinds:
        if not isinstance(value, types):
            raise InputError(name, value, f"a {type(value).__name__}, not a {name}", allowed)


def _check_size(duration: float, passes: int, output_rate: float) -> None:
    """Refuse a run longer than `MAX_DURATION` in all, or one whose table would pass `MAX_ROWS`."""
    total = duration * passes
    if total > MAX_DURATION:
        raise InputError("duration", duration, f"duration x passes = {total:g} s is too long",
                         f"duration x passes <= {MAX_DURATION:g} s", "s")
    rows = (round(duration * output_rate) + 1) * passes
    if rows > MAX_ROWS:
        raise InputError("output_rate", output_rate,
                         f"{rows} rows ({rows * BYTES_PER_ROW / 1e9:.1f} GB) in {total:g} s are too many",
                         f"at most {MAX_ROWS} rows in a run (duration x passes x output_rate)", "Hz")


def _check_model(model: str) -> str:
    return check_run_value("model", model)


def _check_plant_options(model: str, options: Mapping) -> Mapping:
    """``options`` as a read-only mapping; unknown keys (or keys the run sets) refused."""
    cls = plant_class(model)
    allowed = list(cls.mechanics_options) + list(cls.DRIVE_OPTIONS)
    for key in options:
        if key not in allowed:
            hint = ("; it is a run value: pass it to describe/simulate" if key in RUN_SET_OPTIONS else "")
            raise ValueError(f"plant option {key!r} is not an option of the {model} plant{hint}; "
                             f"its options: {', '.join(allowed) or 'none'}")
    return MappingProxyType(dict(options))


def _inflation_pressure(v: Vehicle) -> float:
    """The tyre file's nominal inflation pressure INFLPRES [Pa]."""
    from agro_mj.tyre import MagicFormula
    from agro_mj.tyre import params as tp

    return float(MagicFormula.shared(v.tyre_path).packed[tp.I_INFLPRES])


def _resolve_turn_slip(v: Vehicle, value: str) -> bool:
    """The ``turn_slip`` parameter ("auto", "on", "off") for this vehicle's tyre file."""
    from agro_mj.tyre import MagicFormula
    from agro_mj.tyre.packing import turn_slip_problem

    tyre = MagicFormula.shared(v.tyre_path)
    if value == "auto":
        return tyre.turn_slip
    if value == "on" and not tyre.turn_slip:
        raise scenarios.ScenarioParameterError("turn_slip", value, turn_slip_problem(tyre.tir), "auto, off")
    return value == "on"


def _plain(value):
    """Mappings, sequences and numbers as JSON values (objects by name)."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, (int, float)) or hasattr(value, "item"):
        x = value.item() if hasattr(value, "item") else value
        return x if not isinstance(x, float) or math.isfinite(x) else repr(x)
    name = getattr(value, "name", None)
    return f"<{type(value).__name__} {name}>" if isinstance(name, str) else repr(value)
