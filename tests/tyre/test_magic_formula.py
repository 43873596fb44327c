"""Magic Formula 6.1 steady state, vertical force, radius, relaxation lengths and the
scaled robot tyre files, against closed forms of Pacejka & Besselink (2012) §4.3.2 and
an independent NumPy transcription of the pure-slip equations 4.E9-4.E30."""

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from agro_mj.tyre import MagicFormula, TyreForces, read_tir, scale_tir
from agro_mj.tyre import kernel
from agro_mj.tyre import params as tp

MODELS = Path(__file__).resolve().parents[2] / "models"


@pytest.fixture(scope="module")
def mf(sample_tir):
    """The sample without turn slip (all zeta = 1: the equations these tests transcribe;
    tests/test_turn_slip.py has turn slip)."""
    return MagicFormula.from_tir(sample_tir).with_turn_slip(False)


@pytest.fixture(scope="module")
def c(mf):
    """The sample's coefficients by name (SI)."""
    return {name: float(mf.packed[i]) for i, name in enumerate(tp.NAMES)}


# ---------------------------------------------------------------- independent reference

def book_pure_slip(c, fz, kappa, alpha, gamma, p):
    """Fx0(kappa), Fy0(alpha) written directly from Pacejka (2012) 4.E1-4.E30 (vx > 0,
    no turn slip, Amu = 1, LMUV = 0), NumPy, independent of the kernel."""
    fz0p = c["LFZO"] * c["FNOMIN"]
    dfz = (fz - fz0p) / fz0p                                                      # 4.E2a
    dpi = (p - c["NOMPRES"]) / c["NOMPRES"]                                       # 4.E2b
    a_s, g_s = np.tan(alpha), np.sin(gamma)                                       # 4.E3, 4.E4
    # longitudinal
    shx = (c["PHX1"] + c["PHX2"] * dfz) * c["LHX"]                                # 4.E17
    kx = kappa + shx                                                              # 4.E10
    cx = c["PCX1"] * c["LCX"]                                                     # 4.E11
    mux = (c["PDX1"] + c["PDX2"] * dfz) * (1 + c["PPX3"] * dpi + c["PPX4"] * dpi**2) \
        * (1 - c["PDX3"] * gamma**2) * c["LMUX"]                                  # 4.E13
    dx = mux * fz                                                                 # 4.E12
    ex = (c["PEX1"] + c["PEX2"] * dfz + c["PEX3"] * dfz**2) * (1 - c["PEX4"] * np.sign(kx)) * c["LEX"]
    ex = np.minimum(ex, 1.0)                                                      # 4.E14
    kxk = fz * (c["PKX1"] + c["PKX2"] * dfz) * np.exp(c["PKX3"] * dfz) \
        * (1 + c["PPX1"] * dpi + c["PPX2"] * dpi**2) * c["LKX"]                   # 4.E15
    bx = kxk / (cx * dx)                                                          # 4.E16
    svx = fz * (c["PVX1"] + c["PVX2"] * dfz) * c["LVX"] * c["LMUX"]               # 4.E18
    fx0 = dx * np.sin(cx * np.arctan(bx * kx - ex * (bx * kx - np.arctan(bx * kx)))) + svx  # 4.E9
    # lateral
    kya = c["PKY1"] * fz0p * (1 + c["PPY1"] * dpi) * (1 - c["PKY3"] * abs(g_s)) * np.sin(
        c["PKY4"] * np.arctan(fz / fz0p / ((c["PKY2"] + c["PKY5"] * g_s**2) * (1 + c["PPY2"] * dpi)))
    ) * c["LKY"]                                                                  # 4.E25
    svyg = fz * (c["PVY3"] + c["PVY4"] * dfz) * g_s * c["LKYC"] * c["LMUY"]       # 4.E28
    kyg0 = fz * (c["PKY6"] + c["PKY7"] * dfz) * (1 + c["PPY5"] * dpi) * c["LKYC"]  # 4.E30
    shy = (c["PHY1"] + c["PHY2"] * dfz) * c["LHY"] + (kyg0 * g_s - svyg) / kya    # 4.E27
    svy = fz * (c["PVY1"] + c["PVY2"] * dfz) * c["LVY"] * c["LMUY"] + svyg        # 4.E29
    ay = a_s + shy                                                                # 4.E20
    cy = c["PCY1"] * c["LCY"]                                                     # 4.E21
    muy = (c["PDY1"] + c["PDY2"] * dfz) * (1 + c["PPY3"] * dpi + c["PPY4"] * dpi**2) \
        * (1 - c["PDY3"] * g_s**2) * c["LMUY"]                                    # 4.E23
    dy = muy * fz                                                                 # 4.E22
    ey = (c["PEY1"] + c["PEY2"] * dfz) * (1 + c["PEY5"] * g_s**2 - (c["PEY3"] + c["PEY4"] * g_s) * np.sign(ay)) \
        * c["LEY"]
    ey = np.minimum(ey, 1.0)                                                      # 4.E24
    by = kya / (cy * dy)                                                          # 4.E26
    fy0 = dy * np.sin(cy * np.arctan(by * ay - ey * (by * ay - np.arctan(by * ay)))) + svy  # 4.E19
    return fx0, fy0


