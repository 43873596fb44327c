"""Events of a run, found in one place for both plants: from the run's table (the plants'
named observations) after the run, in a few vectorised passes, so the physics step and the run
loop pay nothing for them. The names and rules are pinned in ``docs/events.md``.

Terminal (`TERMINAL_EVENTS`; a run with any of them fails: the CLI exits 3 unless
``--allow-events``, a sweep records ``success=False`` with the event as its reason):

- ``rolled_over``: |roll| or |pitch| beyond the chassis' attitude at the robot's static
  tip-over (`agro_mj.vehicle.Vehicle.tip_over_attitude`: the world roll and pitch at which,
  with its springs and tyres giving, the centre of mass stands over the downhill wheels'
  contact line, on the slope of `Vehicle.tip_over_angles`; a robot standing on a slope below
  that rolls less than it), or the chassis on the ground: its collision box touching the
  terrain while at least two wheels carry no load, for `ON_GROUND_TIME` (a wheel hopping over
  a ridge is not a robot lying on its chassis);
- ``bogged_down``: the wheels sank to the chassis (`bogged`): a wheel deeper than its radius,
  or the soil under a wheel cannot carry its static load at any sinkage up to its radius (the
  wheel-on-ground kernel's check, `agro_mj.physics.wheel_ground`, which the run loop hands on
  as ``kernel_bogged``), or the chassis box rests on the ground (lowest corner less than
  `CHASSIS_REST` above it) for `ON_GROUND_TIME` with at most one wheel unloaded;
- ``sliding``: a braked robot moving: braked for `SETTLE_TIME` and then `SLIDE_DISTANCE`
  away (horizontally) from where it stood at that moment, the brakes still on;
- ``left_terrain``: a wheel centre beyond the heightfield's extent (a level plane with one
  soil has none: it extends without end in both plants);
- ``stuck``: no progress, the speed over ground near zero: for `STUCK_TIME` the driver
  commands driving at `STUCK_MIN_COMMAND` or more, and the robot covers less than
  `STUCK_FRACTION` of the distance commanded and less than `STUCK_SPEED` x `STUCK_TIME`
  (distances forward along its heading: one dragged backward makes no progress).

Not terminal (`EVENTS` has all the names):

- ``traction_limited``: a robot that keeps moving, slowly, against a load: for
  `TRACTION_TIME` the driver commands driving at `STUCK_MIN_COMMAND` or more, every driven
  motor is at `SATURATION` of its limit min(T_max, P_max/|omega|), and the robot covers less
  than `TRACTION_FRACTION` of the distance commanded, but makes progress: that window is not
  ``stuck``'s (a robot that does not move is stuck, not traction-limited).

Each event is reported once, at the first row where its rule holds, with a detail that
names the numbers.
"""

from __future__ import annotations

import math

import numpy as np

from agro_mj.constants import WHEELS
from agro_mj.physics.drivetrain import MODE_BRAKE, MODE_DRIVE
from agro_mj.run.result import Event
from agro_mj.run.travel import forward_travel
from agro_mj.vehicle.statics import rotation

TERMINAL_EVENTS = ("rolled_over", "bogged_down", "sliding", "left_terrain", "stuck")
EVENTS = TERMINAL_EVENTS + ("traction_limited",)
"""Every event name `detect` reports (a multi-pass run also has ``pass_end``, from the run)."""
ON_GROUND_TIME = 0.5
"""Time [s] the chassis rests on the ground (on its own, two or more wheels unloaded:
``rolled_over``; with the wheels sunk under it: ``bogged_down``)."""
CHASSIS_REST = 0.001
"""Clearance [m] of the chassis box's lowest corner under which it rests on the ground (the
multibody robot's box rests a fraction of a millimetre into it, by MuJoCo's soft contact)."""
SETTLE_TIME = 1.0
"""Braked time [s] after which any further motion counts as sliding."""
SLIDE_DISTANCE = 0.01
"""Horizontal displacement [m] of a settled, braked robot that is sliding (issue 11's hold
criterion is < 5 mm in 30 s)."""
STUCK_TIME = 2.0
"""Window [s] of full command over which progress is measured."""
STUCK_MIN_COMMAND = 0.1
"""Speed command [m/s] from which the driver asks the robot to move."""
STUCK_FRACTION = 0.1
"""Share of the commanded distance below which the robot made no progress."""
STUCK_SPEED = 0.05
"""Mean speed over ground [m/s] over `STUCK_TIME` below which the robot made no progress."""
TRACTION_TIME = 2.0
"""Window [s] over which a robot at full command stays below `TRACTION_FRACTION` of its command."""
TRACTION_FRACTION = 0.5
"""Share of the commanded distance below which a robot at full command is traction-limited."""
SATURATION = 0.95
"""Share of a motor's torque limit at which it is at full command (``traction_limited``)."""


