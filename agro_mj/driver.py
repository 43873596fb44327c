"""Drivers: what a plant's chassis is told each control period (speed, steering, brake).

Both plants use these same objects. A driver sees a `DriverInput` (pose and speed at the
rear-axle centre, time) and returns a `Command`.

- `PurePursuit`: path follower. Chosen over Stanley because it is geometric, needs only the
  pose, stays smooth at the low speeds and on the loose ground of field robots, and its one
  gain (look-ahead distance, growing with speed) has a clear meaning. Reference point: the
  rear-axle centre, steering the bicycle angle delta_s = atan(2 L sin(eta) / L_d).
- `SpeedController`: PI on the measured speed around a speed profile, feeding the
  drive-by-wire chassis' speed command.
- `Schedule`: open-loop commands, piecewise-linear in time.
- `Replay`: a recorded run's commands.

Compiled drivers. The built-in drivers are numba kernels on packed arrays: ``packed()``
returns the driver's bundle (`drive` reads it), which the compiled run loop
(`agro_mj.run.loop`) calls once per output row without Python, and ``__call__`` runs the same
kernel, so a built-in driver gives the same commands on either path. Any other callable
``driver(DriverInput) -> Command`` still works: `agro_mj.simulate` then calls it from Python
once per output row (the slower path; see `agro_mj.run.loop`). `PurePursuit` compiles when
its ``speed_profile`` is a `SpeedProfile` (the scenarios' are); another callable profile
takes the Python path.

Bundle: `PackedDriver` (``params``, ``table``, ``arc``, ``profile``, ``state``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from numba import njit

from agro_mj.physics.drivetrain import MODE_BRAKE, MODE_COAST, MODE_DRIVE

DRIVER_PURE_PURSUIT, DRIVER_SCHEDULE, DRIVER_REPLAY = 0, 1, 2
# packed parameters: kind, then pure pursuit's (wheelbase [m], steering limit [rad], look-ahead
# at standstill [m] and per speed [s], speed loop on/off, its kp, ki, v_max [m/s], period [s])
# and the schedule's (brake from [s] (inf: never), coast on/off)
(DP_KIND, DP_WHEELBASE, DP_MAX_STEER, DP_LD_MIN, DP_LD_GAIN, DP_SPEED_LOOP, DP_KP, DP_KI, DP_VMAX, DP_DT,
 DP_BRAKE_FROM, DP_COAST) = range(12)
N_DP = 12
DS_HINT, DS_INTEGRAL = 0, 1  # pure pursuit's nearest-segment hint, the speed loop's integral
N_DS = 2
_NO_TABLE, _NO_ARC = np.zeros((1, 2)), np.zeros(1)


@dataclass(frozen=True)
class Command:
    """Chassis command: speed [m/s], steering delta_s [rad], brake on/off, coast (motors idle)."""

    speed: float
    steer: float
    brake: bool = False
    coast: bool = False

    @classmethod
    def of_mode(cls, speed: float, steer: float, mode: int) -> Command:
        """The command of a drivetrain ``mode`` (`agro_mj.physics.drivetrain` MODE_*)."""
        return cls(speed=float(speed), steer=float(steer), brake=mode == MODE_BRAKE, coast=mode == MODE_COAST)


@dataclass(frozen=True)
class DriverInput:
    """What a driver observes: time [s], rear-axle centre (x, y) [m], yaw [rad], forward speed [m/s]."""

    t: float
    x: float
    y: float
    yaw: float
    speed: float


class Path:
    """A reference polyline (n, 2) [m] with arc length, for path followers."""

    def __init__(self, points: np.ndarray):
        pts = np.asarray(points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 2 or not np.isfinite(pts).all():
            raise ValueError("path must be a finite (n >= 2, 2) array of points")
        self.points = np.ascontiguousarray(pts)
        seg = np.diff(pts, axis=0)
        self.s = np.concatenate([[0.0], np.cumsum(np.hypot(seg[:, 0], seg[:, 1]))])

    def lateral_at(self, x):
        """The path's y at x [m] (paths that advance monotonically in x)."""
        return np.interp(x, self.points[:, 0], self.points[:, 1])

    def nearest(self, x: float, y: float, hint: int = 0) -> tuple[int, float]:
        """Index of the segment nearest to (x, y), searched from ``hint`` onward (a window
        of 200 segments), and the arc length [m] of the nearest point."""
        return nearest_on_path(self.points, self.s, x, y, hint)

    def point_at(self, s: float) -> tuple[float, float]:
        """The point at arc length s [m] (clamped to the path)."""
        return point_on_path(self.points, self.s, s)


