"""Physics checks every plant must pass (issues 4 and 5), each against a named reference.

The same test code runs for both plants (PLANTS): a difference between them is a
difference of mechanics, not of tests.
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import agro_mj
import vehicle_by_hand as hand
from agro_mj.terrain import wong_reece as WR
from agro_mj.physics import contact
from agro_mj import vehicle
from agro_mj.tyre import MagicFormula
from agro_mj.terrain.soil import get_soil, rigid_wheel_sinkage

PLANTS = ["multibody", "analytic"]

G = 9.81


@pytest.fixture(scope="module")
def robot():
    return vehicle.load("hunter_se_paper")


def _wheels(table, signal, rows=slice(None)):
    return np.array([table[f"{signal}_{w}"].to_numpy()[rows] for w in ("fl", "fr", "rl", "rr")])


@pytest.mark.parametrize("plant", PLANTS)
def test_static_wheel_loads_match_centre_of_mass(plant, robot):
    """Statics: at rest on hard flat ground each wheel carries m g times its lever-arm share
    of the centre of mass position (vehicle.static_wheel_loads), within 2 %."""
    r = agro_mj.simulate("rest", model=plant, duration=2.0)
    fz = _wheels(r.table, "fz", slice(-50, None)).mean(axis=1)
    np.testing.assert_allclose(fz, robot.static_wheel_loads, rtol=0.02)
    assert fz.sum() == pytest.approx(robot.mass * G, rel=0.01)


@pytest.mark.parametrize("plant", PLANTS)
def test_dry_sand_sinkage_matches_bekker(plant, robot):
    """The uniform law (``soil_model=uniform``): Bekker's rigid-wheel closed form (Wong, Theory of
    Ground Vehicles): z0 = [3W / ((3-n)(kc + b kphi) sqrt(D))]^(2/(2n+1)), within 5 % for each
    wheel's load."""
    r = agro_mj.simulate("rest", model=plant, soil="dry_sand", duration=2.0, soil_model="uniform")
    sand = get_soil("dry_sand")
    fz = _wheels(r.table, "fz", slice(-50, None)).mean(axis=1)
    z = _wheels(r.table, "sinkage", slice(-50, None)).mean(axis=1)
    z0 = rigid_wheel_sinkage(sand, fz, 2 * robot.wheel_radius, robot.wheel_width)
    assert np.all(z > 1e-3)
    np.testing.assert_allclose(z, z0, rtol=0.05)


@pytest.mark.parametrize("plant", PLANTS)
def test_dry_sand_sinkage_at_rest_is_wong_and_reeces(plant, robot):
    """Wong and Reece's normal stresses at rest (`agro_mj.terrain.wong_reece`, tested against a
    quadrature): each wheel of the parked robot sinks where they carry its load, within 1 %."""
    r = agro_mj.simulate("rest", model=plant, soil="dry_sand", duration=2.0)
    sand = get_soil("dry_sand").packed
    fz = _wheels(r.table, "fz", slice(-50, None)).mean(axis=1)
    z = _wheels(r.table, "sinkage", slice(-50, None)).mean(axis=1)
    r0, b = robot.wheel_radius, robot.wheel_width
    for load, sink in zip(fz, z):
        want = brentq(lambda d, w=load: WR.wr_static_load_k(sand, d, r0, b, 0.0, 0.0, math.inf)[0] - w, 1e-6, r0)
        assert sink == pytest.approx(want, rel=0.01)


@pytest.mark.parametrize("plant", PLANTS)
def test_slope_hold_with_brakes(plant):
    """Parked with brakes on a 10 deg slope on hard ground: the chassis drifts less than
    1 cm over 10 s (after 0.5 s for the tyre deflections to build)."""
    r = agro_mj.simulate("slope_hold", model=plant, duration=10.5, slope_deg=10.0)
    t = r.table
    start = t[t.t >= 0.5].iloc[0]
    end = t.iloc[-1]
    drift = math.dist((start.x, start.y, start.z), (end.x, end.y, end.z))
    assert drift < 0.01
    assert abs(end.pitch) == pytest.approx(math.radians(10.0), abs=math.radians(1.0))


