"""``agro_mj/PathFollow-v0``: follow a scenario's course on either plant (Gymnasium API).

    env = gymnasium.make("agro_mj/PathFollow-v0", model="analytic", scenario="dlc",
                         soil="sandy_loam", terrain=None)

Each step holds one chassis command for 1 / ``control_hz`` s (``dt`` physics steps of the
plant object, as `agro_mj.simulate` drives it). Everything is in SI units and radians.

**Action** (Box [-1, 1]^2, float32): ``a[0]`` the steering command delta_s = a[0] * limit
(the chassis' steering limit), ``a[1]`` the speed command (a[1] + 1) / 2 * max_speed (the
vehicle's top speed); `command_to_action` / `action_to_command` convert. Values outside
[-1, 1] are clipped; an action that is not an array of shape (2,) of finite numbers (None,
a scalar, a string, NaN, inf) raises `ActionError`, a ``ValueError`` naming the shape
expected (`checked_action`).

**Observation** (Box, float32, `OBSERVATION` names them): lateral and heading errors of the
sprung centre of mass against the course path (left of it > 0; yaw minus the tangent),
body-frame velocity vx vy, body rates wx wy wz, roll, pitch, the actuated steering angle,
the speed error vx - v_ref, the path's lateral position in the body frame 1, 2 and 3 m ahead
(preview), and the deepest wheel sinkage.

**Reward** per step: ``progress - w_lateral (e_lat / 0.25 m)^2 - w_heading e_heading^2 -
w_steer (change of a[0])^2 - w_speed ((vx - v_ref) / v_ref)^2``, where progress is the arc
length gained over v_ref / control_hz (1 when on the path at the reference speed), and
``- failure_penalty`` once on a failure. Weights: `DEFAULT_WEIGHTS`, ``reward_weights=``.

**Termination** (``info["reason"]``): a terminal event of `agro_mj.run.events` --
``rolled_over``, ``bogged_down``, ``sliding``, ``left_terrain``, ``stuck`` -- found by the
rules a run uses, over the episode's rows (`agro_mj.gym.episode_events`; ``info["event"]``
gives its detail); ``off_course`` (|e_lat| above ``off_course`` m or heading error above
90 deg), ``fault`` (the plant stopped on a non-finite state), ``course_end`` (the end of the
path reached); and, only when asked for, the stricter training limits ``tilt_limit``
(|roll| or |pitch| above ``rollover_angle`` rad) and ``stalled`` (slower than 0.05 m/s for
``stall_time`` s while commanded above 0.3 m/s). **Truncation**: ``time_limit`` after
``max_time`` s (the scenario's duration by default).

**Randomisation** on ``reset(seed=...)``, from the environment's seeded generator: the
soil from ``soils`` and the terrain from ``terrains`` (random presets -- roughness, ridges --
get a fresh generator seed), the start's lateral offset in +-``start_offset`` m and heading
in +-``start_heading`` rad. A start the environment's plant settled before (the same ground,
soil and pose: every reset without ``start_offset`` and ``start_heading``) is restored, not
settled again (`agro_mj.plants.settled_starts`: the same bits).

**Rendering**: ``render_mode="rgb_array"``: `render` returns the plant's pose as a (H, W, 3)
uint8 frame, ``render_size`` (width, height) [px] from MJCF camera ``camera``, drawn by the
viz layer's EGL renderer (`agro_mj.gym.rendering`; both plants pose the same MJCF).
"""

from __future__ import annotations

import math
from typing import ClassVar

import gymnasium
import numpy as np
from gymnasium import spaces

from agro_mj.checks import InputError
from agro_mj.constants import CAMERAS, DEFAULT_VEHICLE
from agro_mj.driver import DriverInput
from agro_mj.gym.episode_events import EpisodeEvents
from agro_mj.gym.outcome import END_REASONS, step_reward, training_end, weight_vector
from agro_mj.gym.tracking import PREVIEW, observation
from agro_mj.physics.drivetrain import MODE_DRIVE, steer_limit
from agro_mj.plants.layout import OBSERVATION_INDEX
from agro_mj.plants.registry import PLANTS
from agro_mj.plants.settled_starts import SettledStarts
from agro_mj.run.description import describe
from agro_mj.run.simulation import make_plant
from agro_mj.scenarios import path_scenarios
from agro_mj.terrain.presets import Terrain, is_random, list_presets, load_terrain
from agro_mj.terrain.soil import SOILS
from agro_mj.vehicle import Vehicle, load as load_vehicle

