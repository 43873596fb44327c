"""Each rule once (issue 25): the Ackermann angles' rates, the steering limit, "is this terrain
random?" and the writer of vehicle.toml each have one implementation, checked here against an
independent statement of the rule, and every reader uses it."""

import math
import tomllib

import numpy as np
import pytest

from agro_mj.physics.drivetrain import CP_DMAX, ackermann, ackermann_rates, pack_chassis, steer_limit
from agro_mj.scenarios.parameters import Limits
from agro_mj.terrain.presets import is_random, load_terrain
from agro_mj.vehicle import load
from agro_mj.vehicle.documents import MODEL_KEYS, model_section, repointed_toml


@pytest.mark.parametrize("delta_s", [-0.3, -0.05, 0.0, 0.1, 0.35])
def test_ackermann_rates_are_the_derivative_of_eqs_1_2(delta_s):
    """d(delta)/dt = d(delta)/d(delta_s) * rate, with the derivative of Eqs. 1-2 in closed form:
    delta = atan(2 L t / (2 L -+ B t)), t = tan(delta_s)."""
    L, B, rate = 0.89, 0.35, 0.7
    t = math.tan(delta_s)
    expected = []
    for sign in (-1.0, 1.0):  # left (inner for delta_s > 0), right
        u = 2 * L * t / (2 * L + sign * B * t)
        expected.append(4 * L * L / (2 * L + sign * B * t) ** 2 * (1 + t * t) / (1 + u * u) * rate)
    dfl, dfr, ddfl, ddfr = ackermann_rates(delta_s, rate, L, B)
    assert (dfl, dfr) == ackermann(delta_s, L, B)
    np.testing.assert_allclose([ddfl, ddfr], expected, rtol=1e-5)


def test_the_steering_limit_puts_the_inner_wheel_at_its_limit():
    v = load("hunter_se_paper")
    limit = steer_limit(v)
    inner, _ = ackermann(limit, v.wheelbase, v.steering.kingpin_track)
    assert inner == pytest.approx(v.steering.max_inner_angle, rel=1e-12)
    # every reader has the same number: the chassis kernel's saturation and the scenarios' limits
    assert pack_chassis(v, v.wheel_radius)[CP_DMAX] == limit
    assert Limits.of(v).max_steer == limit


def test_is_random_names_the_presets_with_a_seeded_layer():
    assert is_random("iso_c") and not is_random("flat")
    assert not is_random("field.npy") and not is_random("no_such_preset")
    a = load_terrain("iso_c", seed=1).heightfield.heights
    b = load_terrain("iso_c", seed=2).heightfield.heights
    assert not np.array_equal(a, b)  # the seed reaches the random layer


def test_a_seed_on_a_terrain_that_is_not_random_is_refused():
    from agro_mj.run.description import describe
    from agro_mj.run.ground import TerrainSeedError

    with pytest.raises(TerrainSeedError, match="not random"):
        describe("straight", terrain="flat", terrain_seed=3)


def test_one_writer_of_vehicle_toml(tmp_path):
    """A derived robot's vehicle.toml has the base's tables unchanged and a [model] table
    written by the same function as a generated robot's."""
    base = load("hunter_se_paper")
    text = base.toml_path.read_text(encoding="utf-8")
    model = {"name": "copy", "mjcf": "../a.xml", "scene": "../s.xml", "tyre": "t.tir"}
    out = repointed_toml(text, base.toml_path, model, ("derived",))
    assert out.startswith("# derived\n") and model_section(**model) in out
    new, old = tomllib.loads(out), tomllib.loads(text)
    assert new.pop("model") == model and set(MODEL_KEYS) == set(old.pop("model"))
    assert new == old
    assert model_section(base.name, f"{base.name}.xml", "scene.xml", "tyre.tir") in text  # the generator's
    with pytest.raises(ValueError, match="no \\[model\\] table"):
        repointed_toml("[drive]\nmax_speed = 1.0\n", "robot.toml", model)