@pytest.mark.parametrize("plant", PLANTS)
def test_circle_yaw_rate_gain_matches_bicycle_model(plant, robot):
    """Linear bicycle model (Gillespie, Fundamentals of Vehicle Dynamics, Eq. 6-15):
    r / delta = (V / L) / (1 + K V^2 / (g L)), understeer gradient
    K = m g (lr/Cf - lf/Cr) / L ... here in SI: r/delta = V / (L + m V^2 (lr/Cf - lf/Cr) / L)
    with axle cornering stiffnesses by hand from the .tir (4.E25, PKY1..PKY4) at the static
    loads. Within 1 % at low lateral acceleration (R = 10 m, 2 m/s: 0.4 m/s^2)."""
    r = agro_mj.simulate("circle", model=plant, radius=10.0, speed=2.0, speed_start=2.0, duration=15.0)
    t = r.table[r.table.t > 8.0]
    gain = (t.wz / t.steer).mean()
    c_alpha = hand.cornering_stiffness(hand.Tir(robot.tyre_path), robot.static_wheel_loads)  # N/rad per tyre
    cf, cr = c_alpha[0] + c_alpha[1], c_alpha[2] + c_alpha[3]
    v = t.vx.mean()
    L = robot.wheelbase
    expected = v / (L + robot.mass * v * v * (robot.lr / cf - robot.lf / cr) / L)
    assert gain == pytest.approx(expected, rel=0.01)


def _coast_expected(robot, table, soil_name):
    """Rolling resistance (MF 6.1 My by hand from the .tir's QSY coefficients at each wheel's
    load and speed, over the loaded radius of its vertical law by hand) + compaction resistance
    (Bekker, at the measured sinkage) + aero drag (Eq. 33) + the wheels' bearing drag (MJCF
    hinge damping), divided by the translational mass plus the wheels' rotational inertia
    over R^2."""
    c = hand.Tir(robot.tyre_path)
    soil = get_soil(soil_name)
    fz = _wheels(table, "fz")
    vx = table.vx.to_numpy()
    omega = _wheels(table, "omega")
    radius = hand.loaded_radius(c, fz, omega)
    rolling = (hand.rolling_resistance_moment(c, fz, vx) / radius).sum(axis=0)
    if soil.rigid:
        compaction = 0.0
    else:
        z = _wheels(table, "sinkage")
        k = soil.kc / robot.wheel_width + soil.kphi
        compaction = (robot.wheel_width * k * z ** (soil.n + 1) / (soil.n + 1)).sum(axis=0)
    a = robot.aero
    drag = 0.5 * a.air_density * a.frontal_area * a.cd * vx**2
    bearings = (robot.wheel_spin_damping[:, None] * np.abs(omega) / radius).sum(axis=0)
    m_eq = robot.mass + (robot.wheel_spin_inertia / radius.mean(axis=1) ** 2).sum()
    return (rolling + compaction + drag + bearings) / m_eq


@pytest.mark.parametrize("plant", PLANTS)
@pytest.mark.parametrize("soil", ["hard", "sandy_loam"])
def test_coast_down_deceleration(plant, robot, soil):
    """Coast-down on flat ground (on soil by the uniform law): the measured deceleration is within 1 % of
    (rolling resistance + compaction resistance + drag + bearings) / equivalent mass
    (measured: 0.2 % on hard ground, where rolling resistance is two thirds of it, 0.2 % on
    sandy loam)."""
    r = agro_mj.simulate("coast_down", model=plant, soil=soil, speed=3.0, duration=3.0, soil_model="uniform")
    t = r.table[(r.table.t > 0.3) & (r.table.vx > 0.8)]  # rolling (it stops on soft soil)
    assert len(t) > 50
    measured = -np.polyfit(t.t, t.vx, 1)[0]
    expected = _coast_expected(robot, t, soil).mean()
    assert measured == pytest.approx(expected, rel=0.01)


