"""MF 6.1 turn slip (Pacejka & Besselink 2012, §4.3.3, 4.75-4.106) against the book's closed
forms, on the public sample tyre (it carries [TURNSLIP_COEFFICIENTS]).

Spin phi = (psi_dot + (1 - eps_gamma) Omega sin(gamma)) / V' and turn slip
phi_t = -psi_dot / V', V' = max(|Vcx|, VXLOW) (`agro_mj.tyre.kernel.turn_slip`).
"""

import math

import numpy as np
import pytest

from agro_mj.tyre import MagicFormula, read_tir
from agro_mj.tyre import kernel
from agro_mj.tyre import params as tp
from agro_mj.tyre.packing import pack, turn_slip_problem


@pytest.fixture(scope="module")
def on(sample_tir):
    return MagicFormula.from_tir(sample_tir)


@pytest.fixture(scope="module")
def off(on):
    return on.with_turn_slip(False)


@pytest.fixture(scope="module")
def c(on):
    return {name: float(on.packed[i]) for i, name in enumerate(tp.NAMES)}


def test_on_by_default_where_the_file_has_the_coefficients(sample_tir, tmp_path, on):
    """The sample has [TURNSLIP_COEFFICIENTS]: turn slip on; without PHYP1 it is off, and
    switching it on is refused naming the key."""
    assert on.turn_slip and not on.with_turn_slip(False).turn_slip
    text = "".join(line for line in sample_tir.read_text().splitlines(keepends=True) if not line.startswith("PHYP1"))
    stripped = tmp_path / "no_turn_slip.tir"
    stripped.write_text(text)
    tir = read_tir(stripped)
    assert "PHYP1" in turn_slip_problem(tir)
    mf = MagicFormula.from_tir(stripped)
    assert not mf.turn_slip and pack(tir)[tp.I_DRV_TURN_SLIP] == 0.0
    with pytest.raises(ValueError, match="PHYP1"):
        mf.with_turn_slip(True)


def test_zeta_is_one_without_spin(on, off):
    """phi = 0 (no yaw rate, no camber): every zeta is 1 and S_Hyphi, D_rphi are 0, so the
    forces and moments are those of the model without turn slip (book: zeta_i = 1 when
    phi = 0), over combined slip, loads and speeds."""
    fz, kappa, alpha = np.meshgrid([2000.0, 6752.0, 9000.0], np.linspace(-0.3, 0.3, 7), np.linspace(-0.3, 0.3, 7))
    for vx in (0.5, 20.0):
        a = on.steady_state(fz, kappa, alpha, 0.0, vx=vx, psi_dot=0.0)
        b = off.steady_state(fz, kappa, alpha, 0.0, vx=vx)
        for x, y in zip((a.fx, a.fy, a.mz, a.mx, a.my), (b.fx, b.fy, b.mz, b.mx, b.my)):
            np.testing.assert_allclose(x, y, rtol=1e-12, atol=1e-9)


def test_spin_slips_low_speed_limit(on, c):
    """phi_t = -psi_dot / V' with the singularity-protected V' = max(|Vcx|, VXLOW): finite
    at standstill, continuous through VXLOW, the book's -psi_dot / Vcx above it."""
    P = on.packed
    for vx in (0.0, 0.3, 0.999 * c["VXLOW"], c["VXLOW"], 5.0, 20.0):
        phi, phi_t, eps_g = kernel.spin_slips(P, 0.4, 0.0, vx, 0.1)
        assert phi_t == pytest.approx(-0.4 / max(vx, c["VXLOW"]), rel=1e-12)
        assert phi == -phi_t
        assert eps_g == pytest.approx(c["PECP1"] * (1 + c["PECP2"] * 0.1), rel=1e-12)


def test_turning_moment_at_standstill(on, c):
    """Zero speed, wheel turning about the normal at psi_dot: Mz = D_rphi =
    D_Drphi sin(C_Drphi atan(B_Drphi R0 phi)), phi = psi_dot / VXLOW (4.93-4.99); for fast
    turning it tends to the turning moment at constant turning and zero speed
    M_zphiinf = QCRP1 |muy| R0 Fz sqrt(Fz/Fz0') LMP (4.95), opposing the turn."""
    fz = 6752.0
    dfz, r0 = 0.0, c["UNLOADED_RADIUS"]
    muy = c["PDY1"] * c["LMUY"]
    mzp_inf = c["QCRP1"] * muy * r0 * fz * c["LMP"]
    ddrp = mzp_inf / math.sin(0.5 * math.pi * c["QDRP1"])
    kzgr0 = fz * r0 * (c["QDZ8"] + c["QDZ9"] * dfz) * c["LKZC"] * c["LMUY"]
    bdrp = kzgr0 / (c["QDRP1"] * ddrp * (1 - c["PECP1"]))
    rates = np.array([-50.0, -3.0, -0.5, 0.5, 3.0, 50.0])
    mz = on.steady_state(fz, 0.0, 0.0, 0.0, vx=0.0, psi_dot=rates, omega=0.0).mz
    expected = ddrp * np.sin(c["QDRP1"] * np.arctan(bdrp * r0 * rates / c["VXLOW"]))
    np.testing.assert_allclose(mz, expected, rtol=1e-12)
    assert np.all(np.sign(mz) == -np.sign(rates))
    np.testing.assert_allclose(mz[[0, -1]], [mzp_inf, -mzp_inf], rtol=0.005)


