"""The robot at rest on its springs and tyres (`agro_mj.vehicle.statics`).

References: the axle loads of a rigid body at rest on level ground (lever rule,
`Vehicle.static_wheel_loads`); the linear quasi-static roll model of a vehicle on springs and
tyres in series (Gillespie, Fundamentals of Vehicle Dynamics, 1992, ch. 8: roll stiffness
K_phi = sum k_eff y^2, k_eff = k_s k_t / (k_s + k_t)): on a slope theta the body rolls by
phi = W h theta / (K_phi - W h) relative to the ground, and the uphill wheels unload at
tan(theta) = (t / 2h) (1 - W h / K_phi), the rigid atan(t / 2h) reduced by the compliance."""

import math

import numpy as np
import pytest

from agro_mj import constants as C
from agro_mj.tyre import MagicFormula
from agro_mj.vehicle import load
from agro_mj.vehicle import statics as S


@pytest.fixture(scope="module")
def robot():
    v = load("hunter_se_paper")
    ks = v.suspension.stiffness
    kt = MagicFormula.shared(v.tyre_path).vertical_stiffness
    k_eff = ks * kt / (ks + kt)
    k_phi = float(np.sum(k_eff * v.corner_positions[:, 1] ** 2))
    return v, k_phi, v.mass * C.GRAVITY * v.cog_height


def test_level_ground_carries_the_lever_rule_loads(robot):
    v, _, _ = robot
    pose = S._tilted(v, "roll", 0.0, S._tyre_law(v))
    assert pose.solved
    assert np.allclose(pose.load, v.static_wheel_loads, rtol=1e-6)
    assert abs(pose.roll) < 1e-9 and np.all(pose.deflection > 0.0)


def test_small_slope_roll_is_the_linear_roll_model(robot):
    v, k_phi, wh = robot
    theta = math.radians(2.0)
    pose = S._tilted(v, "roll", theta, S._tyre_law(v))
    relative = abs(pose.roll) - theta  # rolled towards the valley beyond the ground's slope
    expected = wh * theta / (k_phi - wh)
    assert relative == pytest.approx(expected, rel=0.10)  # the model leaves out the unsprung masses' 18 kg


def test_tip_over_is_the_compliant_closed_form_below_the_rigid_one(robot):
    v, k_phi, wh = robot
    half_track = 0.5 * abs(v.corner_positions[0, 1] - v.corner_positions[1, 1])
    rigid = math.atan(half_track / v.cog_height)
    compliant = math.atan(half_track / v.cog_height * (1.0 - wh / k_phi))
    slope_roll, _ = v.tip_over_angles
    assert v.rigid_tip_over_angles[0] == pytest.approx(rigid, abs=1e-9)
    assert abs(slope_roll - compliant) < math.radians(1.0)
    assert slope_roll < rigid - math.radians(5.0)
    assert v.tip_over_angle == min(v.tip_over_angles)
    roll_at_tip, _ = v.tip_over_attitude
    assert slope_roll < roll_at_tip  # the chassis rolls beyond the slope before it tips


def test_robots_equal_in_what_the_statics_read_share_one_tip_over(robot, tmp_path):
    """A ``fit vehicle`` candidate (another LKY, QSY1: not read by the vertical law; another yaw
    inertia) shares the base's tip-over, which equals its own solve bit for bit; another vertical
    coefficient (Q_FZ2) makes another key."""
    from agro_mj.fit.vehicle_files import write_vehicle

    base = robot[0]
    lateral = load(write_vehicle(base, tmp_path / "lky", name="lky", tyre_values={"LKY": 0.8, "QSY1": 0.05}))
    stiffer = load(write_vehicle(base, tmp_path / "qfz2", name="qfz2", tyre_values={"Q_FZ2": 20.0}))
    assert S.statics_key(lateral) == S.statics_key(base) != S.statics_key(stiffer)
    assert S.tip_over(lateral) == S._tip_over(lateral) == base.tip_over  # frozen dataclass: equal floats
    heavy = load(write_vehicle(base, tmp_path / "izz", name="izz", izz=1.3 * base.inertia[2, 2]))
    assert S.statics_key(heavy) == S.statics_key(base) and S._tip_over(heavy) == base.tip_over