def terminal_events(events) -> list[Event]:
    """The events of ``events`` whose kind is one of `TERMINAL_EVENTS`."""
    return [e for e in events if e.kind in TERMINAL_EVENTS]


class Rows:
    """A run's rows as columns by name: a 2-D float array and its column names (the result
    table before it becomes a DataFrame, or a DataFrame itself); or the last rows of many
    episodes, a 3-D array (episode, row, column) (`agro_mj.run.event_screen`)."""

    def __init__(self, data, names=None):
        if names is None:  # a DataFrame
            names, data = data.columns.tolist(), data.to_numpy(float)  # (tolist: pandas' str columns iterate slowly)
        self.data = data
        self.index = {n: i for i, n in enumerate(names)}

    def __len__(self) -> int:
        return len(self.data)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.data[..., self.index[name]]

    def __contains__(self, name: str) -> bool:
        return name in self.index

    def wheels(self, signal: str) -> np.ndarray:
        """(n, 4) of ``signal_w`` for the wheels ``fl fr rl rr`` ((..., 4) of a block of rows)."""
        return self.data[..., [self.index[f"{signal}_{w}"] for w in WHEELS]]


def detect(table, run, names=None, kernel_bogged=None) -> list[Event]:
    """The events of one run (`EVENTS`): ``table`` its rows so far (a result table, or a 2-D
    array with its column ``names``), ``run`` its `agro_mj.run.description.RunDescription`
    (robot, terrain); ``kernel_bogged``: (t [s], wheel names) of the plant's first bogged
    report (``plant.bogged`` after an ``advance``), or None."""
    table = Rows(table, names)
    if len(table) == 0:
        return []
    v = run.vehicle
    found = [
        rolled_over(table, v, run.terrain.heightfield),
        bogged(table, v, run.terrain.heightfield, kernel_bogged),
        sliding(table),
        left_terrain(table, v, run.terrain),
        stuck(table),
        traction_limited(table, v),
    ]
    return sorted((e for e in found if e is not None), key=lambda e: e.t)


def _first(mask: np.ndarray) -> int | None:
    hits = np.flatnonzero(mask)
    return int(hits[0]) if hits.size else None


def _col(table: Rows, name: str) -> np.ndarray:
    return table[name]


def chassis_clearance(table, vehicle, heightfield) -> np.ndarray:
    """Per row, the height [m] of the chassis collision box's lowest corner above the ground
    below it (negative: the box is in the ground); ``table``: `Rows` or a result table."""
    table = table if isinstance(table, Rows) else Rows(table)
    box = np.asarray(vehicle.chassis_box)
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
    corners = box[:3] + signs * box[3:] - np.asarray(vehicle.chassis_com)  # (8, 3) from the sprung CoM
    R = rotation(_col(table, "roll"), _col(table, "pitch"), _col(table, "yaw"))
    com = np.column_stack([_col(table, "x"), _col(table, "y"), _col(table, "z")])
    world = com[:, None, :] + np.einsum("nij,kj->nki", R, corners)  # (n, 8, 3)
    ground = heightfield.height(world[..., 0].ravel(), world[..., 1].ravel()).reshape(world.shape[:2])
    return (world[..., 2] - ground).min(axis=1)


def tip_over_limits(vehicle) -> tuple[float, float]:
    """(roll, pitch) [rad] beyond which `rolled_over` fires for ``vehicle``: the chassis'
    attitude at its static tip-over (`agro_mj.vehicle.Vehicle.tip_over_attitude`)."""
    return vehicle.tip_over_attitude


