"""The soil's shear under a tread, the tyre's rigid and elastic modes on soil, and compaction
resistance at rest (issue 11), each against a named reference.

References: J. Y. Wong, *Theory of Ground Vehicles* (4th ed., 2008): Ch. 1 (slip
i = 1 - V/(Omega r)), Ch. 2 (Janosi-Hanamoto shear j = i x under a tread and (1 - i) x tan(alpha)
with a slip angle; the rigid and elastic modes of a tyre on soil, the critical ground pressure,
the elastic mode's sinkage and compaction resistance); Z. Janosi and B. Hanamoto (1961).
"""

import math

import numpy as np
import pytest
from scipy import integrate

from agro_mj.physics import contact
from agro_mj.tyre import MagicFormula
from agro_mj import vehicle
from agro_mj.terrain import soil_laws as L
from agro_mj.terrain.soil import (compaction_resistance, critical_ground_pressure, get_soil, rigid_wheel_sinkage,
                          tyre_soil_load, wong_slip)

R0, B, D = 0.135, 0.1, 0.27
UNIFORM = contact.SOIL_UNIFORM  # these laws are the uniform-pressure model's (soil_model="uniform")


def _series_mean_factor(x):
    """1 - (1 - e^-x)/x = sum_{k>=1} (-1)^(k+1) x^k / (k+1)!, summed exactly term by term."""
    return math.fsum((-1) ** (k + 1) * x ** k / math.factorial(k + 1) for k in range(1, 30))


def test_janosi_mean_factor_keeps_precision_at_tiny_shear():
    """The patch-mean factor at j down to 1e-12 m: positive and equal to its Taylor series to
    1e-12 (the form 1 - K/j (1 - e^(-j/K)) loses all digits below j ~ 1e-6 m)."""
    k_shear = 0.01
    for j in (1e-12, 1e-10, 1e-8, 1e-6, 1e-5, 1e-4, 1e-3, 0.05):
        f = L.janosi_mean_factor_k(j, k_shear)
        assert f > 0.0
        assert f == pytest.approx(_series_mean_factor(j / k_shear), rel=1e-12)
        assert L.janosi_mean_factor_k(-j, k_shear) == -f


def test_profile_factor_is_the_mean_over_a_linear_profile():
    """Mean of 1 - exp(-|j|/K) (signed) over j = a + b xi, xi in [0, 1], against quadrature;
    a = 0 is the rolling patch's mean factor, b = 0 a patch displaced as a whole."""
    k_shear = 0.01
    for a, b in ((0.0, 0.02), (0.005, 0.01), (0.02, -0.015), (-0.004, 0.01), (0.003, 1e-9), (0.0, 1e-7)):
        mean, _ = integrate.quad(lambda xi, a=a, b=b: L.janosi_hanamoto_k(a + b * xi, k_shear), 0.0, 1.0,
                                 points=[-a / b] if b and 0 < -a / b < 1 else None, epsabs=1e-15, epsrel=1e-12)
        assert L.janosi_profile_factor_k(a, b, k_shear) == pytest.approx(mean, rel=1e-8, abs=1e-14)
    assert L.janosi_profile_factor_k(0.0, 0.03, k_shear) == L.janosi_mean_factor_k(0.03, k_shear)
    assert L.janosi_profile_factor_k(0.02, 0.0, k_shear) == pytest.approx(1.0 - math.exp(-2.0), rel=1e-12)


def _steady_profile(slip_velocity, tread_speed, length, steps=20000, dt=1e-3):
    m = r = 0.0
    for _ in range(steps):
        m, r = L.shear_profile_step_k(m, r, slip_velocity, tread_speed, length, dt)
    return m, r


@pytest.mark.parametrize("kappa", [0.05, 0.3, 1.5, -0.2])
def test_rolling_shear_is_wongs_displacement(kappa):
    """Steady rolling at ISO slip kappa: the displacement at the patch's rear is Wong's
    j = i l with i = kappa/(1 + kappa) (driving and braking), and a slip angle adds
    (1 - i) l tan(alpha); the profile is linear (mean = rear / 2)."""
    v, length, tan_alpha = 2.0, 0.05, 0.1
    tread = v * (1.0 + kappa)  # Omega Re
    i = float(wong_slip(kappa))
    m, r = _steady_profile(tread - v, abs(tread), length)
    assert r == pytest.approx(i * length, rel=1e-9)
    assert m == pytest.approx(0.5 * r, rel=1e-9)
    _, ry = _steady_profile(v * tan_alpha, abs(tread), length)
    assert ry == pytest.approx((1.0 - i) * length * tan_alpha, rel=1e-9)