def _towed_resistance(robot, soil, load, omega):
    """Wong and Reece's steady towed wheel under ``load``: the slip at which the soil's torque
    equals the bearings' drag at spin ``omega``, and the drawbar pull there (negative) [N]."""
    P, r0, b = soil.packed, robot.wheel_radius, robot.wheel_width
    out = np.zeros(WR.N_WR)

    def at(i):
        WR.steady_under_load_k(P, r0, b, load, i, 0.0, out)
        return out

    bearing = robot.wheel_spin_damping[0] * omega
    i = brentq(lambda s: at(s)[WR.WR_TORQUE] - bearing, -0.5, 0.3)
    o = at(i)
    return o[WR.WR_THRUST] - o[WR.WR_RESIST]


@pytest.mark.parametrize("plant", PLANTS)
def test_coast_down_on_soil_follows_the_towed_wong_reece_wheel(plant, robot):
    """Coasting on sandy loam by Wong and Reece's stresses: the deceleration is within 5 % of
    the four towed wheels' drawbar pull (steady, at their loads) plus the drag, over the
    equivalent mass."""
    r = agro_mj.simulate("coast_down", model=plant, soil="sandy_loam", speed=3.0, duration=3.0)
    t = r.table[(r.table.t > 0.3) & (r.table.vx > 0.8)]
    assert len(t) > 50
    measured = -np.polyfit(t.t, t.vx, 1)[0]
    soil = get_soil("sandy_loam")
    loads, omegas = _wheels(t, "fz").mean(axis=1), _wheels(t, "omega").mean(axis=1)
    resist = -sum(_towed_resistance(robot, soil, w, o) for w, o in zip(loads, omegas))
    a = robot.aero
    drag = (0.5 * a.air_density * a.frontal_area * a.cd * t.vx.to_numpy() ** 2).mean()
    m_eq = robot.mass + (robot.wheel_spin_inertia / robot.wheel_radius ** 2).sum()
    assert measured == pytest.approx((resist + drag) / m_eq, rel=0.05)


@pytest.mark.parametrize("plant", PLANTS)
def test_no_energy_gain_without_drive_or_resistances(plant):
    """Conservation: with the motors idle and rolling, compaction and aero resistances off
    the robot's mechanical energy (kinetic + gravitational + springs) never grows over 10 s
    (the tyres only dissipate)."""
    from agro_mj.run.simulation import make_plant
    from agro_mj.physics.drivetrain import MODE_COAST
    from agro_mj.terrain.presets import load_terrain
    from agro_mj.terrain.soilmap import SoilMap

    v = vehicle.load("hunter_se_paper")
    p = make_plant(plant, v, load_terrain("flat"), SoilMap.uniform(get_soil("hard")), 1e-3, resistances=False)
    p.reset(speed=2.0)
    e0 = p.energy()
    energies = [e0]
    for _ in range(100):
        p.advance(100, 0.05, 0.0, MODE_COAST)
        energies.append(p.energy())
    energies = np.array(energies)
    assert energies.max() <= e0 * (1 + 1e-4)
    assert energies[-1] < e0


def _arc_factor(n):
    """int_0^1 (1 - t^2)^n dt = sqrt(pi) Gamma(n+1) / (2 Gamma(n+3/2)): the leading-arc
    integral of Bekker's pressure under a rigid wheel at small sinkage (parabolic rim)."""
    return math.sqrt(math.pi) * math.gamma(n + 1) / (2 * math.gamma(n + 1.5))


