"""The Warp prototype of the MF 6.1 forces (`agro_mj.tyre.warp_forces`, generated from the numba
kernels' source by `agro_mj.tyre.warp_translate`) against the numba kernel
`agro_mj.tyre.kernel.mf_forces` itself, on Warp's CPU backend."""

import math
import sys

import numba
import numpy as np
import pytest

from agro_mj.tyre import MagicFormula
from agro_mj.tyre import params as tp
from agro_mj.tyre.kernel import mf_forces
from agro_mj.tyre.warp_forces import mf_forces_warp, warp_source
from agro_mj.tyre.warp_translate import WarpTranslationError, translate

ROBOT_TIR = "field_robot/tyre.tir"


def _inputs(P, n, seed):
    """n random inputs over and beyond everything the kernel clips or switches on: loads <= 0
    and above FZMAX, slips and angles beyond the file's ranges, reversing, speeds below VXLOW,
    yaw and spin rates, pressure 0 (INFLPRES) and off-nominal."""
    rng = np.random.default_rng(seed)
    fz = rng.uniform(-0.2, 2.5, n) * P[tp.I_FZMAX]
    fz[:20] = 0.0
    kappa = rng.uniform(-1.5, 1.5, n) * np.maximum(abs(P[tp.I_KPUMIN]), P[tp.I_KPUMAX])
    alpha = rng.uniform(-1.5, 1.5, n) * P[tp.I_ALPMAX]
    gamma = rng.uniform(-1.5, 1.5, n) * P[tp.I_CAMMAX]
    vx = np.where(rng.random(n) < 0.3, rng.uniform(-2, 2, n) * P[tp.I_VXLOW], rng.uniform(-30.0, 30.0, n))
    pressure = rng.choice([0.0, 0.5, 0.8, 1.0, 1.2, 2.0], n) * P[tp.I_NOMPRES]
    psi_dot = rng.uniform(-3.0, 3.0, n)
    omega = vx / P[tp.I_UNLOADED_RADIUS] * rng.uniform(0.0, 2.0, n)
    return fz, kappa, alpha, gamma, vx, pressure, psi_dot, omega


@pytest.fixture(scope="module", params=["sample", "robot"])
def tyre(request, sample_tir):
    path = sample_tir if request.param == "sample" else sample_tir.parent / ROBOT_TIR
    return MagicFormula.from_tir(path)


@pytest.mark.parametrize("turn_slip", [True, False])
def test_warp_forces_equal_the_numba_kernel(tyre, turn_slip):
    """Every output of the Warp kernel equals the numba kernel's to 1e-6 * max(1, |ref|) over
    2000 random wheels; both files carry turn-slip coefficients, so "on" is the full model."""
    assert tyre.turn_slip
    P = tyre.with_turn_slip(turn_slip).packed
    x = _inputs(P, 2000, seed=1 + turn_slip)
    got = mf_forces_warp(P, *x)
    ref = np.array([mf_forces(P, *row) for row in zip(*x)])
    assert got.shape == ref.shape == (2000, 5)
    assert np.isfinite(ref).all() and np.abs(ref).max() > 1e3
    err = np.abs(got - ref) / np.maximum(1.0, np.abs(ref))
    worst = np.unravel_index(np.argmax(err), err.shape)
    assert err.max() <= 1e-6, f"output {worst[1]} at inputs {[float(v[worst[0]]) for v in x]}: {err.max():.3g}"


def test_inputs_broadcast_and_bad_parameters_are_refused(sample_tir):
    P = MagicFormula.from_tir(sample_tir).packed
    kappa = np.linspace(-0.2, 0.2, 5)
    got = mf_forces_warp(P, 4000.0, kappa, 0.05, 0.0, 10.0, 0.0, 0.0, 25.0)
    np.testing.assert_array_equal(got, [mf_forces(P, 4000.0, k, 0.05, 0.0, 10.0, 0.0, 0.0, 25.0) for k in kappa])
    with pytest.raises(ValueError, match=rf"P: shape \(3,\), expected \({tp.N_PARAMS},\)"):
        mf_forces_warp(P[:3], 4000.0, 0.0, 0.0, 0.0, 10.0, 0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match=r"do not broadcast.*kappa \(5,\).*alpha \(3,\)"):
        mf_forces_warp(P, 4000.0, kappa, np.zeros(3), 0.0, 10.0, 0.0, 0.0, 0.0)


def test_generated_from_the_kernels_source():
    """The Warp source is the numba source translated: the kernel's own float constants
    (VX_LIMIT, 2/pi) appear as float64 Warp constants, there are no float32 literals in
    expressions, and every kernel mf_forces calls is there."""
    src = warp_source()
    assert "wp.constant(wp.float64(1000.0))" in src and f"wp.constant(wp.float64({2.0 / math.pi!r}))" in src
    body = src.split("@wp.func", 1)[1]
    assert "wp.float64(" not in body.replace("wp.float64)", "")
    for name in ("mf_forces", "_fx0", "_fy0", "_weight", "zeta1", "zeta2_zeta3", "spin_shift",
                 "residual_spin_terms", "pressure_increment", "low_speed_weight", "cornering_stiffness_kya"):
        assert f"def {name}(" in src


def test_untranslatable_constructs_are_refused_naming_the_line():
    @numba.njit
    def looped(x):
        y = 0.0
        for _ in range(3):
            y += x
        return y

    with pytest.raises(WarpTranslationError, match=r"test_warp_forces\.py:\d+: cannot translate a For in looped"):
        translate(looped)

    @numba.njit
    def powered(x):
        return x**2

    with pytest.raises(WarpTranslationError, match="a Pow in powered"):
        translate(powered)


def test_without_warp_the_error_names_the_extra(sample_tir, monkeypatch):
    monkeypatch.setitem(sys.modules, "warp", None)
    with pytest.raises(ImportError, match=r"pip install agro-mj\[warp\]"):
        mf_forces_warp(MagicFormula.from_tir(sample_tir).packed, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)
