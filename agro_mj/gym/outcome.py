"""The reward and the training ends of one environment step (`agro_mj.gym.path_follow`'s rules,
compiled: the single environment calls them for its step, the vectorised environment for each
robot on its thread after its physics, `agro_mj.gym.vector_steps`)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

LATERAL_SCALE = 0.25  # [m]
NO_END, TILT_LIMIT, STALLED, OFF_COURSE, COURSE_END = 0, 1, 2, 3, 4
END_REASONS = (None, "tilt_limit", "stalled", "off_course", "course_end")
"""``info["reason"]`` of each training end code."""
STALL_SPEED, STALL_COMMAND = 0.05, 0.3  # [m/s]: slower than this while commanded above that is stalling
# observation indices (agro_mj.gym.path_follow.OBSERVATION)
_E_LAT, _E_HEAD, _VX, _ROLL, _PITCH, _SPEED_ERR = 0, 1, 2, 7, 8, 10


def weight_vector(weights: dict) -> np.ndarray:
    """The reward weights (lateral, heading, steer, speed) as `step_reward` takes them."""
    return np.array([weights["lateral"], weights["heading"], weights["steer"], weights["speed"]], dtype=np.float64)


@njit(cache=True)
def step_reward(obs, ds, v_ref, control_hz, a0, last_a0, weights):
    """The reward of a step before the failure penalty: the progress (arc length ``ds`` [m] over
    v_ref / control_hz, ``v_ref`` [m/s] clamped at 1e-3) less the weighted squares of the
    lateral error over `LATERAL_SCALE`, the heading error, the change of the steering action
    (``a0`` after ``last_a0``) and the speed error over v_ref."""
    v = max(v_ref, 1e-3)
    lateral = obs[_E_LAT] / LATERAL_SCALE
    steer = a0 - last_a0
    speed = obs[_SPEED_ERR] / v
    return (ds / (v / control_hz) - weights[0] * lateral * lateral - weights[1] * obs[_E_HEAD] * obs[_E_HEAD]
            - weights[2] * steer * steer - weights[3] * speed * speed)


@njit(cache=True)
def training_end(obs, s, s_end, speed_cmd, stalled, period, tilt_limit, stall_time, off_course):
    """(end code, stalled time [s]) after a step: `TILT_LIMIT` (|roll| or |pitch| above
    ``tilt_limit`` rad), `STALLED` (slower than `STALL_SPEED` while commanded above
    `STALL_COMMAND` for ``stall_time`` s; ``stalled`` the time so far, ``period`` the step's
    [s]), `OFF_COURSE` (|e_lat| above ``off_course`` m or a heading error above 90 deg),
    `COURSE_END` (arc length ``s`` at ``s_end`` [m]), or `NO_END`, in this order. Limits not
    asked for are infinite."""
    if max(abs(obs[_ROLL]), abs(obs[_PITCH])) > tilt_limit:
        return TILT_LIMIT, stalled
    stalled = stalled + period if obs[_VX] < STALL_SPEED and speed_cmd > STALL_COMMAND else 0.0
    if stalled >= stall_time:
        return STALLED, stalled
    if abs(obs[_E_LAT]) > off_course or abs(obs[_E_HEAD]) > 0.5 * math.pi:
        return OFF_COURSE, stalled
    if s >= s_end:
        return COURSE_END, stalled
    return NO_END, stalled
