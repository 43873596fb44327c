"""Checks of a packed tyre at load time: its validity ranges, and a probe of every output.

`check_ranges` refuses non-positive sizes and loads and empty validity ranges. `probe`
evaluates the kernels (steady-state forces and moments, vertical force and stiffness,
effective radius, slip stiffnesses, relaxation lengths) over a grid spanning the file's own
validity ranges (FZMIN..FZMAX, KPUMIN..KPUMAX, ALPMIN..ALPMAX, CAMMIN..CAMMAX,
PRESMIN..PRESMAX, speeds from standstill to twice LONGVL, both directions; turning at up to
R0 phi = 0.5, the wheel rolling); if any output is
not finite it names the coefficient responsible: the first whose file value, put back to
its default, makes every output finite.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from . import kernel
from . import params as tp
from .tir import TirError, TirFile

POSITIVE = ("UNLOADED_RADIUS", "WIDTH", "FNOMIN", "LONGVL", "LFZO", "FZMAX")
"""Keys whose value must be > 0 (FZMAX only when the file has it)."""
RANGES = (("FZMIN", "FZMAX", True), ("PRESMIN", "PRESMAX", False), ("KPUMIN", "KPUMAX", False),
          ("ALPMIN", "ALPMAX", False), ("CAMMIN", "CAMMAX", False))
"""(low key, high key, strict): validity ranges that must not be empty (FZMIN < FZMAX)."""
OUTPUTS = ("Fx", "Fy", "Mz", "Mx", "My", "Fz", "dFz/dz", "Re", "Kxk", "Kya", "sigma_kappa", "sigma_alpha")


def check_ranges(tir: TirFile, P: np.ndarray) -> None:
    """Refuse (`TirError` naming the key and line) a non-positive size or load and an empty
    validity range."""
    for name in POSITIVE:
        if name == "FZMAX" and tir.get(name) is None:
            continue
        value = P[getattr(tp, "I_" + name)]
        if not value > 0.0:
            raise TirError(tir.path, tir.line_of(name), name, f"must be > 0, got {value:g}")
    for low, high, strict in RANGES:
        lo, hi = P[getattr(tp, "I_" + low)], P[getattr(tp, "I_" + high)]
        if (lo >= hi) if strict else (lo > hi):
            key = high if tir.get(high) is not None else low
            raise TirError(tir.path, tir.line_of(key), key,
                           f"{low} = {lo:g} {'is not below' if strict else 'is above'} {high} = {hi:g}")


def _span(lo: float, hi: float, fallback: tuple[float, float], n: int) -> np.ndarray:
    """n points over lo..hi, infinite ends replaced by ``fallback``'s."""
    a = lo if math.isfinite(lo) else fallback[0]
    b = hi if math.isfinite(hi) else fallback[1]
    return np.linspace(a, b, n)


def probe_grid(P: np.ndarray) -> tuple[np.ndarray, ...]:
    """The probe's inputs (fz, kappa, alpha, gamma, vx, pressure, psi_dot), flattened, within the
    file's ranges (psi_dot: the wheel plane's yaw rate, the turn-slip input)."""
    fz0, v0 = P[tp.I_FNOMIN], P[tp.I_LONGVL]
    fz = _span(max(P[tp.I_FZMIN], 1e-3 * fz0), P[tp.I_FZMAX], (0.0, 3.0 * fz0), 4)
    kappa = _span(P[tp.I_KPUMIN], P[tp.I_KPUMAX], (-1.0, 1.0), 5)
    alpha = _span(P[tp.I_ALPMIN], P[tp.I_ALPMAX], (-1.0, 1.0), 5)
    gamma = _span(P[tp.I_CAMMIN], P[tp.I_CAMMAX], (-0.2, 0.2), 3)
    vx = np.array([-v0, 0.0, 0.5 * P[tp.I_VXLOW], v0, 2.0 * v0])
    pressure = np.unique(_span(P[tp.I_PRESMIN], P[tp.I_PRESMAX], (0.0, 0.0), 3).clip(min=0.0))
    psi_dot = np.array([-0.5, 0.0, 0.5]) * v0 / P[tp.I_UNLOADED_RADIUS]
    combos = np.array(list(itertools.product(fz, kappa, alpha, gamma, vx, pressure, psi_dot))).T
    return tuple(np.ascontiguousarray(c) for c in combos)


def outputs(P: np.ndarray, grid) -> np.ndarray:
    """Every kernel output over ``grid`` (`probe_grid`), (len(OUTPUTS), n)."""
    fz, kappa, alpha, gamma, vx, pressure, psi_dot = (kernel.read_only(a) for a in grid)
    n = fz.size
    out = np.empty((len(OUTPUTS), n))
    r0 = P[tp.I_UNLOADED_RADIUS]
    P = kernel.read_only(P)  # the kernels' inputs read-only, as the Python API passes them: one specialisation
    omega = kernel.read_only(np.ascontiguousarray(vx / r0))
    kernel.mf_forces_array(P, fz, kappa, alpha, gamma, vx, pressure, psi_dot,
                           kernel.read_only(np.ascontiguousarray(omega * (1 + kappa))), out[0:5])
    deflection = kernel.read_only(np.ascontiguousarray(np.abs(kappa) * 0.2 * r0))
    fx = kernel.read_only(np.ascontiguousarray(out[0] if np.isfinite(out[0]).all() else np.zeros(n)))
    fy = kernel.read_only(np.ascontiguousarray(out[1] if np.isfinite(out[1]).all() else np.zeros(n)))
    kernel.vertical_array(P, deflection, omega, fx, fy, gamma, pressure, out[5:7])
    kernel.load_array(P, fz, omega, gamma, pressure, out[7:12])
    return out


def probe(tir: TirFile, P: np.ndarray) -> None:
    """Refuse a tyre whose outputs are not finite somewhere within its validity ranges,
    naming the coefficient responsible (see the module docstring)."""
    grid = probe_grid(P)
    with np.errstate(all="ignore"):
        bad = ~np.isfinite(outputs(P, grid))
    if not bad.any():
        return
    which = ", ".join(o for o, b in zip(OUTPUTS, bad.any(axis=1)) if b)
    for i, name in enumerate(tp.FILE_NAMES):
        if tir.get(name) is None or P[i] == tp.default(name):
            continue
        trial = P.copy()
        trial[i] = tp.default(name)
        with np.errstate(all="ignore"):
            if np.isfinite(outputs(trial, grid)).all():
                raise TirError(tir.path, tir.line_of(name), name,
                               f"value {P[i]:g} makes {which} non-finite within the file's validity ranges")
    raise TirError(tir.path, None, None, f"the coefficients make {which} non-finite within the file's validity ranges")