@pytest.mark.parametrize("name", ["dry_sand", "sandy_loam", "clayey_soil", "heavy_clay", "snow"])
def test_static_sinkage_kernel_matches_closed_form_every_soil(robot, name):
    """Rigid wheel at light load (z/D ~ 1 %) on every preset: the contact's force balance gives
    the small-sinkage closed form z0 = [W / (b k sqrt(D) I(n))]^(2/(2n+1)), k = kc/b + kphi,
    I(n) the leading-arc integral, within 3 %; and the compaction resistance
    Rc = b k z^(n+1)/(n+1) (Bekker) at that sinkage within 3 %.

    Bekker's printed closed form (DESIGN.md) replaces I(n) by (3-n)/3, exact only for n = 0
    and 1: for these presets its sinkage differs from the exact arc integral by the factor
    [((3-n)/3) / I(n)]^(2/(2n+1)) (checked here too), e.g. +6 % for clayey soil (n = 0.5);
    docs/terrain.md and the contact docstring say so."""
    r0, b = robot.wheel_radius, robot.wheel_width
    soil = get_soil(name)
    n, k, d = soil.n, soil.kc / b + soil.kphi, 2 * r0
    z_target = 0.01 * d
    load = b * k * math.sqrt(d) * z_target ** (n + 0.5) * _arc_factor(n)
    z, rho, _ = contact.static_sinkage(MagicFormula.from_tir(robot.tyre_path).packed, soil.packed, load, r0, b,
                                      model=contact.SOIL_UNIFORM)
    assert rho < 0.05 * z
    assert z == pytest.approx(z_target, rel=0.03)
    rc = contact.compaction_resistance(soil.packed, z, b, 0.0, 0.0)
    assert rc == pytest.approx(b * k * z_target ** (n + 1) / (n + 1), rel=0.03)
    bekker = float(rigid_wheel_sinkage(soil, load, d, b))
    ratio = (((3 - n) / 3) / _arc_factor(n)) ** (2 / (2 * n + 1))
    assert z / bekker == pytest.approx(ratio, rel=0.03)


def test_dry_sand_sinkage_kernel_matches_bekker_closed_form(robot):
    """Bekker's printed closed form (DESIGN.md), where its (3-n)/3 factor is close to the arc
    integral (dry sand, n = 1.1): rigid wheel at light load within 3 %."""
    r0, b = robot.wheel_radius, robot.wheel_width
    sand = get_soil("dry_sand")
    for load in (20.0, 60.0):
        z, _, _ = contact.static_sinkage(MagicFormula.from_tir(robot.tyre_path).packed, sand.packed, load, r0, b,
                                          model=contact.SOIL_UNIFORM)
        assert z == pytest.approx(float(rigid_wheel_sinkage(sand, load, 2 * r0, b)), rel=0.03)


def test_hard_ground_has_no_sinkage(robot):
    """On `hard` the soil does not yield: sinkage below 1 mm (zero) and the wheel load is the tyre's."""
    tyre = MagicFormula.from_tir(robot.tyre_path)
    z, rho, _ = contact.static_sinkage(tyre.packed, get_soil("hard").packed, 250.0, robot.wheel_radius,
                                       robot.wheel_width)
    assert z < 1e-3
    assert float(tyre.vertical_force(rho)) == pytest.approx(250.0, rel=1e-6)


def test_sinkage_rises_with_load_and_falls_with_stiffer_soil(robot):
    """Bekker's law is monotonic: more load sinks deeper; a stiffer soil sinks less."""
    tyre = MagicFormula.from_tir(robot.tyre_path)
    r0, b = robot.wheel_radius, robot.wheel_width
    sand = get_soil("dry_sand")
    zs = [contact.static_sinkage(tyre.packed, sand.packed, w, r0, b)[0] for w in (100.0, 200.0, 400.0)]
    assert zs[0] < zs[1] < zs[2]
    stiffer = sand.packed.copy()
    from agro_mj.terrain.soil import S_KPHI

    stiffer[S_KPHI] *= 3
    assert contact.static_sinkage(tyre.packed, stiffer, 200.0, r0, b)[0] < zs[1]