@dataclass(frozen=True)
class SpeedProfile:
    """Target speed [m/s], piecewise-linear over time: ``speeds`` at ``times`` [s] (increasing),
    held constant before the first and after the last (`numpy.interp`'s rule)."""

    times: np.ndarray
    speeds: np.ndarray

    def __post_init__(self):
        t, v = np.asarray(self.times, dtype=float), np.asarray(self.speeds, dtype=float)
        if t.ndim != 1 or t.shape != v.shape or t.size < 1 or not (np.isfinite(t).all() and np.isfinite(v).all()):
            raise ValueError("speed profile: times and speeds must be finite 1-D arrays of one length >= 1")
        if np.any(np.diff(t) <= 0.0):
            raise ValueError("speed profile: times must increase")
        object.__setattr__(self, "times", t)
        object.__setattr__(self, "speeds", v)
        object.__setattr__(self, "_table", np.ascontiguousarray(np.column_stack([t, v])))

    @classmethod
    def constant(cls, speed: float) -> SpeedProfile:
        return cls(np.array([0.0]), np.array([float(speed)]))

    @property
    def table(self) -> np.ndarray:
        """(n, 2): t, v."""
        return self._table

    def __call__(self, t: float) -> float:
        return speed_at(self.table, t)


@njit(cache=True)
def speed_at(table, t):
    """The target speed [m/s] of a `SpeedProfile`'s ``table`` at time t [s] (compiled code's
    ``profile(t)``)."""
    return _interp(table, 0, 1, t)


class PackedDriver(NamedTuple):
    """A built-in driver's bundle, as `drive` reads it."""

    params: np.ndarray
    """``DP_*``: the kind ``DRIVER_*`` and the scalar parameters."""
    table: np.ndarray
    """Pure pursuit: the path's points x, y; schedule: t, speed, steer; replay: t, speed, steer, mode."""
    arc: np.ndarray
    """Pure pursuit: the path's arc length [m]."""
    profile: np.ndarray
    """Pure pursuit's speed profile: t [s], v [m/s]."""
    state: np.ndarray
    """``DS_*``: the driver's memory, changed in place as it runs."""


@njit(cache=True)
def nearest_on_path(p, arc, x, y, hint):
    """(segment index, arc length [m]) of the point of polyline ``p`` (n, 2) [m], arc lengths
    ``arc`` (n,), nearest to (x, y), searched from segment ``hint`` on (5 back, 200 ahead)."""
    lo = max(hint - 5, 0)
    hi = min(hint + 200, p.shape[0] - 1)
    best, best_i, best_s = 1e300, lo, 0.0
    for i in range(lo, hi):
        dx, dy = p[i + 1, 0] - p[i, 0], p[i + 1, 1] - p[i, 1]
        ll = dx * dx + dy * dy
        t = 0.0 if ll < 1e-24 else min(max(((x - p[i, 0]) * dx + (y - p[i, 1]) * dy) / ll, 0.0), 1.0)
        cx, cy = p[i, 0] + t * dx, p[i, 1] + t * dy
        d = (cx - x) ** 2 + (cy - y) ** 2
        if d < best:
            best, best_i, best_s = d, i, arc[i] + t * math.sqrt(ll)
    return best_i, best_s


@njit(cache=True)
def point_on_path(p, arc, s):
    """(x, y) [m] of polyline ``p`` at arc length ``s`` [m] (clamped to the path)."""
    s = min(max(s, 0.0), arc[-1])
    i = min(max(np.searchsorted(arc, s) - 1, 0), p.shape[0] - 2)
    seg = arc[i + 1] - arc[i]
    t = 0.0 if seg <= 0.0 else (s - arc[i]) / seg
    return p[i, 0] + t * (p[i + 1, 0] - p[i, 0]), p[i, 1] + t * (p[i + 1, 1] - p[i, 1])


@njit(cache=True)
def _interp(tab, cx, cy, x):
    """Column ``cy`` of ``tab`` at ``x`` in column ``cx`` (increasing), exactly as
    `numpy.interp` computes it (same slope form, ends held)."""
    n = tab.shape[0]
    if x != x:
        return x
    if x < tab[0, cx]:
        return tab[0, cy]
    if x >= tab[n - 1, cx]:
        return tab[n - 1, cy]
    lo, hi = 0, n - 1  # last index j with tab[j] <= x
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if tab[mid, cx] <= x:
            lo = mid
        else:
            hi = mid
    j = lo
    x0, x1, y0, y1 = tab[j, cx], tab[j + 1, cx], tab[j, cy], tab[j + 1, cy]
    if x0 == x:
        return y0
    slope = (y1 - y0) / (x1 - x0)
    out = slope * (x - x0) + y0
    if out != out:
        out = slope * (x - x1) + y1
        if out != out and y0 == y1:
            out = y0
    return out