def test_shear_at_rest_integrates_the_slip_uncapped():
    """A wheel that does not turn (tread speed 0) shears the soil under it by the whole slip
    displacement, as one block (mean = rear), with no cap: 0.1 m after 1 s at 0.1 m/s."""
    m, r = _steady_profile(0.1, 0.0, 0.05, steps=1000)
    assert m == pytest.approx(0.1, rel=1e-12) and r == pytest.approx(0.1, rel=1e-12)


def test_shear_profile_step_is_exact():
    """Exact for constant inputs: one step of 0.1 s equals 1000 steps of 0.1 ms."""
    one = L.shear_profile_step_k(0.003, 0.004, 0.2, 3.0, 0.05, 0.1)
    m, r = 0.003, 0.004
    for _ in range(1000):
        m, r = L.shear_profile_step_k(m, r, 0.2, 3.0, 0.05, 1e-4)
    assert one == pytest.approx((m, r), rel=1e-9)


def test_compaction_resistance_is_mobilised_by_travel_not_speed():
    """The mobilised fraction depends on the distance travelled, not on the speed (no viscous
    creep at rest): the same 0.5 mm of travel at 1 m/s or at 1e-5 m/s gives the same fraction,
    and at rest it does not change."""
    fast = L.compaction_mobilisation_step_k(0.0, 1.0, 1e-3, 5e-4)
    slow = L.compaction_mobilisation_step_k(0.0, 1e-5, 1e-3, 50.0)
    assert fast == pytest.approx(slow, rel=1e-12) and fast == pytest.approx(1.0 - math.exp(-0.5), rel=1e-12)
    assert L.compaction_mobilisation_step_k(0.7, 0.0, 1e-3, 10.0) == 0.7
    assert L.compaction_mobilisation_step_k(0.7, -2.0, 1e-3, 1.0) == pytest.approx(-1.0)


def test_parked_wheel_holds_with_full_compaction_reaction_at_any_small_speed():
    """A wheel rolled onto sandy loam and stopped keeps the compaction reaction it mobilised
    whatever its (tiny) speed: the horizontal force at 1e-9 m/s equals that at 0 m/s."""
    tyre = MagicFormula.from_tir(vehicle.load("hunter_se_paper").tyre_path)
    soil = get_soil("sandy_loam").packed
    z, _, _ = contact.static_sinkage(tyre.packed, soil, 245.0, R0, B, model=UNIFORM)
    centre, axis, n = np.array([0.0, 0.0, R0 - z]), np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0])
    state = np.zeros(contact.N_STATE)
    diag = np.zeros(contact.N_DIAG)
    row = contact.wheel_row(centre, axis, [1.0, 0.0, 0.0], n)
    for _ in range(200):  # rolling forward at 1 m/s: Rc mobilised
        contact.wheel_contact(tyre.packed, soil, row, 1.0 / R0, 0.0, 0.0, R0, B, 0.0, 260e3, 0.0, 1.0, 1e-3, state,
                              diag, UNIFORM)
    assert state[contact.ST_RC] == pytest.approx(1.0)
    rc = []
    for speed in (0.0, 1e-9):
        s = state.copy()
        row = contact.wheel_row(centre, axis, [speed, 0.0, 0.0], n)
        contact.wheel_contact(tyre.packed, soil, row, speed / R0, 0.0, 0.0, R0, B, 0.0, 260e3, 0.0, 1.0, 1e-3, s, diag,
                              UNIFORM)
        rc.append(diag[contact.D_RC] * s[contact.ST_RC])
    assert rc[0] > 10.0 and rc[1] == pytest.approx(rc[0], rel=1e-6)


