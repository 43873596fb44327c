"""The radius slips are taken at (Wong, *Theory of Ground Vehicles*, Ch. 1-2; docs/terrain.md):
on soil the undeformed radius r0 while the tyre rolls as a rigid wheel, the flat section's
distance r0 - rho from the axle when it flattens; on rigid ground the tyre's effective
rolling radius (Magic Formula). Both laws on soil."""

import math

import numpy as np
import pytest

from agro_mj import vehicle
from agro_mj.physics import contact
from agro_mj.tyre import MagicFormula
from agro_mj.terrain.soil import get_soil

R0, B = 0.135, 0.1


@pytest.fixture(scope="module")
def tyre():
    return MagicFormula.from_tir(vehicle.load("hunter_se_paper").tyre_path)


def roll(tyre, soil, p_tyre, model, kappa=0.1, v=1.0, steps=3000):
    """A wheel held at its static sinkage rolling at v with ISO slip kappa at r0: its diagnostics."""
    s = get_soil(soil)
    st = contact.static_sinkage(tyre.packed, s.packed, 245.0, R0, B, p_tyre=p_tyre, model=model)
    centre = np.array([0.0, 0.0, R0 - st.sinkage - st.deflection])
    state, diag = np.zeros(contact.N_STATE), np.zeros(contact.N_DIAG)
    row = contact.wheel_row(centre, [0.0, 1.0, 0.0], [v, 0.0, 0.0], [0.0, 0.0, 1.0])
    omega = v * (1.0 + kappa) / R0
    for _ in range(steps):
        contact.wheel_contact(tyre.packed, s.packed, row, omega, 0.0, 0.0, R0, B, 0.0, p_tyre, 0.0, 1.0, 1e-3, state,
                              diag, model)
    return diag, omega


@pytest.mark.parametrize("model", [contact.SOIL_WONG_REECE, contact.SOIL_UNIFORM])
def test_rigid_mode_slips_at_the_undeformed_radius(tyre, model):
    """Sandy loam at 260 kPa (rigid mode): the slip radius is r0 exactly and the tyre's slip
    kappa = (omega r0 - V)/V (2.3 % off with the Magic Formula's deflected radius)."""
    diag, omega = roll(tyre, "sandy_loam", 260e3, model)
    assert diag[contact.D_DEFLECTION] == 0.0 and diag[contact.D_RE] == R0
    assert diag[contact.D_KAPPA] == pytest.approx((omega * R0 - 1.0) / 1.0, rel=1e-6)
    assert float(tyre.effective_radius(245.0)) < 0.99 * R0


@pytest.mark.parametrize("model", [contact.SOIL_WONG_REECE, contact.SOIL_UNIFORM])
def test_flexible_mode_slips_at_the_flat_sections_radius(tyre, model):
    """Sandy loam at 30 kPa: the tyre flattens (deflection rho > 0) and the slip radius is
    r0 - rho."""
    diag, _ = roll(tyre, "sandy_loam", 30e3, model)
    rho = diag[contact.D_DEFLECTION]
    assert rho > 1e-4 and diag[contact.D_FLAT] > 0.0
    assert diag[contact.D_RE] == pytest.approx(R0 - rho, rel=1e-12)


def test_rigid_ground_slips_at_the_tyres_effective_rolling_radius(tyre):
    diag, omega = roll(tyre, "hard", math.inf, contact.SOIL_WONG_REECE)
    re = diag[contact.D_RE]
    assert re == pytest.approx(float(tyre.effective_radius(diag[contact.D_FZ], omega)), rel=1e-9)
    assert re < R0