def tipped_rows(table, vehicle) -> np.ndarray:
    """Rows whose |roll| or |pitch| is beyond `tip_over_limits` (``rolled_over``)."""
    roll_max, pitch_max = tip_over_limits(vehicle)
    with np.errstate(invalid="ignore"):
        return (np.abs(table["roll"]) > roll_max) | (np.abs(table["pitch"]) > pitch_max)


def unloaded_rows(table) -> np.ndarray:
    """Rows with two or more wheels carrying no load (``rolled_over``'s chassis on the ground)."""
    with np.errstate(invalid="ignore"):
        return (table.wheels("fz") <= 0.0).sum(axis=-1) >= 2


def rolled_over(table, vehicle, heightfield) -> Event | None:
    roll_max, pitch_max = tip_over_limits(vehicle)
    roll, pitch = np.abs(_col(table, "roll")), np.abs(_col(table, "pitch"))
    t = _col(table, "t")
    with np.errstate(invalid="ignore"):
        tipped = tipped_rows(table, vehicle)
        unloaded = unloaded_rows(table)
        touching = unloaded.copy()
        if unloaded.any():  # the box's clearance only where two wheels are off the ground
            rows = np.flatnonzero(unloaded)
            touching[rows] = chassis_clearance(Rows(table.data[rows], list(table.index)), vehicle, heightfield) < 0.0
    resting = np.zeros(len(t), bool)
    for start, stop in _segments(touching, _passes(table)):
        held = np.flatnonzero(t[start:stop] >= t[start] + ON_GROUND_TIME)
        if held.size:
            resting[start + int(held[0])] = True
    k = _first(tipped | resting)
    if k is None:
        return None
    if tipped[k]:
        axis, angle, limit = ("roll", roll[k], roll_max) if roll[k] > roll_max else ("pitch", pitch[k], pitch_max)
        slope = vehicle.tip_over_angles[0 if axis == "roll" else 1]
        detail = (f"{axis} {math.degrees(angle):.1f} deg beyond {math.degrees(limit):.1f} deg, the chassis' {axis} at "
                  f"the static tip-over of {vehicle.name} (on a {math.degrees(slope):.1f} deg slope)")
    else:
        detail = f"the chassis has rested on the ground, two or more wheels unloaded, for {ON_GROUND_TIME:g} s"
    return Event(float(t[k]), "rolled_over", detail)


def deep_wheels(table, vehicle) -> np.ndarray:
    """(..., 4): the wheels of each row sunk deeper than the wheel radius (``bogged_down``)."""
    with np.errstate(invalid="ignore"):
        return table.wheels("sinkage") > vehicle.wheel_radius


def sunk_rows(table) -> np.ndarray:
    """Rows with at most one wheel unloaded and a wheel in the soil: where ``bogged_down``
    looks whether the chassis box rests on the ground."""
    with np.errstate(invalid="ignore"):
        loaded = (table.wheels("fz") <= 0.0).sum(axis=-1) <= 1
        return loaded & (table.wheels("sinkage") > 0.0).any(axis=-1)  # NaN: not in the soil


def bogged(table, vehicle, heightfield, kernel_bogged=None) -> Event | None:
    """The wheels sank to the chassis (module docstring): the first row where a wheel's sinkage
    exceeds the wheel radius, the kernel reported a wheel whose soil cannot carry its static load
    (``kernel_bogged`` = (t [s], wheel names)), or the chassis box has rested on the ground for
    `ON_GROUND_TIME` with at most one wheel unloaded."""
    r0 = vehicle.wheel_radius
    sink = table.wheels("sinkage")
    t = _col(table, "t")
    deep = deep_wheels(table, vehicle)
    found = []
    k = _first(deep.any(axis=1))
    if k is not None:
        wheels = " ".join(w for w, d in zip(WHEELS, deep[k]) if d)
        found.append(Event(float(t[k]), "bogged_down",
                           f"wheels {wheels} sank deeper than the wheel radius ({1000 * r0:.0f} mm)"))
    if kernel_bogged is not None:
        when, wheels = kernel_bogged
        found.append(Event(float(when), "bogged_down", f"wheels {' '.join(wheels)} cannot carry their static load "
                                                       f"at any sinkage up to the wheel radius ({1000 * r0:.0f} mm)"))
    resting = np.zeros(len(t), bool)
    rows = np.flatnonzero(sunk_rows(table))
    if rows.size:  # the box's clearance only where the wheels are in the soil
        resting[rows] = chassis_clearance(Rows(table.data[rows], list(table.index)), vehicle,
                                          heightfield) < CHASSIS_REST
    for start, stop in _segments(resting, _passes(table)):
        held = np.flatnonzero(t[start:stop] >= t[start] + ON_GROUND_TIME)
        if held.size:
            found.append(Event(float(t[start + int(held[0])]), "bogged_down",
                               f"the chassis has rested on the ground for {ON_GROUND_TIME:g} s, the wheels sunk "
                               f"{1000 * float(np.nanmean(sink[start])):.0f} mm under it"))
            break
    return min(found, key=lambda e: e.t) if found else None


