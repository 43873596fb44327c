"""Wong–Reece stresses under a rigid wheel on soil, integrated over the contact arc (compiled).

Angles θ are measured at the wheel centre from bottom dead centre, positive forward (the
direction of travel). A wheel of radius r, width b whose rim reaches z below the soil surface
touches it from the entry angle θf (cos θf = 1 − z/r) back to the exit angle θr = −rebound·θf
(J. Y. Wong and A. R. Reece, *Prediction of rigid wheel performance based on the analysis of
soil–wheel stresses*, Part I, J. Terramechanics 4(1), 1967; Wong, *Theory of Ground Vehicles*,
4th ed., 2008, Ch. 2):

- normal stress σ: Bekker's pressure at the local sinkage r(cos θ − cos θf) in the front region
  θm ≤ θ ≤ θf, and in the rear region θr ≤ θ < θm the front region's stress mirrored onto it,
  σ(θ) = σ1(θf − (θ − θr)/(θm − θr)·(θf − θm)); the angle of maximum stress
  θm = (c1 + c2·i)·θf (i clipped to [−1, 1]). The pressure law is the soil's own with its plastic
  memory (`agro_mj.terrain.soil_laws.soil_pressure_k`: loading, unloading, reloading on ruts);
- shear stress τ = (c + σ tan φ)(1 − exp(−j/K)) (Janosi–Hanamoto) along the shear displacement
  of the tread j(θ) = r[(θf − θ) − (1 − i)(sin θf − sin θ)] (Wong and Reece), and laterally, with
  a slip angle β, j_y(θ) = r(1 − i)(θf − θ)·tan β (G. Ishigami, A. Miwa, K. Nagatani and K.
  Yoshida, *Terramechanics-based model for steering maneuver of planetary exploration rovers on
  loose soil*, J. Field Robotics 24(3), 2007). The two act as one displacement: τ takes the
  direction of (j, j_y) and its magnitude from |(j, j_y)|, so the stress never exceeds the
  Mohr–Coulomb strength c + σ tan φ (Ishigami's independent components could reach √2 of it);
- load W = rb∫(σ cos θ + τ sin θ)dθ, drawbar pull DP = rb∫(τ cos θ − σ sin θ)dθ (the thrust
  rb∫τ cos θ less the motion resistance rb∫σ sin θ), torque T = r²b∫τ dθ, side force
  F_y = rb∫τ_y dθ and its moments about the centre r²b∫τ_y cos θ dθ (about the travel axis) and
  r²b∫τ_y sin θ dθ (about the vertical). The lateral bulldozing of the side walls is not modelled.

Slip-sinkage (M. Lyasko, *Slip sinkage effect in soil–vehicle mechanics*, J. Terramechanics
47(1), 2010): a slipping wheel sinks (1 + i)/(1 − 0.5 i) times deeper than a rolling one under
the same load (i in [0, 1]: up to 4 times when it spins in place), the soil dug out from under
it by the slipping tread. The stresses of a wheel whose rim reaches z below the surface are
those of the effective sinkage z_e = z − z_x, z_x the depth of soil removed; in steady rolling
z_x = z·(1 − 1/m(i)), m = 1 + w·((1 + i)/(1 − 0.5 i) − 1), w the soil's ``slip_sinkage`` weight
(`steady_effective_sinkage`; how z_x builds up in time: `agro_mj.physics.wong_reece_contact`).

Flat section (the tyre's elastic mode, Wong Ch. 2): a tyre presses the soil with at most its
inflation plus carcass pressure p_i + p_c; where the rigid wheel's σ would exceed it the tyre
flattens and carries p_i + p_c, σ = min(σ_rigid, p_i + p_c), the same stress everywhere else.
Rigid mode while the stress at θm is at most p_i + p_c; continuous across the switch.

Quadrature: `N_NODES` Gauss–Legendre nodes on each region, in t with θ = θf − (θf − θm)t² (front)
and θ = θr + (θm − θr)t² (rear), which removes the (θf − θ)^n edge of Bekker's stress; the rear
node at t shares the front node's pressure, so each node costs one pressure evaluation.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from agro_mj.terrain.soil_laws import (N_MEMO_KEY, N_SOIL_PARAMS, S_C, S_C1, S_C2, S_K, S_REBOUND, S_SLIP_SINKAGE,
                                       S_TANPHI, memo_holds, memo_keep, sinkage_at_pressure_k, soil_pressure_k)

N_NODES = 6
_X, _W = np.polynomial.legendre.leggauss(N_NODES)
_T = 0.5 * (_X + 1.0)  # nodes on [0, 1]
_TW = _W * _T  # weight of d(theta) = 2 t dt on [0, 1]: 0.5 w * 2 t

# results of `wong_reece_k`, one float64 each: load, thrust, motion resistance (the normal
# stresses' horizontal resultant), its part behind bottom dead centre, torque, side force and its
# moments about the travel axis and the vertical; the stress at theta_m before the flat caps it;
# the entry, exit and maximum-stress angles [rad]; the effective sinkage z/m [m]
(WR_LOAD, WR_THRUST, WR_RESIST, WR_BACK, WR_TORQUE, WR_SIDE, WR_MX, WR_MZ, WR_PEAK, WR_THETA_F, WR_THETA_R,
 WR_THETA_M, WR_SINKAGE) = range(13)
N_WR = 13


@njit(cache=True)
def slip_sinkage_factor_k(P, slip):
    """Lyasko's (2010) sinkage ratio (1 + i)/(1 − 0.5 i), weighted by the soil's
    ``slip_sinkage`` w: 1 + w·((1 + i)/(1 − 0.5 i) − 1) [-], i clipped to [0, 1]."""
    i = min(max(slip, 0.0), 1.0)
    return 1.0 + P[S_SLIP_SINKAGE] * ((1.0 + i) / (1.0 - 0.5 * i) - 1.0)


@njit(cache=True)
def steady_effective_sinkage(P, delta, slip):
    """The effective sinkage z/m(i) [m] of a rim ``delta`` [m] below the surface rolling steadily
    at Wong's slip i (Lyasko's slip-sinkage, module docstring)."""
    return delta / slip_sinkage_factor_k(P, slip)


@njit(cache=True)
def arc_angles_k(P, delta_e, r0, slip):
    """(θf, θr, θm) [rad] of a rim of radius r0 [m] at the effective sinkage ``delta_e`` [m] and
    Wong's slip i: cos θf = 1 − z_e/r0 (θf at most π/2), θr = −rebound·θf, θm = (c1 + c2·i)·θf
    with i clipped to [−1, 1]."""
    cf = max(1.0 - delta_e / r0, 0.0) if delta_e > 0.0 else 1.0
    tf = math.acos(cf)
    return tf, -P[S_REBOUND] * tf, (P[S_C1] + P[S_C2] * min(max(slip, -1.0), 1.0)) * tf


@njit(cache=True)
def _node(P, th, w, sig, tf, sf, chord, arc, r0, a_t, b_t, g, a_y, b_y, acc):
    """Add one node's stresses (angle th, weight w d(theta), normal stress sig) to ``acc``
    (the integrands of `wong_reece_k`'s results, before the r b and r^2 b factors)."""
    cth, sth = math.cos(th), math.sin(th)
    j_t = a_t + b_t * (sf - sth) / chord + g * r0 * ((tf - th) - (sf - sth))
    j_y = a_y + b_y * (tf - th) / arc
    jm = math.sqrt(j_t * j_t + j_y * j_y)
    tt = ty = 0.0
    if jm > 0.0:
        tau = (P[S_C] + sig * P[S_TANPHI]) * -math.expm1(-jm / P[S_K])
        tt, ty = tau * j_t / jm, tau * j_y / jm
    acc[WR_LOAD] += w * (sig * cth + tt * sth)
    acc[WR_THRUST] += w * tt * cth
    acc[WR_RESIST] += w * sig * sth
    if sth < 0.0:
        acc[WR_BACK] -= w * sig * sth
    acc[WR_TORQUE] += w * tt
    acc[WR_SIDE] += w * ty
    acc[WR_MX] += w * ty * cth
    acc[WR_MZ] += w * ty * sth


@njit(cache=True)
def wong_reece_k(P, delta_e, r0, b, z_ground, s_max, p_tyre, slip, a_t, b_t, g, a_y, b_y, out):
    """The Wong–Reece integrals (module docstring) of a wheel of radius r0, width b [m] at the
    effective sinkage ``delta_e`` [m] (the rim's depth below the surface less the soil dug out),
    into ``out`` (`N_WR`, ``WR_*``; SI: N, N m, Pa, rad, m).

    ``z_ground``: the ruts' permanent depth there [m]; ``s_max``: the deepest effective sinkage the
    soil here remembers [m] (each point of the arc remembers the wheel's profile at it);
    ``p_tyre`` [Pa]: the most the tyre presses (inf: a rigid wheel); ``slip``: Wong's slip i for
    θm. The shear displacement of the tread along the arc [m] is
    a_t + b_t·ξ + g·r[(θf − θ) − (sin θf − sin θ)] tangentially, ξ = (sin θf − sin θ)/(sin θf − sin θr)
    from front to rear along the chord, and a_y + b_y·(θf − θ)/(θf − θr) laterally (positive
    displacements push the wheel forward and to its left); `steady_profile` gives Wong's and
    Ishigami's steady values."""
    for k in range(N_WR):
        out[k] = 0.0
    z = delta_e
    tf, tr, tm = arc_angles_k(P, z, r0, slip)
    out[WR_THETA_F], out[WR_THETA_R], out[WR_THETA_M], out[WR_SINKAGE] = tf, tr, tm, z
    if not (z > 0.0):
        return
    cf, sf = math.cos(tf), math.sin(tf)
    chord = max(sf - math.sin(tr), 1e-12)
    arc = max(tf - tr, 1e-12)
    dz = max(s_max - z, 0.0)
    s_m = r0 * (math.cos(tm) - cf)
    for k in range(N_NODES):  # the integrands accumulate in ``out``, then take their factors
        t2 = _T[k] * _T[k]
        th = tf - (tf - tm) * t2
        s = r0 * (math.cos(th) - cf)
        sig = min(soil_pressure_k(P, s, b, z_ground, s + dz), p_tyre)
        _node(P, th, _TW[k] * (tf - tm), sig, tf, sf, chord, arc, r0, a_t, b_t, g, a_y, b_y, out)
        _node(P, tr + (tm - tr) * t2, _TW[k] * (tm - tr), sig, tf, sf, chord, arc, r0, a_t, b_t, g, a_y, b_y, out)
    rb, r2b = r0 * b, r0 * r0 * b
    for k in (WR_LOAD, WR_THRUST, WR_RESIST, WR_BACK, WR_SIDE):
        out[k] *= rb
    for k in (WR_TORQUE, WR_MX, WR_MZ):
        out[k] *= r2b
    out[WR_PEAK] = soil_pressure_k(P, s_m, b, z_ground, s_m + dz)


@njit(cache=True)
def steady_profile(P, delta_e, r0, slip, tan_beta):
    """The shear-displacement profile (a_t, b_t, g, a_y, b_y) of `wong_reece_k` in steady rolling
    at Wong's slip i = 1 − V/(ω r) and slip angle tan β = V_y/V_x, effective sinkage ``delta_e``
    [m]: Wong and Reece's j = r[(θf − θ) − (1 − i)(sin θf − sin θ)] and Ishigami's
    j_y = r(1 − i)(θf − θ) tan β, opposing the lateral slip."""
    tf, tr, _ = arc_angles_k(P, delta_e, r0, slip)
    return 0.0, slip * r0 * (math.sin(tf) - math.sin(tr)), 1.0, 0.0, -r0 * (1.0 - slip) * (tf - tr) * tan_beta


@njit(cache=True)
def flat_deflection_k(P, delta_e, theta_f, theta_m, r0, b, z_ground, s_max, p_tyre):
    """The tyre's deflection [m] at its flat section: 0 in the rigid mode (the soil's stress at θm
    under the rim within ``p_tyre`` [Pa]), else the rim's local sinkage at θm less the sinkage at
    which the soil carries p_tyre (effective sinkage ``delta_e`` [m], memory ``s_max`` [m])."""
    s_m = r0 * (math.cos(theta_m) - math.cos(theta_f))
    dz = max(s_max - delta_e, 0.0)
    if not (soil_pressure_k(P, s_m, b, z_ground, s_m + dz) > p_tyre):
        return 0.0
    # the soil under the flat remembers the arc's profile when it is unloading (dz > 0), else
    # it is loaded for the first time, along its loading curve
    memory = s_m + dz if dz > 0.0 else 0.0
    return max(s_m - sinkage_at_pressure_k(P, p_tyre, b, z_ground, memory, s_m), 0.0)


@njit(cache=True)
def wr_static_load_k(P, delta, r0, b, z_ground, s_max, p_tyre):
    """A wheel at rest (no slip, no shear) pressed ``delta`` [m] into the soil: (load [N], soil
    sinkage [m], flat half-length [m]) of its Wong–Reece normal stresses (`wong_reece_k`)."""
    out = np.zeros(N_WR)
    wong_reece_k(P, delta, r0, b, z_ground, s_max, p_tyre, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, out)
    rho = flat_deflection_k(P, delta, out[WR_THETA_F], out[WR_THETA_M], r0, b, z_ground, s_max, p_tyre)
    return out[WR_LOAD], max(delta - rho, 0.0), math.sqrt(max(2.0 * r0 * rho - rho * rho, 0.0))


# the memo of `wr_capacity_k`, one float64 row per wheel: the capacity memos' key
# (`agro_mj.terrain.soil_laws.memo_holds`), the load and the soil's packed parameters of the key
C_LOAD, C_SOIL = N_MEMO_KEY, N_MEMO_KEY + 1
N_WR_MEMO = C_SOIL + N_SOIL_PARAMS


@njit(cache=True)
def wr_capacity_k(P, r0, b, z_ground, z_max, p_tyre, memo):
    """The most the soil under a wheel carries by its Wong–Reece stresses: the load [N] at rest at
    a penetration of r0, bit for bit ``wr_static_load_k(P, r0, r0, b, z_ground, z_max, p_tyre)[0]``.
    The memory z_max [m] does not enter while z_max <= r0 (the rim pressed to r0 lies deeper),
    so the memo ``memo`` (`N_WR_MEMO`) keeps the value for its other inputs."""
    if z_max > r0:
        return wr_static_load_k(P, r0, r0, b, z_ground, z_max, p_tyre)[0]
    if not memo_holds(memo, C_SOIL, P, r0, b, z_ground, p_tyre):
        memo[C_LOAD] = wr_static_load_k(P, r0, r0, b, z_ground, 0.0, p_tyre)[0]
        memo_keep(memo, C_SOIL, P, r0, b, z_ground, p_tyre)
    return memo[C_LOAD]


@njit(cache=True)
def steady_under_load_k(P, r0, b, load, slip, tan_beta, out):
    """A rigid wheel rolling steadily on virgin soil under ``load`` [N] at Wong's slip and slip
    angle tan β (`steady_profile`): its effective sinkage [m] (bisection to 1e-12 m; NaN when
    even r0 does not carry the load), with `wong_reece_k`'s results at it in ``out``."""
    lo, hi = 0.0, r0
    wong_reece_k(P, hi, r0, b, 0.0, 0.0, math.inf, slip, *steady_profile(P, hi, r0, slip, tan_beta), out)
    if out[WR_LOAD] < load:
        return math.nan
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        wong_reece_k(P, mid, r0, b, 0.0, 0.0, math.inf, slip, *steady_profile(P, mid, r0, slip, tan_beta), out)
        if out[WR_LOAD] < load:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-12:
            break
    z = 0.5 * (lo + hi)
    wong_reece_k(P, z, r0, b, 0.0, 0.0, math.inf, slip, *steady_profile(P, z, r0, slip, tan_beta), out)
    return z