def test_peak_side_force_falls_with_spin_by_zeta2(on, c):
    """The peak of Fy0 is Dy zeta2, zeta2 = cos(atan(B_yphi (R0|phi| + PDYP4 sqrt(R0|phi|))))
    (4.77-4.78): the mean of the positive and negative peaks, Dy (the vertical shift SVy
    cancels, S_Hyphi only shifts the curve), falls by zeta2 (and likewise Fx0's peak by
    zeta1 = cos(atan(B_xphi R0 phi)), 4.105)."""
    fz, vx = 6752.0, 20.0
    alpha = np.linspace(-0.9, 0.9, 36001)
    kappa = np.linspace(-0.9, 0.9, 36001)

    def mean_peak(x):
        return 0.5 * (x.max() - x.min())

    fy_base = mean_peak(on.steady_state(fz, 0.0, alpha, vx=vx).fy)
    fx_base = mean_peak(on.steady_state(fz, kappa, 0.0, vx=vx).fx)
    r0 = c["UNLOADED_RADIUS"]
    for r0_phi in (0.1, 0.4, 1.0):
        psi_dot = r0_phi / r0 * vx
        fy = mean_peak(on.steady_state(fz, 0.0, alpha, vx=vx, psi_dot=psi_dot).fy)
        fx = mean_peak(on.steady_state(fz, kappa, 0.0, vx=vx, psi_dot=psi_dot).fx)
        zeta2 = 1 / math.sqrt(1 + (c["PDYP1"] * (r0_phi + c["PDYP4"] * math.sqrt(r0_phi))) ** 2)
        zeta1 = 1 / math.sqrt(1 + (c["PDXP1"] * r0_phi) ** 2)
        assert fy / fy_base == pytest.approx(zeta2, rel=2e-4)
        assert fx / fx_base == pytest.approx(zeta1, rel=2e-4)
        assert zeta2 < 1.0 and zeta1 < 1.0


def test_camber_stiffness_kept_in_turn_slip_mode(on, off, c):
    """In turn-slip mode the camber force comes from the spin's camber part through
    S_Hyphi with K_yRphi0 = Kyg0 / (1 - eps_gamma) (4.89), built to keep the camber
    stiffness: for a wheel rolling at Omega = Vx / R0, dFy/dgamma and dMz/dgamma at
    gamma = 0 equal the model's without turn slip (to the curvature at the small shifts)."""
    fz, vx, h = 6752.0, 20.0, 1e-4
    omega = vx / c["UNLOADED_RADIUS"]
    gammas = np.array([-h, h])
    a = on.steady_state(fz, 0.0, 0.0, gammas, vx=vx, omega=omega)
    b = off.steady_state(fz, 0.0, 0.0, gammas, vx=vx)
    k_on, k_off = np.diff(a.fy)[0] / (2 * h), np.diff(b.fy)[0] / (2 * h)
    assert k_on == pytest.approx(k_off, rel=1e-3)
    assert k_off < 0  # ISO-W: leaning right (gamma > 0) pushes right
    # the residual torque's camber part likewise, through D_rphi and K_zgr0 (4.98-4.99)
    assert np.diff(a.mz)[0] == pytest.approx(np.diff(b.mz)[0], rel=1e-3)


def test_turning_and_leaning_act_alike_through_the_spin(on, c):
    """ISO-W signs and the camber reduction eps_gamma (4.76, 4.90): a wheel turning left
    (psi_dot > 0) at zero slip angle pushes right, as one leaning right (gamma > 0) does,
    the lean counting (1 - eps_gamma) of the same spin Omega sin(gamma); a rolling cone
    (psi_dot = -Omega sin(gamma), the free path of a leaning wheel) keeps the spin
    -eps_gamma Omega sin(gamma) / V (small spins: Fy proportional to phi)."""
    fz, vx = 6752.0, 10.0
    omega = vx / c["UNLOADED_RADIUS"]
    base = on.steady_state(fz, 0.0, 0.0, 0.0, vx=vx, omega=omega).fy
    gamma = 0.01
    turn = on.steady_state(fz, 0.0, 0.0, 0.0, vx=vx, psi_dot=omega * math.sin(gamma), omega=omega).fy - base
    lean = on.steady_state(fz, 0.0, 0.0, gamma, vx=vx, omega=omega).fy - base
    cone = on.steady_state(fz, 0.0, 0.0, gamma, vx=vx, psi_dot=-omega * math.sin(gamma), omega=omega).fy - base
    eps = c["PECP1"]
    assert turn < 0 and lean < 0 and 0 < eps < 1
    assert lean == pytest.approx((1 - eps) * turn, rel=0.02)
    assert cone == pytest.approx(-eps * turn, rel=0.02)


def test_reversing_mirrors_the_forward_turn(on):
    """Reversing is the forward model in the frame turned 180° about z: a wheel reversing
    at -V with (kappa, alpha, gamma, Omega) turning at psi_dot gives -Fx, -Fy and the same
    Mz as the wheel going forward at V with (-kappa, -alpha, -gamma, -Omega)."""
    fz, v, psi = 5000.0, 4.0, 0.7
    back = on.steady_state(fz, 0.05, 0.04, 0.02, vx=-v, psi_dot=psi, omega=-v / 0.39)
    ahead = on.steady_state(fz, -0.05, -0.04, -0.02, vx=v, psi_dot=psi, omega=v / 0.39)
    assert back.fx == pytest.approx(-ahead.fx, rel=1e-12)
    assert back.fy == pytest.approx(-ahead.fy, rel=1e-12)
    assert back.mz == pytest.approx(ahead.mz, rel=1e-12)