def test_sand_traction_below_hard_ground(robot):
    """Loose sand cannot give asphalt traction: at 20 % slip the drive force on dry sand is
    below the tyre's on hard ground (Mohr-Coulomb shear strength bound)."""
    tyre = MagicFormula.from_tir(robot.tyre_path)
    r0, b = robot.wheel_radius, robot.wheel_width

    def drive_force(soil_name):
        soil = get_soil(soil_name).packed
        z, rho, _ = contact.static_sinkage(tyre.packed, soil, 250.0, r0, b)
        state = np.zeros(contact.N_STATE)
        diag = np.zeros(contact.N_DIAG)
        vx = 1.0
        row = contact.wheel_row([0.0, 0.0, r0 - z - rho], [0.0, 1.0, 0.0], [vx, 0.0, 0.0], [0.0, 0.0, 1.0])
        for _ in range(3000):  # let the relaxation states settle
            contact.wheel_contact(tyre.packed, soil, row, 1.2 * vx / r0, 0.0, 0.0, r0, b, 0.0, 260e3, 0.0, 0.0, 1e-3,
                                  state, diag)
        return diag[contact.D_FX], diag[contact.D_FZ]

    fx_sand, fz_sand = drive_force("dry_sand")
    fx_hard, fz_hard = drive_force("hard")
    assert fx_sand / fz_sand < fx_hard / fz_hard
    assert fx_sand > 0


# --------------------------------------------------------------------------- shared kernels


def test_speed_targets_follow_rigid_body_turn_kinematics(robot):
    """Electronic differential, rigid-body kinematics: turning about the instantaneous centre
    on the rear-axle line at R = L / tan(delta_s) from the rear-axle centre, yaw rate v / R,
    each wheel's ground speed is the yaw rate times its distance to that centre."""
    from agro_mj.physics.drivetrain import CS_DELTA, CS_TARGET0, new_chassis_state, pack_chassis, speed_targets

    rr = 0.16
    cp = pack_chassis(robot, rr)
    cs = new_chassis_state()
    p = robot.corner_positions
    x_rear = 0.5 * (p[2, 0] + p[3, 0])
    for speed, delta in ((1.5, 0.0), (2.0, 0.2), (2.0, -0.3), (-1.0, 0.25)):
        cs[CS_DELTA] = delta
        speed_targets(cp, cs, speed)
        targets = cs[CS_TARGET0:CS_TARGET0 + 4]
        if delta == 0.0:
            expected = np.full(4, speed / rr)
        else:
            radius = robot.wheelbase / math.tan(delta)  # > 0: centre on the left
            distance = np.hypot(p[:, 0] - x_rear, radius - p[:, 1])
            expected = np.sign(speed) * abs(speed / radius) * distance / rr
        np.testing.assert_allclose(targets, expected, rtol=1e-12)