OBSERVATION = (("e_lat", "m", 10.0), ("e_heading", "rad", math.pi), ("vx", "m/s", 20.0), ("vy", "m/s", 20.0),
               ("wx", "rad/s", 50.0), ("wy", "rad/s", 50.0), ("wz", "rad/s", 50.0), ("roll", "rad", math.pi),
               ("pitch", "rad", math.pi), ("steer", "rad", 1.0), ("speed_error", "m/s", 20.0),
               ("preview_1m", "m", 10.0), ("preview_2m", "m", 10.0), ("preview_3m", "m", 10.0),
               ("max_sinkage", "m", 1.0))
"""(name, unit, bound): the observation is clipped to +-bound (bounds far beyond any episode)."""
BOUND = np.array([b for _, _, b in OBSERVATION])
DEFAULT_WEIGHTS = {"lateral": 1.0, "heading": 0.5, "steer": 0.1, "speed": 0.1, "failure_penalty": 10.0}
_C = OBSERVATION_INDEX


class ActionError(InputError):
    """An action `PathFollowEnv.step` refuses: not an array of shape (2,) of finite numbers."""


class PathFollowEnv(gymnasium.Env):
    """Path following on the ``model`` plant (module docstring)."""

    metadata: ClassVar[dict] = {"render_modes": ["rgb_array"], "render_fps": 20.0}

    def __init__(self, model: str = "analytic", scenario: str = "dlc", soil: str | None = None, terrain=None,
                 vehicle=DEFAULT_VEHICLE, speed: float | None = None, control_hz: float = 20.0, dt: float = 2e-3,
                 max_time: float | None = None, soils=None, terrains=None, start_offset: float = 0.0,
                 start_heading: float = 0.0, off_course: float = 1.0, rollover_angle: float | None = None,
                 stall_time: float | None = None, reward_weights: dict | None = None, render_mode: str | None = None,
                 render_size: tuple[int, int] = (640, 480), camera: str = "chase", **params):
        if model not in PLANTS:
            raise ValueError(f"model {model!r}: choose one of {', '.join(PLANTS)}")
        self.vehicle = vehicle if isinstance(vehicle, Vehicle) else load_vehicle(vehicle)
        paths = path_scenarios(self.vehicle)
        if scenario not in paths:
            raise ValueError(f"scenario {scenario!r} has no course to follow; path scenarios: {', '.join(paths)}")
        self.render_mode, self.render_size, self.camera = _check_rendering(render_mode, render_size, camera,
                                                                           self.metadata["render_modes"])
        _positive("control_hz", control_hz)
        _positive("dt", dt)
        n = round(1.0 / (control_hz * dt))
        if n < 1 or abs(n * dt * control_hz - 1.0) > 1e-9:
            raise ValueError(f"control_hz = {control_hz} Hz must divide the physics rate 1/dt = {1 / dt:g} Hz")
        for name, value in (("off_course", off_course), ("rollover_angle", rollover_angle), ("stall_time", stall_time)):
            if value is not None or name == "off_course":
                _positive(name, value)
        for name, value in (("start_offset", start_offset), ("start_heading", start_heading)):
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} = {value!r} must be a non-negative number")
        weights = dict(DEFAULT_WEIGHTS)
        unknown = set(reward_weights or {}) - set(weights)
        if unknown:
            raise ValueError(f"reward_weights: unknown {sorted(unknown)}; known: {', '.join(weights)}")
        weights.update(reward_weights or {})
        self.soils = _choices("soils", soils, SOILS)
        self.terrains = _choices("terrains", terrains, dict(list_presets()))
        self._describe = dict(scenario=scenario, model=model, vehicle=self.vehicle, speed=speed, dt=dt,
                              output_rate=control_hz, **params)
        self.soil, self.terrain = soil, terrain
        self.run = describe(terrain=terrain, soil=soil, **self._describe)  # refuses bad input now
        self.driver = self.run.new_driver()
        self.model, self.scenario, self.dt, self.substeps = model, scenario, float(dt), int(n)
        self.control_hz = float(control_hz)
        self.metadata = {**type(self).metadata, "render_fps": self.control_hz}  # one frame per step
        self._renderer, self._renderer_key = None, None
        self.start_offset, self.start_heading = float(start_offset), float(start_heading)
        self._starts = SettledStarts(capacity=4)  # its plants' settled starts: a repeated start settles once
        self.off_course = float(off_course)
        self.rollover_angle = None if rollover_angle is None else float(rollover_angle)
        self.stall_time = None if stall_time is None else float(stall_time)
        self.weights = weights
        self.reward_weights = weight_vector(weights)
        self.tilt_limit = math.inf if rollover_angle is None else self.rollover_angle
        self.stall_limit = math.inf if stall_time is None else self.stall_time
        self.max_time = float(self.run.duration if max_time is None else max_time)
        _positive("max_time", self.max_time)
        self.path = self.driver.path
        self.s_end = float(self.path.s[-1] - PREVIEW[-1])  # course_end from this arc length [m]
        self.steer_limit = steer_limit(self.vehicle)
        self.max_speed = float(self.vehicle.drive.max_speed)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.observation_space = spaces.Box(-BOUND.astype(np.float32), BOUND.astype(np.float32), dtype=np.float32)
        self.plant = None
        self._plant_key = None
        rear = self.vehicle.corner_positions[2:, 0].mean() - self.vehicle.chassis_com[0]
        self._x_rear = float(rear)

    # ------------------------------------------------------------------ commands

    def action_to_command(self, action) -> tuple[float, float]:
        """(steering delta_s [rad], speed [m/s]) of an action (clipped to the action space)."""
        a = np.clip(np.asarray(action, dtype=float), -1.0, 1.0)
        return float(a[0] * self.steer_limit), float((a[1] + 1.0) * 0.5 * self.max_speed)

    def command_to_action(self, steer: float, speed: float) -> np.ndarray:
        """The action of a chassis command (clipped to the vehicle's limits)."""
        a = np.array([steer / self.steer_limit, 2.0 * speed / self.max_speed - 1.0])
        return np.clip(a, -1.0, 1.0).astype(np.float32)

    def driver_input(self) -> DriverInput:
        """What the built-in drivers (`agro_mj.driver`) see now: time, rear-axle pose, speed."""
        r = self._row
        x, y, yaw = r[_C["x"]], r[_C["y"]], r[_C["yaw"]]
        return DriverInput(self._t, x + self._x_rear * math.cos(yaw), y + self._x_rear * math.sin(yaw), yaw,
                             r[_C["vx"]])

    def v_ref(self, t: float) -> float:
        """The scenario's reference speed at time t [m/s]."""
        return float(self.driver.speed_profile(t))

    # ------------------------------------------------------------------ episode

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        rng = self.np_random
        soil = self.soils[int(rng.integers(len(self.soils)))] if self.soils else self.soil
        terrain = self.terrain
        if self.terrains:
            name = self.terrains[int(rng.integers(len(self.terrains)))]
            terrain = _seeded_terrain(name, int(rng.integers(2 ** 31)), *self._grid())
        key = (id(terrain) if isinstance(terrain, Terrain) else terrain, soil)
        if self.plant is None or key != self._plant_key:
            if key != (self.terrain, self.soil) or self.plant is not None:
                self.run = describe(terrain=terrain, soil=soil, **self._describe)
            run = self.run
            self.plant = make_plant(self.model, self.vehicle, run.terrain, run.soil_map, run.dt, **run.plant_kwargs())
            self.plant.settled_starts = self._starts
            self._plant_key = key
            self._terrain_name, self._soil_name = (terrain.name if isinstance(terrain, Terrain) else run.terrain_name,
                                                   run.soil)
        x0, y0, yaw0 = self.run.start
        offset = rng.uniform(-1.0, 1.0) * self.start_offset
        heading = yaw0 + rng.uniform(-1.0, 1.0) * self.start_heading
        self.plant.reset(x0 - offset * math.sin(yaw0), y0 + offset * math.cos(yaw0), heading, self.run.speed0)
        self._t, self._hint, self._stalled, self._last_a0 = 0.0, 0, 0.0, 0.0
        self._row = self.plant.observe()
        self._episode = EpisodeEvents(self.run, self.max_time * self.control_hz + 2)
        self._episode.log(0.0, self._row, 0.0, 0.0, MODE_DRIVE)
        self._event = None
        obs, self._s = self._observe()
        return obs, self._info()

    def episode_start(self) -> tuple:
        """(arc length [m], path hint, plant row, `EpisodeEvents`) after `reset`: where the
        vectorised environment takes an episode over."""
        return self._s, self._hint, self._row, self._episode

    def step(self, action):
        a0, speed_cmd = self.command(action)
        done = self.plant.advance(self.substeps, a0 * self.steer_limit, speed_cmd, MODE_DRIVE)
        return self.outcome(done, a0, speed_cmd)

    def command(self, action) -> tuple[float, float]:
        """The checked action as (a[0] clipped, speed command [m/s]): the first half of
        `step`, before the plant's physics (the vectorised environment steps all plants at once)."""
        if self.plant is None:
            raise RuntimeError("call reset() before step()")
        a0, a1 = checked_action(action)
        speed_cmd = (a1 + 1.0) * 0.5 * self.max_speed
        self._episode.command(speed_cmd, a0 * self.steer_limit, MODE_DRIVE)
        return a0, speed_cmd

    def outcome(self, done: int, a0: float, speed_cmd: float):
        """The second half of `step`, after the plant did ``done`` physics steps of the period
        commanded by (a0, speed_cmd): observation, reward, terminated, truncated, info."""
        plant = self.plant
        steer_cmd = a0 * self.steer_limit
        self._t += 1.0 / self.control_hz
        self._row = plant.observe()
        self._episode.plant_status(self._t, plant.status)
        self._episode.log(self._t, self._row, speed_cmd, steer_cmd, MODE_DRIVE)
        s_before = self._s
        obs, self._s = self._observe()
        reason = self._termination(done, speed_cmd, obs)
        reward = step_reward(obs, self._s - s_before, self.v_ref(self._t), self.control_hz, a0, self._last_a0,
                             self.reward_weights)
        self._last_a0 = a0
        terminated = reason is not None
        if terminated and reason != "course_end":
            reward -= self.weights["failure_penalty"]
        truncated = not terminated and self._t >= self.max_time - 1e-9
        info = self._info()
        if terminated or truncated:
            info["reason"] = reason or "time_limit"
        if terminated and self._event is not None:
            info["event"] = self._event.detail
        return obs, float(reward), terminated, truncated, info

    def render(self):
        """The plant's pose now as an RGB frame (H, W, 3) uint8 (``render_mode="rgb_array"``);
        None, with Gymnasium's warning, without a render mode."""
        if self.render_mode is None:
            gymnasium.logger.warn("render() called without a render_mode; make the environment with "
                                  "render_mode='rgb_array'")
            return None
        if self.plant is None:
            raise RuntimeError("call reset() before render()")
        if self._renderer is None or self._renderer_key != self._plant_key:
            self._close_renderer()
            from agro_mj.gym.rendering import frame_renderer

            (lx, ly), (x0, y0) = self._grid()
            self._renderer = frame_renderer()(self.vehicle, self.run.terrain, size=self.render_size,
                                              camera=self.camera, bounds=(x0, x0 + lx, y0, y0 + ly),
                                              cones=self._cones())
            self._renderer_key = self._plant_key
        return self._renderer.render_qpos(self.plant.qpos())

    def close(self) -> None:
        """Free the renderer's GL context (idempotent)."""
        self._close_renderer()
        super().close()

    # ------------------------------------------------------------------ internals

    def _close_renderer(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
        self._renderer, self._renderer_key = None, None

    def _cones(self) -> np.ndarray | None:
        """The course's cones (n, 3) [m] on the ground, or None."""
        cones = (self.run.course or {}).get("cones")
        if cones is None or not len(cones):
            return None
        xy = np.asarray(cones, dtype=np.float64)[:, :2]
        return np.column_stack([xy, self.run.terrain.heightfield.height(xy[:, 0], xy[:, 1])])

    def _observe(self) -> tuple[np.ndarray, float]:
        obs = np.empty(len(OBSERVATION), dtype=np.float32)
        s, self._hint = observation(self._row, self.path.points, self.path.s, self._hint, self.v_ref(self._t),
                                    BOUND, obs)
        return obs, s

    def _termination(self, done: int, speed_cmd: float, obs: np.ndarray) -> str | None:
        if done < self.substeps:
            return "fault"
        self._event = self._episode.first()
        if self._event is not None:
            return self._event.kind
        code, self._stalled = training_end(obs, self._s, self.s_end, speed_cmd, self._stalled, 1.0 / self.control_hz,
                                           self.tilt_limit, self.stall_limit, self.off_course)
        return END_REASONS[code]

    def _info(self) -> dict:
        r = self._row
        return {"t": self._t, "s": self._s, "x": float(r[_C["x"]]), "y": float(r[_C["y"]]),
                "yaw": float(r[_C["yaw"]]), "speed": float(r[_C["vx"]]), "soil": self._soil_name,
                "terrain": self._terrain_name, "bogged": self.plant.bogged}

    def _grid(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """A terrain grid covering the course with 5 m of margin (size, origin) [m]."""
        pts = self.path.points
        lo, hi = pts.min(axis=0) - 5.0, pts.max(axis=0) + 5.0
        return (float(hi[0] - lo[0]), float(hi[1] - lo[1])), (float(lo[0]), float(lo[1]))


def _check_rendering(mode, size, camera, modes) -> tuple[str | None, tuple[int, int], str]:
    """The checked render mode, size (width, height) [px] and camera."""
    if mode is not None and mode not in modes:
        raise ValueError(f"render_mode {mode!r}: one of {', '.join(modes)} (or None)")
    ok = (isinstance(size, (tuple, list)) and len(size) == 2
          and all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) and 1 <= v <= 4096 for v in size))
    if not ok:
        raise ValueError(f"render_size = {size!r}: (width, height), whole numbers of pixels in 1..4096")
    if camera not in CAMERAS:
        raise ValueError(f"camera {camera!r}: one of {', '.join(CAMERAS)}")
    return mode, (int(size[0]), int(size[1])), camera