@pytest.mark.parametrize("fz, gamma, p", [(6752.0, 0.0, 260000.0), (3000.0, 0.05, 220000.0),
                                          (9000.0, -0.03, 300000.0)])
def test_pure_slip_matches_book_transcription(mf, c, fz, gamma, p):
    """Fx(kappa, 0) and Fy(0, alpha) equal 4.E9-4.E30 evaluated independently (the
    combined-slip weights are exactly 1 in pure slip, SVyk is 0 at kappa = 0)."""
    kappa = np.linspace(-0.6, 0.6, 25)
    alpha = np.linspace(-0.5, 0.5, 25)
    fx_ref, _ = book_pure_slip(c, fz, kappa, 0.0, gamma, p)
    _, fy_ref = book_pure_slip(c, fz, 0.0, alpha, gamma, p)
    fx = mf.steady_state(fz, kappa, 0.0, gamma, pressure=p).fx
    fy = mf.steady_state(fz, 0.0, alpha, gamma, pressure=p).fy
    np.testing.assert_allclose(fx, fx_ref, rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(fy, fy_ref, rtol=1e-9, atol=1e-6)


# ---------------------------------------------------------------- closed forms

def test_cornering_stiffness_closed_form(mf, c):
    """Kya at FNOMIN, gamma = 0, nominal pressure = PKY1 Fz0 sin(PKY4 atan(1/PKY2)) (4.E25),
    negative (ISO-W). The numerical slope is taken where alpha_y = 0 (alpha = -SHy, SHy =
    PHY1 at nominal load), where Kya is defined; at alpha = 0 it differs by O((By SHy)^2)."""
    fz0 = c["FNOMIN"]
    closed = c["PKY1"] * fz0 * math.sin(c["PKY4"] * math.atan(1.0 / c["PKY2"]))
    assert closed < 0.0
    a0 = -math.atan(c["PHY1"])
    h = 1e-6
    f = mf.steady_state(fz0, 0.0, np.array([a0 - h, a0 + h])).fy
    slope = (f[1] - f[0]) / (2 * h) / (1 + c["PHY1"] ** 2)  # d tan(alpha)/d alpha
    assert slope == pytest.approx(closed, rel=1e-3)
    assert mf.cornering_stiffness(fz0) == pytest.approx(closed, rel=1e-12)
    f = mf.steady_state(fz0, 0.0, np.array([-h, h])).fy
    assert (f[1] - f[0]) / (2 * h) == pytest.approx(closed, rel=5e-3)


@pytest.mark.parametrize("fz", [2000.0, 6752.0, 10000.0])
def test_slip_stiffness_closed_form(mf, c, fz):
    """dFx/dkappa at kappa_x = 0 equals Fz (PKX1 + PKX2 dfz) exp(PKX3 dfz) (4.E15)."""
    dfz = (fz - c["FNOMIN"]) / c["FNOMIN"]
    closed = fz * (c["PKX1"] + c["PKX2"] * dfz) * math.exp(c["PKX3"] * dfz)
    k0 = -(c["PHX1"] + c["PHX2"] * dfz)
    h = 1e-7
    f = mf.steady_state(fz, np.array([k0 - h, k0 + h]), 0.0).fx
    assert (f[1] - f[0]) / (2 * h) == pytest.approx(closed, rel=1e-4)
    assert mf.slip_stiffness(fz) == pytest.approx(closed, rel=1e-12)


def test_peak_lateral_friction(mf, c):
    """Peak |Fy|/Fz at FNOMIN is PDY1 within 3 %: the peaks are Dy -+ SVy (SVy/Fz = PVY1 =
    0.022 at nominal load, gamma = 0), so their mean is Dy/Fz = PDY1 (4.E22-4.E23)."""
    fz0 = c["FNOMIN"]
    alpha = np.linspace(-0.9, 0.9, 36001)
    fy = mf.steady_state(fz0, 0.0, alpha).fy / fz0
    pos, neg = fy.max(), -fy.min()
    assert pos == pytest.approx(c["PDY1"], rel=0.03)
    assert neg == pytest.approx(c["PDY1"], rel=0.03)
    assert 0.5 * (pos + neg) == pytest.approx(c["PDY1"], rel=1e-4)
    assert pos - neg == pytest.approx(2 * c["PVY1"], rel=1e-3)


def test_combined_slip_reduces_both_forces(mf):
    """Combined slip (4.E50, 4.E58): |Fx(k, a)| < |Fx(k, 0)| and |Fy(k, a)| < |Fy(0, a)|."""
    fz = 5000.0
    for k in (-0.2, -0.05, 0.05, 0.2):
        for a in (-0.15, -0.05, 0.05, 0.15):
            both = mf.steady_state(fz, k, a)
            assert abs(both.fx) < abs(mf.steady_state(fz, k, 0.0).fx)
            assert abs(both.fy) < abs(mf.steady_state(fz, 0.0, a).fy)


def test_rolling_resistance_and_signs(mf):
    """My < 0 rolling forward and > 0 backward (2010 paper's My; ISO-W); Fy changes sign
    with alpha about the small shift, positive alpha -> negative Fy; My = 0 at rest."""
    fz = 6752.0
    assert mf.steady_state(fz, 0.0, 0.0, vx=10.0).my < 0.0
    assert mf.steady_state(fz, 0.0, 0.0, vx=-10.0).my > 0.0
    assert mf.steady_state(fz, 0.0, 0.0, vx=0.0).my == 0.0
    fy = mf.steady_state(fz, 0.0, np.radians([-4.0, -1.0, 1.0, 4.0])).fy
    assert fy[0] > 0 and fy[1] > 0 and fy[2] < 0 and fy[3] < 0
    assert abs(fy[1] + fy[2]) < 0.1 * abs(fy[1] - fy[2])
    mz = mf.steady_state(fz, 0.0, np.radians([-2.0, 2.0])).mz
    assert mz[0] < 0 < mz[1]  # aligning: opposes the slip angle


def test_reversing_is_the_mirrored_tyre(mf):
    """For vx < 0 the forward model is evaluated turned 180° about z: Fx(-v, k, a, g) =
    -Fx(v, -k, -a, -g), Fy likewise, Mz unchanged; traction still pushes along travel."""
    for k, a, g in ((0.05, 0.02, 0.01), (-0.1, -0.05, 0.0)):
        back = mf.steady_state(4000.0, k, a, g, vx=-5.0)
        fwd = mf.steady_state(4000.0, -k, -a, -g, vx=5.0)
        assert back.fx == pytest.approx(-fwd.fx) and back.fy == pytest.approx(-fwd.fy)
        assert back.mz == pytest.approx(fwd.mz) and back.mx == pytest.approx(-fwd.mx)
    # reversing, wheel spinning backward faster than travel (kappa < 0): force backward
    assert mf.steady_state(4000.0, -0.1, 0.0, vx=-2.0).fx < 0.0


def test_low_speed_and_zero_load(mf):
    """fz <= 0: all zero. At standstill with zero slip no force (shifts faded, MF-Tyre's
    low-speed reduction) and forces are continuous across vx = 0 for kappa = alpha = 0."""
    assert mf.steady_state(0.0, 0.1, 0.1, vx=5.0) == TyreForces(0.0, 0.0, 0.0, 0.0, 0.0)
    assert mf.steady_state(-10.0, 0.1, 0.1).fx == 0.0
    rest = mf.steady_state(5000.0, 0.0, 0.0, vx=0.0)
    assert (rest.fx, rest.fy, rest.mz, rest.my) == (0.0, 0.0, 0.0, 0.0)
    near = mf.steady_state(5000.0, 0.0, 0.0, vx=np.array([-1e-4, 1e-4]))
    assert np.all(np.abs(near.fx) < 1e-3) and np.all(np.abs(near.fy) < 1e-3)
    # a transient slip at standstill still makes the full force
    assert mf.steady_state(5000.0, 0.05, 0.0, vx=0.0).fx > 0.8 * mf.steady_state(5000.0, 0.05, 0.0).fx


def test_pressure_dependence(mf, c):
    """Kxk scales with (1 + PPX1 dpi + PPX2 dpi^2) (4.E15); pressure=None is INFLPRES."""
    p = 1.2 * c["NOMPRES"]
    ratio = mf.slip_stiffness(6752.0, pressure=p) / mf.slip_stiffness(6752.0)
    assert ratio == pytest.approx(1 + c["PPX1"] * 0.2 + c["PPX2"] * 0.04, rel=1e-12)
    assert mf.steady_state(6752.0, 0.1, 0.0, pressure=c["INFLPRES"]).fx == mf.steady_state(6752.0, 0.1, 0.0).fx


finite = dict(allow_nan=False, allow_infinity=False)


@settings(max_examples=400, deadline=None)
@given(fz=st.floats(-1e4, 1e5, **finite), kappa=st.floats(-10, 10, **finite),
       alpha=st.floats(-1.5, 1.5, **finite), gamma=st.floats(-0.5, 0.5, **finite),
       vx=st.floats(-50, 50, **finite), pressure=st.sampled_from([0.0, 1e5, 2.6e5, 5e5]),
       psi_dot=st.floats(-100, 100, **finite), omega=st.floats(-500, 500, **finite))
def test_outputs_finite_for_finite_inputs(mf, fz, kappa, alpha, gamma, vx, pressure, psi_dot, omega):
    """Every kernel output is finite for every finite input (MF 6.1 epsilons, clipping),
    with turn slip off and on (the spin inputs include standstill turning)."""
    P = mf.packed
    for packed in (P, mf.with_turn_slip(True).packed):
        assert all(math.isfinite(x) for x in kernel.mf_forces(packed, fz, kappa, alpha, gamma, vx, pressure,
                                                              psi_dot, omega))
    assert all(math.isfinite(x) for x in kernel.mf_relaxation_lengths(P, fz, gamma, pressure))
    assert all(math.isfinite(x) for x in kernel.mf_slip_stiffnesses(P, fz, gamma, pressure))
    assert math.isfinite(kernel.mf_effective_radius(P, fz, vx / 0.4, pressure))
    defl = fz * 1e-6
    assert math.isfinite(kernel.mf_vertical_force(P, defl, vx / 0.4, kappa * 1e3, alpha * 1e3, gamma, pressure))
    state = kernel.slip_state_step(P, kappa * 0.01, alpha * 0.01, vx * 0.1, alpha, vx, fz, gamma, pressure, 1e-3)
    assert all(math.isfinite(x) for x in state)


# ---------------------------------------------------------------- vertical, radius, relaxation

def test_vertical_stiffness_at_zero_and_nominal(mf, c):
    """MF 6.1 vertical force (2010 paper Eq. 20): dFz/drho at rho = 0 is Q_FZ1 Fz0/r0 with
    Q_FZ1 = sqrt((Cz r0/Fz0)^2 - 4 Q_FZ2) (MFeval), and at the deflection carrying FNOMIN
    the stiffness is VERTICAL_STIFFNESS; the analytic derivative matches finite differences."""
    r0, fz0, cz = c["UNLOADED_RADIUS"], c["FNOMIN"], c["VERTICAL_STIFFNESS"]
    q1 = math.sqrt((cz * r0 / fz0) ** 2 - 4 * c["Q_FZ2"])
    free = r0 * (1 - c["Q_RE0"])  # deflection at which rho = 0 (free radius r0 Q_RE0)
    assert mf.vertical_stiffness_at(free + 1e-12) == pytest.approx(q1 * fz0 / r0, rel=1e-9)
    assert mf.vertical_force(free) == 0.0
    # deflection at FNOMIN: solve q2 x^2 + q1 x = 1 for x = rho/r0
    x = (-q1 + math.sqrt(q1 * q1 + 4 * c["Q_FZ2"])) / (2 * c["Q_FZ2"])
    d_nom = free + x * r0
    assert mf.vertical_force(d_nom) == pytest.approx(fz0, rel=1e-9)
    assert mf.vertical_stiffness_at(d_nom) == pytest.approx(cz, rel=1e-9)


@pytest.mark.parametrize("d, omega, fx, fy, gamma, p", [
    (0.01, 0.0, 0.0, 0.0, 0.0, 0.0), (0.03, 40.0, 2000.0, -3000.0, 0.05, 220000.0),
    (0.002, -80.0, -5000.0, 1000.0, -0.1, 300000.0)])
def test_vertical_stiffness_matches_finite_difference(mf, d, omega, fx, fy, gamma, p):
    """mf_vertical_stiffness is the derivative of mf_vertical_force (central difference)."""
    P, h = mf.packed, 1e-7
    num = (kernel.mf_vertical_force(P, d + h, omega, fx, fy, gamma, p)
           - kernel.mf_vertical_force(P, d - h, omega, fx, fy, gamma, p)) / (2 * h)
    assert kernel.mf_vertical_stiffness(P, d, omega, fx, fy, gamma, p) == pytest.approx(num, rel=1e-6)


def test_effective_radius(mf, c):
    """Re (2010 paper Eq. 7): r0 Q_RE0 unloaded at rest; at FNOMIN r0 Q_RE0 - (Fz0/Cz)
    (DREFF atan(BREFF) + FREFF); grows with speed through Q_V1."""
    r0 = c["UNLOADED_RADIUS"]
    assert mf.effective_radius(0.0, 0.0) == pytest.approx(r0 * c["Q_RE0"])
    nominal = r0 * c["Q_RE0"] - c["FNOMIN"] / c["VERTICAL_STIFFNESS"] * (
        c["DREFF"] * math.atan(c["BREFF"]) + c["FREFF"])
    assert mf.effective_radius(c["FNOMIN"], 0.0) == pytest.approx(nominal, rel=1e-12)
    assert mf.effective_radius(c["FNOMIN"], 100.0) > nominal


def test_relaxation_lengths_closed_form(mf, c):
    """MF 6.1 (2010 paper Eq. 19): at FNOMIN, nominal pressure sigma_kappa = PKX1 Fz0 / Cx0
    and sigma_alpha = |Kya| / Cy0."""
    fz0 = c["FNOMIN"]
    sk, sa = mf.relaxation_lengths(fz0)
    assert sk == pytest.approx(c["PKX1"] * fz0 / c["LONGITUDINAL_STIFFNESS"], rel=1e-12)
    assert sa == pytest.approx(abs(mf.cornering_stiffness(fz0)) / c["LATERAL_STIFFNESS"], rel=1e-12)


# ---------------------------------------------------------------- Python API

def test_api_shapes_and_validation(mf):
    """Broadcasting keeps shape, scalars give floats, NaN names the argument."""
    f = mf.steady_state(np.full((3, 1), 5000.0), np.linspace(-0.1, 0.1, 4), 0.02)
    assert f.fx.shape == (3, 4) and f.my.shape == (3, 4)
    s = mf.steady_state(5000.0, 0.1, 0.0)
    assert isinstance(s.fx, float)
    assert np.allclose(f.fx[1], mf.steady_state(5000.0, np.linspace(-0.1, 0.1, 4), 0.02).fx)
    with pytest.raises(ValueError, match="alpha"):
        mf.steady_state(5000.0, 0.0, np.nan)
    with pytest.raises(ValueError, match="kappa"):
        mf.steady_state(5000.0, [0.0, np.inf], 0.0)
    with pytest.raises(ValueError, match="broadcast"):
        mf.steady_state([1.0, 2.0], [1.0, 2.0, 3.0], 0.0)
    with pytest.raises(ValueError, match="pressure"):
        mf.steady_state(5000.0, 0.0, 0.0, pressure=-1.0)
    assert mf.unloaded_radius == pytest.approx(0.3943) and mf.width == pytest.approx(0.255)
    assert mf.fnomin == 6752.0 and mf.longvl == pytest.approx(16.6)
    assert not mf.packed.flags.writeable
    assert tp.NAMES[tp.I_FNOMIN] == "FNOMIN" and mf.packed[tp.I_FNOMIN] == 6752.0


def test_kernel_modules_check_the_parameter_layout():
    """numba's cache only watches a kernel's own file, so every kernel module that reads ``P``
    states the layout it was written for and refuses to import against another one."""
    import importlib
    import pkgutil

    readers = []
    for info in pkgutil.iter_modules(kernel.__path__):
        module = importlib.import_module(f"{kernel.__name__}.{info.name}")
        source = Path(module.__file__).read_text()
        if "from agro_mj.tyre.params import *" in source:
            readers.append(info.name)
            assert module._LAYOUT_ID == tp.LAYOUT_ID
            assert "check_layout(_LAYOUT_ID, __file__)" in source
    assert set(readers) == {"common", "forces", "relaxation", "turn_slip", "vertical"}
    with pytest.raises(ImportError, match=r"set _LAYOUT_ID = \d+ in some_kernel\.py"):
        tp.check_layout(tp.LAYOUT_ID + 1, "some_kernel.py")


def test_rejects_other_fittyp(sample_tir, tmp_path):
    """An MF 5.2 file (FITTYP 6) is refused with a TirError naming FITTYP."""
    text = sample_tir.read_text().replace("FITTYP                   =    61", "FITTYP = 6")
    path = tmp_path / "mf52.tir"
    path.write_text(text)
    with pytest.raises(ValueError, match="FITTYP"):
        MagicFormula.from_tir(path)


# ---------------------------------------------------------------- scaled robot tyres

@pytest.mark.parametrize("robot, fnomin", [("hunter_se_paper", 250.0), ("hunter_se", 105.0)])
def test_scaled_robot_tyres(mf, sample_tir, robot, fnomin, tmp_path):
    """models/<robot>/tyre.tir: FNOMIN and r0 as specified; similarity law of scaling.py:
    Kya/Fz0 and Kxk/Fz0 kept, Fz0/(Cz r0) kept, relaxation lengths scale with r0; the
    committed file is what scale_tir writes today."""
    path = MODELS / robot / "tyre.tir"
    robot_mf = MagicFormula.from_tir(path)
    assert robot_mf.fnomin == fnomin
    assert robot_mf.unloaded_radius == pytest.approx(0.135)
    assert robot_mf.width == pytest.approx(0.10)
    assert "ESTIMATE" in path.read_text()
    lL = 0.135 / mf.unloaded_radius
    assert robot_mf.cornering_stiffness(fnomin) / fnomin == pytest.approx(
        mf.cornering_stiffness(mf.fnomin) / mf.fnomin, rel=1e-7)
    assert robot_mf.slip_stiffness(fnomin) / fnomin == pytest.approx(mf.slip_stiffness(mf.fnomin) / mf.fnomin)
    assert fnomin / (robot_mf.vertical_stiffness * 0.135) == pytest.approx(
        mf.fnomin / (mf.vertical_stiffness * mf.unloaded_radius), rel=1e-7)
    np.testing.assert_allclose(robot_mf.relaxation_lengths(fnomin),
                               np.array(mf.relaxation_lengths(mf.fnomin)) * lL, rtol=1e-7)
    assert robot_mf.longvl == 3.0 and robot_mf.vxlow == 0.3
    again = scale_tir(sample_tir, tmp_path / "tyre.tir", unloaded_radius=0.135, width=0.10, fnomin=fnomin)
    assert again.read_text() == path.read_text()
    committed, fresh = read_tir(path), read_tir(again)
    assert committed.sections == fresh.sections


def test_the_vertical_law_reads_only_its_listed_parameters(mf):
    """`VERTICAL_FORCE_INPUTS` (what `agro_mj.vehicle.statics` keys a robot's tip-over on):
    changing any other packed parameter leaves Fz and dFz/d(deflection) unchanged, bit for bit,
    over deflections, spins, horizontal forces, cambers and pressures."""
    from agro_mj.tyre import params as tp
    from agro_mj.tyre.kernel.vertical import VERTICAL_FORCE_INPUTS

    listed = {getattr(tp, "I_" + n) for n in VERTICAL_FORCE_INPUTS}
    points = [(d, w, fx, fy, g, p) for d in (0.005, 0.02) for w in (0.0, 30.0) for fx in (0.0, 900.0)
              for fy in (0.0, -700.0) for g in (0.0, 0.05) for p in (0.0, 1.5e5)]

    def law(P):
        return [(kernel.mf_vertical_force(P, *x), kernel.mf_vertical_stiffness(P, *x)) for x in points]

    ref = law(mf.packed)
    changed = set()
    for i in range(mf.packed.size):
        P = mf.packed.copy()
        P[i] = 1.37 * P[i] + 0.11
        if law(P) != ref:
            changed.add(i)
    assert changed <= listed, [tp.NAMES[i] for i in changed - listed]
    assert {tp.I_FNOMIN, tp.I_DRV_QFZ1, tp.I_Q_FZ2, tp.I_Q_FCX} <= changed  # the check sees a change


def test_each_array_loop_is_compiled_once_whichever_inputs_are_scalars(mf, sample_tir):
    """numba compiles a loop per argument type, writable or not included: scalars and arrays in
    any mix, a tyre with a writable packed array and the load-time probe all reach one
    specialisation of each loop (13 of ``mf_forces_array`` in a run of this suite before)."""
    import dataclasses

    a = np.linspace(0.01, 0.1, 4)
    writable = dataclasses.replace(mf, packed=np.array(mf.packed))
    for tyre in (mf, writable):
        for fz, kappa, alpha in ((3000.0, 0.05, 0.01), (3000.0 + a, 0.05, 0.01), (3000.0, a, -a), (3000.0 + a, a, a)):
            tyre.steady_state(fz, kappa, alpha)
            tyre.vertical_force(a[0] if np.ndim(fz) == 0 else a)
            tyre.effective_radius(fz)
    MagicFormula.from_tir(sample_tir)  # the probe
    for loop in (kernel.mf_forces_array, kernel.vertical_array, kernel.load_array):
        assert len(loop.signatures) == 1, loop.signatures