@pytest.mark.parametrize("name", ["dry_sand", "sandy_loam", "clayey_soil"])
def test_tyre_mode_follows_wongs_criterion(name):
    """Wong's criterion (Ch. 2): a tyre rolls as a rigid wheel when its inflation plus carcass
    pressure p_i + p_c exceeds the critical ground pressure
    p_gcr = (kc/b + kphi)^(1/(2n+1)) [3W/((3-n) b sqrt(D))]^(2n/(2n+1)), else it flattens.
    The contact's tyre on soil is rigid (no flat, no deflection) at 1.1 p_gcr and flattens at
    0.9 p_gcr (the kernel integrates the exact arc, Bekker's (3-n)/3 factor is within 6 %)."""
    soil = get_soil(name)
    tyre = MagicFormula.from_tir(vehicle.load("hunter_se_paper").tyre_path).packed
    load = 245.25
    p_gcr = float(critical_ground_pressure(soil, load, D, B))
    rigid = contact.static_sinkage(tyre, soil.packed, load, R0, B, p_tyre=1.1 * p_gcr, model=UNIFORM)
    assert rigid.equilibrium and rigid.deflection < 1e-9
    # the rigid wheel's sinkage
    assert rigid.sinkage == contact.static_sinkage(tyre, soil.packed, load, R0, B, model=UNIFORM).sinkage
    elastic = contact.static_sinkage(tyre, soil.packed, load, R0, B, p_tyre=0.9 * p_gcr, model=UNIFORM)
    assert elastic.equilibrium and elastic.deflection > 1e-5
    assert elastic.sinkage < rigid.sinkage


def test_elastic_mode_worked_example_sandy_loam():
    """Wong's elastic mode (Ch. 2) worked for the robot's wheel (W = 245.25 N, D = 0.27 m,
    b = 0.1 m) on sandy loam, k = kc/b + kphi = 1 567 740 N/m^2.7, n = 0.7:
    p_gcr = 1567740^(1/2.4) (735.75/(2.3 * 0.1 * 0.519615))^(1.4/2.4) = 381.4 * 162.35 = 61.9 kPa;
    at p_i + p_c = 260 kPa (the shipped tyre) it is rigid: sinkage = the rigid wheel's, 9.9 mm
    (Bekker). At p_i + p_c = 40 kPa it flattens: sinkage z = (p/k)^(1/n) = 5.29 mm, compaction
    resistance b p^((n+1)/n) / ((n+1) k^(1/n)) = 12.46 N, and the flat carries p over 2 a b."""
    soil = get_soil("sandy_loam")
    tyre = MagicFormula.from_tir(vehicle.load("hunter_se_paper").tyre_path)
    load, k, n = 245.25, soil.kc / B + soil.kphi, soil.n
    assert k == pytest.approx(1567740.0)
    assert float(critical_ground_pressure(soil, load, D, B)) == pytest.approx(61.9e3, rel=2e-3)
    assert tyre.ground_pressure() == 260e3  # p_c = 0: the tyre's hard-ground pressure is below p_i
    rigid = contact.static_sinkage(tyre.packed, soil.packed, load, R0, B, p_tyre=tyre.ground_pressure(), model=UNIFORM)
    assert rigid.deflection < 1e-9
    assert rigid.sinkage == pytest.approx(float(rigid_wheel_sinkage(soil, load, D, B)), rel=0.06)
    p = 40e3
    elastic = contact.static_sinkage(tyre.packed, soil.packed, load, R0, B, p_tyre=p, model=UNIFORM)
    z_wong = (p / k) ** (1.0 / n)
    assert z_wong == pytest.approx(5.29e-3, rel=2e-3)
    assert elastic.sinkage == pytest.approx(z_wong, rel=1e-6)
    rc_wong = B * p ** ((n + 1) / n) / ((n + 1) * k ** (1.0 / n))
    assert rc_wong == pytest.approx(12.46, rel=2e-3)
    assert float(compaction_resistance(soil, elastic.sinkage, B)) == pytest.approx(rc_wong, rel=1e-6)
    w, z, a = tyre_soil_load(soil, elastic.sinkage + elastic.deflection, R0, B, p)
    assert w == pytest.approx(load, rel=1e-6) and z == pytest.approx(elastic.sinkage)
    assert w > 2 * a * B * p > 0.5 * load  # the flat carries most of the load


def test_static_sinkage_says_when_there_is_no_equilibrium():
    """Snow cannot carry the robot's wheel: even sunk to its radius the rigid wheel's load
    (Bekker's pressure over the quarter circle) stays below 245 N; sandy loam carries it."""
    tyre = MagicFormula.from_tir(vehicle.load("hunter_se_paper").tyre_path).packed
    snow = get_soil("snow")
    assert float(L.soil_load_k(snow.packed, R0, R0, B, 0.0, 0.0)) < 245.0
    assert not contact.static_sinkage(tyre, snow.packed, 245.0, R0, B, model=UNIFORM).equilibrium
    assert contact.static_sinkage(tyre, get_soil("sandy_loam").packed, 245.0, R0, B, model=UNIFORM).equilibrium