def _full_command(table, vehicle) -> np.ndarray:
    """Rows where every driven motor is at `SATURATION` of its limit min(T_max, P_max/|omega|)
    (``traction_limited``)."""
    d = vehicle.drive
    driven = np.asarray(d.driven, dtype=bool)
    torque, omega = np.abs(table.wheels("torque")), np.abs(table.wheels("omega"))
    with np.errstate(invalid="ignore", divide="ignore"):
        limit = np.minimum(d.max_torque, d.max_power / np.maximum(omega, 1e-6))
        return np.all(torque[:, driven] >= SATURATION * limit[:, driven], axis=1)


def _segments(mask: np.ndarray, passes: np.ndarray):
    """(start, stop) index ranges of the runs of True in ``mask`` within one pass."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(np.int8), [0]])))
    for start, stop in zip(edges[::2], edges[1::2]):
        for p in np.unique(passes[start:stop]):
            idx = np.flatnonzero(passes[start:stop] == p) + start
            yield int(idx[0]), int(idx[-1]) + 1


def _passes(table: Rows) -> np.ndarray:
    return table["pass_index"] if "pass_index" in table else np.zeros(len(table))


def braked_rows(table) -> np.ndarray:
    """Rows commanded to brake (``sliding``)."""
    return table["mode"] == MODE_BRAKE


def sliding(table) -> Event | None:
    braked = braked_rows(table)
    t, x, y = _col(table, "t"), _col(table, "x"), _col(table, "y")
    for start, stop in _segments(braked, _passes(table)):
        settled = np.flatnonzero(t[start:stop] >= t[start] + SETTLE_TIME)
        if not settled.size:
            continue
        k0 = start + int(settled[0])
        with np.errstate(invalid="ignore"):
            moved = np.hypot(x[k0:stop] - x[k0], y[k0:stop] - y[k0])
        k = _first(moved > SLIDE_DISTANCE)
        if k is not None:
            return Event(float(t[k0 + k]), "sliding",
                         f"braked and moved {1000 * moved[k]:.0f} mm in {t[k0 + k] - t[k0]:.2f} s "
                         f"(more than {1000 * SLIDE_DISTANCE:.0f} mm after {SETTLE_TIME:g} s of braking)")
    return None


def wheel_centres_xy(table, vehicle) -> tuple[np.ndarray, np.ndarray]:
    """(x, y) [m] of the four wheel centres of each row, (..., 4) each."""
    yaw = _col(table, "yaw")
    c, s = np.cos(yaw)[..., None], np.sin(yaw)[..., None]
    arm = np.asarray(vehicle.corner_positions)[:, :2] - np.asarray(vehicle.chassis_com)[:2]
    wx = _col(table, "x")[..., None] + c * arm[:, 0] - s * arm[:, 1]
    wy = _col(table, "y")[..., None] + s * arm[:, 0] + c * arm[:, 1]
    return wx, wy


def beyond_rows(wx, wy, extent) -> np.ndarray:
    """Rows with a wheel centre (`wheel_centres_xy`) beyond ``extent`` (x0, x1, y0, y1) [m]
    (``left_terrain``; each bound a number, or an array broadcasting against the rows'
    leading axes)."""
    x0, x1, y0, y1 = (np.asarray(b)[..., None] for b in extent)
    with np.errstate(invalid="ignore"):
        return ((wx < x0) | (wx > x1) | (wy < y0) | (wy > y1)).any(axis=-1)


def has_edge(terrain) -> bool:
    """Whether a robot can leave ``terrain`` (a level plane of one soil extends without end)."""
    one_soil = terrain.soil_map is None or len(terrain.soil_map.soils) == 1
    return not (np.ptp(terrain.heightfield.heights) == 0.0 and one_soil)


def left_terrain(table, vehicle, terrain) -> Event | None:
    hf = terrain.heightfield
    x0, x1, y0, y1 = hf.extent
    wx, wy = wheel_centres_xy(table, vehicle)
    k = _first(beyond_rows(wx, wy, hf.extent))
    if k is None or not has_edge(terrain):
        return None  # none beyond, or a level plane of one soil, which has no edge
    return Event(float(table["t"][k]), "left_terrain",
                 f"a wheel at x = {wx[k].mean():.2f} m, y = {wy[k].mean():.2f} m is beyond the heightfield "
                 f"(x {x0:g}..{x1:g} m, y {y0:g}..{y1:g} m)")


def stuck(table) -> Event | None:
    hit = _no_progress(table, STUCK_TIME, STUCK_FRACTION, STUCK_SPEED)
    if hit is None:
        return None
    t, progress, asked = hit
    return Event(t, "stuck", f"covered {progress:.2f} m of the {asked:.2f} m commanded in {STUCK_TIME:g} s")


def traction_limited(table, vehicle) -> Event | None:
    hit = _no_progress(table, TRACTION_TIME, TRACTION_FRACTION, full=_full_command(table, vehicle), moving=True)
    if hit is None:
        return None
    t, progress, asked = hit
    return Event(t, "traction_limited", f"covered {progress:.2f} m of the {asked:.2f} m commanded in "
                                        f"{TRACTION_TIME:g} s ({100 * progress / asked:.0f} %), every driven motor at "
                                        "its limit")


def driving_rows(table) -> np.ndarray:
    """Rows where the driver commands driving at `STUCK_MIN_COMMAND` or more (``stuck``)."""
    return (table["mode"] == MODE_DRIVE) & (table["speed_cmd"] >= STUCK_MIN_COMMAND)  # NaN: no command


def _no_progress(table, window: float, fraction: float, speed: float | None = None,
                 full=None, moving: bool = False) -> tuple[float, float, float] | None:
    """(t, distance covered, distance commanded) at the first row where, for ``window`` [s], the
    driver commanded driving at `STUCK_MIN_COMMAND` or more (and ``full`` held, if given) and
    the robot covered less than ``fraction`` of the distance commanded (and less than
    ``speed`` [m/s] times the window, if given), covered forward along its heading; with
    ``moving``, only in a window that is not `stuck`'s (at least `STUCK_FRACTION` of the
    distance commanded or `STUCK_SPEED` times the window); None if never."""
    t = _col(table, "t")
    cmd = np.nan_to_num(_col(table, "speed_cmd"))
    driving = driving_rows(table)
    if full is not None:
        driving &= full
    x, y, yaw = _col(table, "x"), _col(table, "y"), _col(table, "yaw")
    for start, stop in _segments(driving, _passes(table)):
        if t[stop - 1] - t[start] < window:
            continue
        tt = t[start:stop]
        covered = np.cumsum(np.concatenate([[0.0], forward_travel(x[start:stop], y[start:stop], yaw[start:stop])]))
        commanded = np.concatenate([[0.0], np.cumsum(0.5 * (cmd[start:stop][1:] + cmd[start:stop][:-1]) * np.diff(tt))])
        back = np.searchsorted(tt, tt - window, side="right") - 1  # the row ``window`` before each
        full_window = back >= 0
        i = np.flatnonzero(full_window)
        j = back[full_window]
        progress = covered[i] - covered[j]
        asked = commanded[i] - commanded[j]
        slow = progress < fraction * asked
        if speed is not None:
            slow &= progress < speed * (tt[i] - tt[j])
        if moving:
            slow &= (progress >= STUCK_FRACTION * asked) | (progress >= STUCK_SPEED * (tt[i] - tt[j]))
        hit = _first(slow)
        if hit is not None:
            k = start + int(i[hit])
            return float(t[k]), float(progress[hit]), float(asked[hit])
    return None