def test_wheel_on_ground_kernel_reads_the_ground_under_each_wheel(robot):
    """The one wheel-on-ground kernel: each wheel gets the soil of the map under it (a
    dry-sand patch sinks, the hard ground around it does not, Bekker's law), the same wrench
    as the contact law fed with the terrain queries by hand; ruts are written only on a
    committed step; a non-finite wheel is reported by index."""
    from agro_mj.physics.wheel_ground import (W_AXIS, W_CENTRE, W_FORCE, W_VC, W_VEL, W_YAW, N_WHEEL_ROW,
                                              pack_contact, pack_ground, pack_tyres, wheels_on_ground)
    from agro_mj.terrain.heightfield import hf_height_normal
    from agro_mj.terrain.presets import load_terrain
    from agro_mj.terrain.ruts import RutMap
    from agro_mj.terrain.soilmap import SoilMap

    hf = load_terrain("flat").heightfield.copy()
    ruts = RutMap.like(hf)
    soils = SoilMap.patch(get_soil("hard"), get_soil("dry_sand"), centre=(2.0, 0.0), radius=0.5, edge_width=0.0,
                          size=(10.0, 4.0), resolution=0.1, origin=(-2.0, -2.0))
    ground = pack_ground(hf, soils, ruts)
    tyre = MagicFormula.from_tir(robot.tyre_path)
    r0, b = robot.wheel_radius, robot.wheel_width
    tyres = pack_tyres(tyre.packed, r0, b, True, True, None)
    rows = np.zeros((4, N_WHEEL_ROW))
    x = np.array([0.0, 2.0, 4.0, 2.0])  # wheels 1 and 3 in the sand patch
    rows[:, W_CENTRE] = x
    rows[:, W_CENTRE + 2] = r0 - 0.01
    rows[:, W_AXIS + 1] = 1.0
    rows[:, W_VEL] = 1.0
    spin = np.full(4, 1.0 / r0)
    heights0 = hf.heights.copy()

    contact_state = pack_contact()
    for _ in range(50):  # let the sinkage settle under the step's memory
        assert wheels_on_ground(ground, tyres, contact_state, rows, spin, 1e-3, False) == (-1, 0)
    np.testing.assert_array_equal(hf.heights, heights0)  # nothing committed: the ground is untouched
    sinkage = contact_state[1][:, contact.D_SINKAGE]
    assert sinkage[1] > 1e-3 and sinkage[3] > 1e-3
    assert sinkage[0] == 0.0 and sinkage[2] == 0.0

    # by hand: the same queries and the contact law, from the same state
    state_hand = contact_state[0].copy()
    assert wheels_on_ground(ground, tyres, contact_state, rows, spin, 1e-3, False)[0] == -1
    for k in range(4):
        h, nx, ny, nz = hf_height_normal(heights0, hf.meta, x[k], 0.0)
        soil = soils.soil_at(x[k], 0.0)
        diag = np.empty(contact.N_DIAG)
        # no wheel rates: the contact centre moves with the wheel centre, the wheel plane does not yaw
        np.testing.assert_array_equal(rows[k, W_VC:W_VC + 3], rows[k, W_VEL:W_VEL + 3])
        assert rows[k, W_YAW] == 0.0
        row = contact.wheel_row(rows[k, W_CENTRE:W_CENTRE + 3], rows[k, W_AXIS:W_AXIS + 3],
                                rows[k, W_VEL:W_VEL + 3], [nx, ny, nz])
        contact.wheel_contact(tyre.packed, soil, row, spin[k], 0.0, h, r0, b, 0.0, math.inf, 0.0, 1.0, 1e-3,
                              state_hand[k], diag)
        np.testing.assert_allclose(rows[k, W_FORCE:W_FORCE + 3], row[W_FORCE:W_FORCE + 3], rtol=1e-12, atol=1e-12)
    assert wheels_on_ground(ground, tyres, contact_state, rows, spin, 1e-3, True) == (-1, 0)
    dug = hf.heights < heights0  # committed: the sand keeps a rut, the hard ground none
    assert dug.any() and ruts.depth.max() > 0.0
    xs = hf.meta[0] + hf.meta[2] * np.nonzero(dug)[1]
    assert np.all(np.abs(xs - 2.0) < 0.5)

    rows[2, W_VEL] = math.nan
    bad, _ = wheels_on_ground(ground, tyres, pack_contact(), rows, spin, 1e-3, False)
    assert bad == 2


@pytest.mark.parametrize("plant", PLANTS)
def test_named_observation_is_the_observed_row(plant, robot):
    from agro_mj.plants.layout import PLANT_COLUMNS
    from agro_mj.run.simulation import make_plant
    from agro_mj.terrain.presets import load_terrain
    from agro_mj.terrain.soilmap import SoilMap

    p = make_plant(plant, robot, load_terrain("flat"), SoilMap.uniform(get_soil("hard")), 1e-3)
    p.reset(speed=1.0)
    p.advance(20, 0.1, 1.0, 0)
    obs = p.observation()
    assert list(obs) == list(PLANT_COLUMNS)
    row = p.observe().copy()
    for name in ("x", "y", "yaw", "vx", "steer", "fz_rl", "torque_fl"):
        assert obs[name] == row[PLANT_COLUMNS.index(name)]
    assert obs["vx"] == pytest.approx(1.0, abs=0.2)