def test_tyre_ground_pressure_from_the_contact_patch():
    """p_i + p_c: the MF-Swift patch (Pacejka & Besselink 2012, App. 3) at FNOMIN on rigid
    ground, a = r0 (Q_RA2 rho/r0 + Q_RA1 sqrt(rho/r0)), b = w (Q_RB2 rho/r0 + Q_RB1 (rho/r0)^(1/3)),
    by hand from the shipped file (rho = 7.90 mm: a = 26.1 mm, b = 40.9 mm, 58.6 kPa < p_i)."""
    tyre = MagicFormula.from_tir(vehicle.load("hunter_se_paper").tyre_path)
    rho = tyre.deflection_at(250.0)
    assert float(tyre.vertical_force(rho)) == pytest.approx(250.0, rel=1e-9)
    x = rho / 0.135
    a, b = tyre.contact_patch(250.0)
    assert a == pytest.approx(0.135 * (0.81974 * x + 0.60147 * math.sqrt(x)), rel=1e-12)
    assert b == pytest.approx(0.1 * (-1.4057 * x + 1.2648 * x ** (1 / 3)), rel=1e-12)
    assert 250.0 / (4 * a * b) == pytest.approx(58.6e3, rel=5e-3)
    assert tyre.ground_pressure(pressure=3.0e5) == 3.0e5


@pytest.mark.parametrize("kappa, vy", [(0.2, 0.0), (0.1, 0.15), (-0.15, 0.05)])
def test_contact_bounds_the_force_with_wongs_shear(kappa, vy):
    """A wheel rolling steadily on sandy loam (held at its static sinkage, 2 m/s, ISO slip
    kappa, lateral velocity vy): the contact length is Wong's rigid-wheel chord
    sqrt(2 r0 z - z^2), the soil's mobilised fraction is the patch mean of Janosi-Hanamoto at
    the rear displacement l sqrt(i^2 + ((1 - i) tan(alpha))^2), i = kappa/(1 + kappa) on the
    tread speed, and the horizontal force is that fraction of Mohr-Coulomb's strength."""
    tyre = MagicFormula.from_tir(vehicle.load("hunter_se_paper").tyre_path)
    soil = get_soil("sandy_loam")
    z = contact.static_sinkage(tyre.packed, soil.packed, 245.0, R0, B, model=UNIFORM).sinkage
    centre, axis, n = np.array([0.0, 0.0, R0 - z]), np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0])
    state = np.zeros(contact.N_STATE)
    diag = np.zeros(contact.N_DIAG)
    v = 2.0
    omega = v * (1.0 + kappa) / R0
    row = contact.wheel_row(centre, axis, [v, vy, 0.0], n)
    for _ in range(3000):
        contact.wheel_contact(tyre.packed, soil.packed, row, omega, 0.0, 0.0, R0, B, 0.0, 260e3, 0.0, 1.0, 1e-3, state,
                              diag, UNIFORM)
    assert diag[contact.D_FLAT] == 0.0 and diag[contact.D_DEFLECTION] == 0.0  # rigid mode at 260 kPa
    zc = diag[contact.D_SINKAGE]
    length = math.sqrt(2 * R0 * zc - zc * zc)
    assert diag[contact.D_LENGTH] == pytest.approx(length, rel=1e-4)
    tread = omega * diag[contact.D_RE]
    i = (tread - v) / tread
    j = length * math.hypot(i, vy / tread)  # (1 - i) tan(alpha) = vy / (Omega Re)
    assert diag[contact.D_SHEAR] == pytest.approx(L.janosi_mean_factor_k(j, soil.K), rel=1e-4)
    strength = L.shear_strength_k(soil.packed, B * diag[contact.D_LENGTH], diag[contact.D_FZ])
    fh = math.hypot(diag[contact.D_FX] + diag[contact.D_RC] * state[contact.ST_RC], diag[contact.D_FY])
    assert fh == pytest.approx(strength * diag[contact.D_SHEAR], rel=1e-6)