@njit(cache=True)
def speed_command(kp, ki, v_max, integral, v_ref, v, dt):
    """PI speed loop: (command, new integral) = v_ref + kp (v_ref - v) + ki int(v_ref - v) dt,
    clipped to [0, v_max], integrating only while unclipped."""
    error = v_ref - v
    out = v_ref + kp * error + ki * integral
    if 0.0 < out < v_max:
        integral += error * dt
    return min(max(out, 0.0), v_max), integral


@njit(cache=True)
def _pure_pursuit(params, path, arc, profile, state, t, x, y, yaw, v):
    ld = params[DP_LD_MIN] + params[DP_LD_GAIN] * max(v, 0.0)
    hint, s = nearest_on_path(path, arc, x, y, int(state[DS_HINT]))
    state[DS_HINT] = hint
    tx, ty = point_on_path(path, arc, s + ld)
    dx, dy = tx - x, ty - y
    eta = math.atan2(dy, dx) - yaw
    dist = max(math.hypot(dx, dy), 1e-6)
    steer = math.atan2(2.0 * params[DP_WHEELBASE] * math.sin(eta), dist)
    steer = min(max(steer, -params[DP_MAX_STEER]), params[DP_MAX_STEER])
    v_ref = _interp(profile, 0, 1, t)
    if params[DP_SPEED_LOOP] > 0.5:
        v_cmd, state[DS_INTEGRAL] = speed_command(params[DP_KP], params[DP_KI], params[DP_VMAX], state[DS_INTEGRAL],
                                                  v_ref, v, params[DP_DT])
        return v_cmd, steer
    return v_ref, steer


@njit(cache=True)
def drive(driver, t, x, y, yaw, v):
    """(speed [m/s], steer [rad], mode MODE_*) of a packed driver (module docstring) at time t
    [s], rear-axle centre (x, y) [m], yaw [rad] and forward speed v [m/s]."""
    params, table = driver.params, driver.table
    kind = int(params[DP_KIND])
    if kind == DRIVER_PURE_PURSUIT:
        speed, steer = _pure_pursuit(params, table, driver.arc, driver.profile, driver.state, t, x, y, yaw, v)
        return speed, steer, MODE_DRIVE
    if kind == DRIVER_SCHEDULE:
        brake = t >= params[DP_BRAKE_FROM]
        mode = MODE_BRAKE if brake else MODE_COAST if params[DP_COAST] > 0.5 else MODE_DRIVE
        return _interp(table, 0, 1, t), _interp(table, 0, 2, t), mode
    # replay: the last recorded row at or before t (1 ns tolerance)
    n = table.shape[0]
    lo, hi = 0, n  # first index with t_rec > t + 1e-9 (numpy.searchsorted, side "right")
    tq = t + 1e-9
    while lo < hi:
        mid = (lo + hi) // 2
        if table[mid, 0] <= tq:
            lo = mid + 1
        else:
            hi = mid
    i = max(min(lo - 1, n - 1), 0)
    m = table[i, 3]
    mode = MODE_BRAKE if m == MODE_BRAKE else MODE_COAST if m == MODE_COAST else MODE_DRIVE
    return table[i, 1], table[i, 2], mode


class CompiledDriver:
    """What the built-in drivers share: ``packed()`` (the bundle `drive` reads, with the
    driver's own state array) and ``__call__`` through the same kernel."""

    def packed(self) -> PackedDriver | None:
        raise NotImplementedError

    def __call__(self, obs: DriverInput) -> Command:
        speed, steer, mode = drive(self.packed(), obs.t, obs.x, obs.y, obs.yaw, obs.speed)
        return Command.of_mode(speed, steer, mode)


def _params(kind: int, entries: dict[int, float] | None = None) -> np.ndarray:
    """Packed parameters ``DP_*`` of a driver of ``kind`` with ``entries`` {DP_* index: value}."""
    p = np.zeros(N_DP)
    p[DP_KIND] = kind
    for index, value in (entries or {}).items():
        p[index] = value
    return p