def checked_action(action) -> tuple[float, float]:
    """(steer, speed) of an action: an array-like of shape (2,) of finite real numbers, each
    clipped to [-1, 1] (the action space); `ActionError` (a ``ValueError``) naming the shape
    and type expected otherwise (None, a scalar, a string, the wrong shape, NaN, inf)."""
    expected = "a float array of shape (2,) (steer, speed), finite, clipped to [-1, 1]"
    if action is None or isinstance(action, (str, bytes, dict)):
        raise ActionError("action", action, f"a {type(action).__name__}, not an array", expected)
    try:
        a = np.asarray(action, dtype=np.float64)
    except (TypeError, ValueError):
        raise ActionError("action", action, "not an array of numbers", expected) from None
    if a.shape != (2,):
        raise ActionError("action", action, f"shape {a.shape}, not (2,)", expected)
    if not np.isfinite(a).all():
        raise ActionError("action", action, "not finite", expected)
    return min(max(float(a[0]), -1.0), 1.0), min(max(float(a[1]), -1.0), 1.0)


def _seeded_terrain(name: str, seed: int, size, origin) -> Terrain:
    """Terrain preset ``name`` on a grid of ``size`` from ``origin`` [m]; a random preset
    (`agro_mj.terrain.presets.is_random`: roughness, ridges) drawn with ``seed``."""
    return load_terrain(name, size=size, origin=origin, **({"seed": seed} if is_random(name) else {}))


def _positive(name: str, value) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise ValueError(f"{name} = {value!r} must be a positive number")


def _choices(name: str, values, known) -> tuple:
    if values is None:
        return ()
    values = (values,) if isinstance(values, str) else tuple(values)
    bad = [v for v in values if v not in known]
    if not values or bad:
        raise ValueError(f"{name}: {bad or values!r} not known; choose from {', '.join(known)}")
    return values
