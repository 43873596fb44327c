"""terrain.soil: validation, presets (Wong, Theory of Ground Vehicles, Ch. 2), packing and the
closed forms (Bekker 1969 / Wong) against hand numbers and independent quadrature."""

import math

import numpy as np
import pytest
from scipy import integrate

from terrain import soil as S
from terrain.soil import (SOILS, Soil, UnknownSoilError, bekker_pressure, bekker_pressure_k,
                          compaction_resistance, get_soil, janosi_hanamoto, janosi_mean_factor,
                          rigid_wheel_sinkage, shear_strength)

GOOD = dict(name="t", n=0.7, kc=5270.0, kphi=1.5e6, c=1720.0, phi=0.5, K=0.015, k_unload=3e7)


@pytest.mark.parametrize("field, value, words", [
    ("n", 0.0, "n=0.0"),
    ("n", -1.0, "n=-1.0"),
    ("phi", math.pi / 2, "phi="),
    ("phi", -0.1, "phi=-0.1"),
    ("kc", -1.0, "kc=-1.0"),
    ("kphi", float("nan"), "kphi=nan"),
    ("c", float("inf"), "c=inf"),
    ("K", 0.0, "K=0.0"),
    ("k_unload", 0.0, "k_unload=0.0"),
    ("kc", "abc", "kc='abc'"),
])
def test_validation_names_field_and_value(field, value, words):
    with pytest.raises(ValueError) as err:
        Soil(**{**GOOD, field: value})
    assert words in str(err.value)


def test_validation_zero_stiffness():
    with pytest.raises(ValueError, match="kc=0.0 and kphi=0.0"):
        Soil(**{**GOOD, "kc": 0.0, "kphi": 0.0})


def test_unknown_soil_lists_names():
    with pytest.raises(UnknownSoilError) as err:
        get_soil("peat")
    msg = str(err.value)
    assert "'peat'" in msg
    for name in ("dry_sand", "sandy_loam", "clayey_soil", "heavy_clay", "snow", "hard"):
        assert name in msg
    assert isinstance(err.value, KeyError) and isinstance(err.value, ValueError)


def test_presets_in_si():
    # Wong's table: sandy loam n 0.7, kc 5.27 kN/m^1.7, kphi 1515.04 kN/m^2.7, c 1.72 kPa, phi 29 deg
    s = get_soil("sandy_loam")
    assert (s.n, s.kc, s.kphi, s.c) == pytest.approx((0.7, 5270.0, 1515040.0, 1720.0))
    assert s.phi == pytest.approx(math.radians(29.0))
    h = get_soil("heavy_clay")
    assert (h.n, h.kc, h.kphi, h.c, math.degrees(h.phi)) == pytest.approx((0.13, 12700.0, 1555950.0, 68950.0, 34.0))
    assert set(SOILS) == {"dry_sand", "sandy_loam", "clayey_soil", "heavy_clay", "snow", "hard"}
    assert SOILS["hard"].rigid and not any(v.rigid for k, v in SOILS.items() if k != "hard")
    with pytest.raises(AttributeError):
        s.n = 1.0  # frozen


def test_packed_layout():
    s = get_soil("clayey_soil")
    p = s.packed
    assert p.shape == (S.N_SOIL_PARAMS,) and p.dtype == np.float64
    assert p[S.S_N] == s.n and p[S.S_KC] == s.kc and p[S.S_KPHI] == s.kphi and p[S.S_C] == s.c
    assert p[S.S_PHI] == s.phi and p[S.S_TANPHI] == pytest.approx(math.tan(s.phi))
    assert p[S.S_K] == s.K and p[S.S_KU] == s.k_unload and p[S.S_RIGID] == 0.0
    assert get_soil("hard").packed[S.S_RIGID] == 1.0
    idx = [S.S_N, S.S_KC, S.S_KPHI, S.S_C, S.S_PHI, S.S_TANPHI, S.S_K, S.S_KU, S.S_RIGID]
    assert sorted(idx) == list(range(S.N_SOIL_PARAMS))