@dataclass
class SpeedController:
    """PI speed loop: command = v_ref + kp (v_ref - v) + ki int(v_ref - v) dt, clipped to [0, v_max]."""

    kp: float = 0.3
    ki: float = 0.3
    v_max: float = 4.8
    integral: float = 0.0

    def command(self, v_ref: float, v: float, dt: float) -> float:
        out, self.integral = speed_command(self.kp, self.ki, self.v_max, self.integral, v_ref, v, dt)
        return out


@dataclass
class PurePursuit(CompiledDriver):
    """Pure-pursuit path follower with a speed profile.

    wheelbase [m]; look-ahead L_d = lookahead_min + lookahead_gain * speed [m]; speed(t) the
    target speed profile [m/s] (a `SpeedProfile` compiles; any callable t -> v works on the
    Python path); max_steer [rad] the chassis' steering limit; ``speed_loop`` the PI loop on
    the measured speed (None: the profile is the command); ``dt`` its period [s].
    """

    path: Path
    wheelbase: float
    speed_profile: object  # SpeedProfile, or any callable t -> v_ref [m/s]
    max_steer: float
    lookahead_min: float = 0.5
    lookahead_gain: float = 0.25
    speed_loop: SpeedController | None = field(default_factory=SpeedController)
    dt: float = 0.01
    state: np.ndarray = field(default_factory=lambda: np.zeros(N_DS), repr=False)

    def __post_init__(self):
        if self.speed_loop is not None:
            self.state[DS_INTEGRAL] = self.speed_loop.integral
        loop = self.speed_loop or SpeedController()
        self._params = _params(DRIVER_PURE_PURSUIT, {
            DP_WHEELBASE: self.wheelbase, DP_MAX_STEER: self.max_steer, DP_LD_MIN: self.lookahead_min,
            DP_LD_GAIN: self.lookahead_gain, DP_SPEED_LOOP: float(self.speed_loop is not None), DP_KP: loop.kp,
            DP_KI: loop.ki, DP_VMAX: loop.v_max, DP_DT: self.dt})

    def packed(self) -> PackedDriver | None:
        if not isinstance(self.speed_profile, SpeedProfile):
            return None
        return PackedDriver(self._params, self.path.points, self.path.s, self.speed_profile.table, self.state)

    def __call__(self, obs: DriverInput) -> Command:
        if isinstance(self.speed_profile, SpeedProfile):
            return super().__call__(obs)
        # a callable profile: the same follower, its target speed from Python
        profile = np.array([[0.0, float(self.speed_profile(obs.t))]])
        packed = PackedDriver(self._params, self.path.points, self.path.s, profile, self.state)
        speed, steer, mode = drive(packed, obs.t, obs.x, obs.y, obs.yaw, obs.speed)
        return Command.of_mode(speed, steer, mode)


@dataclass
class Schedule(CompiledDriver):
    """Open-loop commands: piecewise-linear speed and steering over time, brake intervals.

    times [s] with speeds [m/s] and steers [rad] at those times; ``brake_from`` [s] engages
    the brakes from that time on (None: never); ``coast`` idles the motors (no torque).
    """

    times: np.ndarray
    speeds: np.ndarray
    steers: np.ndarray
    brake_from: float | None = None
    coast: bool = False

    def __post_init__(self):
        self._table = np.ascontiguousarray(np.column_stack([self.times, self.speeds, self.steers]), dtype=float)
        self._params = _params(DRIVER_SCHEDULE, {
            DP_BRAKE_FROM: math.inf if self.brake_from is None else self.brake_from, DP_COAST: float(bool(self.coast))})

    def packed(self) -> PackedDriver:
        return PackedDriver(self._params, self._table, _NO_ARC, _NO_TABLE, np.zeros(N_DS))


@dataclass
class Replay(CompiledDriver):
    """Replays a recorded run's commands (``t``, ``speed_cmd``, ``steer_cmd``, ``mode`` columns)."""

    t: np.ndarray
    speed: np.ndarray
    steer: np.ndarray
    mode: np.ndarray  # agro_mj.physics.drivetrain MODE_* per row

    def __post_init__(self):
        self._table = np.ascontiguousarray(np.column_stack([self.t, self.speed, self.steer, self.mode]), dtype=float)
        self._params = _params(DRIVER_REPLAY)

    def packed(self) -> PackedDriver:
        return PackedDriver(self._params, self._table, _NO_ARC, _NO_TABLE, np.zeros(N_DS))
