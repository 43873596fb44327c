"""The reward and the training ends of a step (`agro_mj.gym.outcome`, compiled, shared by the
single and the vectorised environment) against the formula and the order the environment's
docstring states (`agro_mj.gym.path_follow`)."""

import math

import numpy as np
import pytest

from agro_mj.gym import outcome as O
from agro_mj.gym.path_follow import DEFAULT_WEIGHTS, OBSERVATION

NAMES = [name for name, _, _ in OBSERVATION]


def test_the_observation_indices_are_the_named_ones():
    for index, name in ((O._E_LAT, "e_lat"), (O._E_HEAD, "e_heading"), (O._VX, "vx"), (O._ROLL, "roll"),
                        (O._PITCH, "pitch"), (O._SPEED_ERR, "speed_error")):
        assert NAMES[index] == name


@pytest.mark.parametrize("seed", range(3))
def test_step_reward_is_the_documented_sum(seed):
    """progress - w_lateral (e_lat / 0.25 m)^2 - w_heading e_heading^2 - w_steer (change of a[0])^2
    - w_speed ((vx - v_ref) / v_ref)^2, progress the arc length gained over v_ref / control_hz."""
    rng = np.random.default_rng(seed)
    obs = rng.uniform(-1.0, 1.0, len(NAMES)).astype(np.float32)
    ds, v_ref, hz, a0, last = rng.uniform(0.0, 0.2), rng.uniform(0.5, 2.0), 20.0, rng.uniform(-1, 1), rng.uniform(-1, 1)
    w = DEFAULT_WEIGHTS
    e_lat, e_head, err = (float(obs[NAMES.index(n)]) for n in ("e_lat", "e_heading", "speed_error"))
    expected = (ds / (v_ref / hz) - w["lateral"] * (e_lat / 0.25) ** 2 - w["heading"] * e_head ** 2
                - w["steer"] * (a0 - last) ** 2 - w["speed"] * (err / v_ref) ** 2)
    assert O.step_reward(obs, ds, v_ref, hz, a0, last, O.weight_vector(w)) == pytest.approx(expected, rel=1e-12)


def _obs(**values):
    obs = np.zeros(len(NAMES), dtype=np.float32)
    for name, v in values.items():
        obs[NAMES.index(name)] = v
    return obs


@pytest.mark.parametrize("obs, s, stalled, code", [
    (_obs(roll=0.5, e_lat=2.0), 0.0, 0.0, O.TILT_LIMIT),  # tilt before off course
    (_obs(vx=0.0, e_lat=2.0), 0.0, 0.95, O.STALLED),  # stalled 1 s (0.95 + 0.05) before off course
    (_obs(vx=0.0), 0.0, 0.5, O.NO_END),
    (_obs(e_heading=1.6), 0.0, 0.0, O.OFF_COURSE),  # heading error above 90 deg
    (_obs(e_lat=0.5), 10.0, 0.0, O.COURSE_END),
    (_obs(e_lat=0.5), 9.0, 0.0, O.NO_END),
])
def test_training_ends_in_their_order(obs, s, stalled, code):
    """Limits: tilt 0.4 rad, stall 1 s, off course 1 m, course end at s = 10 m; commanded 1 m/s."""
    got, _ = O.training_end(obs, s, 10.0, 1.0, stalled, 0.05, 0.4, 1.0, 1.0)
    assert got == code
    assert O.training_end(_obs(roll=0.5), 0.0, 10.0, 1.0, 0.0, 0.05, math.inf, math.inf, 1.0)[0] == O.NO_END