def test_bekker_pressure_hand_number():
    # sandy loam, b = 0.1 m, z = 2 cm: (5270/0.1 + 1515040) * 0.02^0.7 = 1567740 * 0.0646737 = 101390 Pa
    s = get_soil("sandy_loam")
    assert bekker_pressure(s, 0.02, 0.1) == pytest.approx(101390.0, rel=1e-4)
    assert bekker_pressure_k(s.packed, 0.02, 0.1) == pytest.approx(101390.0, rel=1e-4)
    z = np.array([-0.01, 0.0, 0.01, 0.05])
    p = bekker_pressure(s, z, 0.1)
    assert p.shape == (4,) and p[0] == 0.0 and p[1] == 0.0 and np.all(np.diff(p[1:]) > 0)


def test_rigid_wheel_sinkage_hand_number_and_quadrature():
    # Bekker: z0 = [3W / ((3-n)(kc + b kphi) sqrt(D))]^(2/(2n+1)); W = 245.25 N (100 kg / 4 wheels),
    # D = 0.27 m, b = 0.1 m, sandy loam: [735.75 / (2.3 * 156774 * 0.519615)]^(1/1.2) = 9.886 mm
    s = get_soil("sandy_loam")
    z0 = rigid_wheel_sinkage(s, 245.25, 0.27, 0.1)
    assert z0 == pytest.approx(9.8864e-3, rel=1e-4)
    # independent: load carried by Bekker pressure over the parabolic arc x^2 = D (z0 - z),
    # W = (kc + b kphi) sqrt(D)/2 * int_0^z0 z^n (z0 - z)^-1/2 dz; Bekker's closed form truncates
    # the series, so agreement within ~5 % is the reference behaviour.
    integral, _ = integrate.quad(lambda z: z ** s.n / math.sqrt(z0 - z), 0.0, z0)
    w = (s.kc + 0.1 * s.kphi) * math.sqrt(0.27) / 2.0 * integral
    assert w == pytest.approx(245.25, rel=0.06)


def test_compaction_resistance_is_the_work_of_sinkage():
    # Rc = (kc + b kphi) z0^(n+1)/(n+1) = b * int_0^z0 p(z) dz ; hand: 156774 * 0.0098864^1.7 / 1.7 = 36.0 N
    s = get_soil("sandy_loam")
    z0 = 9.8864e-3
    assert compaction_resistance(s, z0, 0.1) == pytest.approx(36.007, rel=1e-3)
    work, _ = integrate.quad(lambda z: float(bekker_pressure(s, z, 0.1)), 0.0, z0)
    assert compaction_resistance(s, z0, 0.1) == pytest.approx(0.1 * work, rel=1e-9)


def test_shear_strength_hand_number():
    # c A + W tan(phi) = 1720 * 0.02 + 245.25 * tan(29 deg) = 34.4 + 135.94 = 170.34 N
    assert shear_strength(get_soil("sandy_loam"), 0.02, 245.25) == pytest.approx(170.344, rel=1e-5)


def test_janosi_hanamoto_and_patch_mean():
    K = 0.02
    assert janosi_hanamoto(K, K) == pytest.approx(1.0 - math.exp(-1.0))
    assert janosi_hanamoto(-K, K) == pytest.approx(-(1.0 - math.exp(-1.0)))
    assert janosi_mean_factor(K, K) == pytest.approx(math.exp(-1.0))  # 1 - (1 - e^-1)
    assert janosi_mean_factor(0.0, K) == 0.0
    assert janosi_mean_factor(1e-12, K) == pytest.approx(1e-12 / (2 * K), rel=1e-6)
    for j in (0.003, 0.05, 0.4):  # mean over a patch with j rising linearly from 0 to j
        mean, _ = integrate.quad(lambda u: float(janosi_hanamoto(u, K)), 0.0, j)
        assert janosi_mean_factor(j, K) == pytest.approx(mean / j, rel=1e-9)
    assert janosi_mean_factor(-0.05, K) == pytest.approx(-janosi_mean_factor(0.05, K))


def test_hard_ground_is_rigid_and_grippy():
    h = get_soil("hard")
    assert bekker_pressure(h, 1e-7, 0.1) == pytest.approx(1e5)  # 100 kPa at 0.1 um
    assert shear_strength(h, 0.0, 1000.0) > 1.5 * 1000.0  # tan 60 deg = 1.73 > any tyre mu
