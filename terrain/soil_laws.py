"""The soil laws, once: compiled scalar kernels (numba) that the contact path runs and that
the NumPy helpers of :mod:`agro_mj.terrain.soil` and :mod:`agro_mj.terrain.ruts` vectorise.

A soil enters a kernel packed into a float64 array ``P`` indexed by ``S_N ... S_SLIP_SINKAGE``
(see :attr:`agro_mj.terrain.soil.Soil.packed`). SI units: sinkage, width, radius [m]; pressure
[Pa]; force [N]; ``kc`` [N/m^(n+1)], ``kphi`` [N/m^(n+2)], ``c`` [Pa], ``K`` [m],
``k_unload`` [Pa/m]; the Wong–Reece coefficients ``c1``, ``c2``, ``rebound`` and the weight of
the slip-sinkage ``slip_sinkage`` [-] (`agro_mj.terrain.wong_reece`).

References: M. G. Bekker, *Introduction to Terrain-Vehicle Systems* (1969) for the
pressure–sinkage law and the rigid wheel; J. Y. Wong, *Theory of Ground Vehicles* (4th ed.,
2008), §2.4 (shear), §2.5 (repetitive loading: unload/reload on a line of slope k_u) for the
plastic memory, Ch. 1 and 2 for the slip, the shear under a tread and the tyre's rigid and
elastic modes; Z. Janosi and B. Hanamoto (1961) for the shear displacement law; Coulomb–Mohr for
the shear strength.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

S_N = 0
S_KC = 1
S_KPHI = 2
S_C = 3
S_PHI = 4
S_TANPHI = 5
S_K = 6
S_KU = 7
S_RIGID = 8
S_C1 = 9
S_C2 = 10
S_REBOUND = 11
S_SLIP_SINKAGE = 12
N_SOIL_PARAMS = 13

# 8-point Gauss–Legendre rule on [-1, 1]
_GL_X = np.array([
    -0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
    0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363,
])
_GL_W = np.array([
    0.1012285362903763, 0.2223810344533745, 0.3137066458778873, 0.3626837833783620,
    0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763,
])
# leading-arc nodes: x = x0 sin(phi), phi = pi/4 (xi + 1) on [0, pi/2]
_ARC_SIN = np.sin(0.25 * np.pi * (_GL_X + 1.0))
_ARC_WCOS = _GL_W * np.cos(0.25 * np.pi * (_GL_X + 1.0)) * 0.25 * np.pi


@njit(cache=True)
def bekker_pressure_k(P, z, b):
    """Bekker (1969) pressure p = (kc/b + kphi)·z^n [Pa] of virgin soil at sinkage z [m]
    under a plate of width b [m]; 0 for z <= 0."""
    if z <= 0.0:
        return 0.0
    return (P[S_KC] / b + P[S_KPHI]) * z ** P[S_N]


@njit(cache=True)
def permanent_sinkage_k(P, depth, b):
    """Permanent depth [m] left after unloading from ``depth`` [m] on virgin soil (Wong §2.5:
    unloading on a line of slope k_u): max(0, D - p_B(D)/k_u); 0 for D <= 0."""
    if depth <= 0.0:
        return 0.0
    return max(0.0, depth - bekker_pressure_k(P, depth, b) / P[S_KU])


@njit(cache=True)
def reload_pressure_k(P, s, z_perm, b):
    """Pressure [Pa] at sinkage s [m] below ground already compacted to ``z_perm`` [m]
    (Wong §2.5: reload on the k_u line until it meets the virgin curve):
    min(k_u·s, p_B(z_perm + s)); 0 for s <= 0."""
    if s <= 0.0:
        return 0.0
    return min(P[S_KU] * s, bekker_pressure_k(P, z_perm + s, b))


@njit(cache=True)
def _loading_pressure(P, s, b, z_ground):
    """Pressure [Pa] on the loading curve at s > 0: Bekker's on virgin ground, the reload
    law on ground compacted to z_ground > 0."""
    if z_ground > 0.0:
        return reload_pressure_k(P, s, z_ground, b)
    return bekker_pressure_k(P, s, b)


@njit(cache=True)
def soil_pressure_k(P, s, b, z_ground, s_max):
    """Pressure [Pa] at local sinkage s [m] under loading, unloading and reloading (Wong §2.5).

    ``z_ground``: permanent depth the ground was already compacted to (ruts) [m], so its
    loading curve is min(k_u·s, p_B(z_ground + s)). ``s_max``: deepest sinkage reached here
    [m]; below it the soil responds elastically with k_u from the loading curve's value there.
    """
    if s <= 0.0:
        return 0.0
    if s >= s_max:
        return _loading_pressure(P, s, b, z_ground)
    p_top = _loading_pressure(P, s_max, b, z_ground)
    return max(0.0, p_top - P[S_KU] * (s_max - s))


@njit(cache=True)
def _arc_load(P, delta, r0, b, z_ground, dz, a):
    """b * int_a^x0 p(s(x)) dx over the leading arc of a rim of radius r0 whose lowest point
    is delta below the surface, s(x) = delta - r0 + sqrt(r0^2 - x^2), from the flat's front
    edge x = a to where the rim leaves the soil (x0; r0 once delta >= r0); each point
    remembers the sinkage s + dz (8-point Gauss-Legendre in phi, x = a + (x0 - a) sin(phi))."""
    x0 = r0 if delta >= r0 else math.sqrt(2.0 * r0 * delta - delta * delta)
    span = x0 - a
    if span <= 0.0:
        return 0.0
    total = 0.0
    for k in range(8):
        x = a + span * _ARC_SIN[k]
        s = delta - r0 + math.sqrt(max(r0 * r0 - x * x, 0.0))
        total += _ARC_WCOS[k] * soil_pressure_k(P, s, b, z_ground, s + dz)
    return b * span * total


@njit(cache=True)
def soil_load_k(P, z, r0, b, z_ground, z_max):
    """Vertical load W [N] of a rigid wheel (radius r0, width b [m]) sunk z [m]: the pressure
    of `soil_pressure_k` integrated over the leading arc (Bekker 1969, rolling rigid wheel;
    8-point Gauss–Legendre in the arc angle).

    ``z_max``: the deepest sinkage this wheel reached here [m]; each point of the arc then
    remembers its own deepest sinkage (the wheel's profile at z_max), so below it the soil
    responds elastically by the same depth difference z_max - z everywhere.
    """
    if z <= 0.0:
        return 0.0
    return _arc_load(P, z, r0, b, z_ground, max(z_max - z, 0.0), 0.0)


@njit(cache=True)
def sinkage_at_pressure_k(P, p, b, z_ground, z_max, delta):
    """The sinkage s in [0, delta] [m] where `soil_pressure_k` (memory z_max) reaches p [Pa]:
    in closed form on ground without ruts (the k_u line below z_max, Bekker's curve above),
    else by bisection on the monotone law (to 1e-12 m)."""
    if z_ground <= 0.0:
        k = P[S_KC] / b + P[S_KPHI]
        p_top = bekker_pressure_k(P, z_max, b)
        if z_max > 0.0 and p <= p_top:
            s = z_max - (p_top - p) / P[S_KU]
        else:
            s = (p / k) ** (1.0 / P[S_N])
        return min(max(s, 0.0), delta)
    lo, hi = 0.0, delta
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if soil_pressure_k(P, mid, b, z_ground, max(z_max, mid)) < p:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-12:
            break
    return 0.5 * (lo + hi)


@njit(cache=True)
def tyre_soil_load_k(P, delta, r0, b, z_ground, z_max, p_tyre):
    """A pneumatic tyre of radius r0, width b [m] pressed delta [m] into the soil, which it can
    load with at most p_tyre [Pa] (its inflation plus carcass pressure): (load W [N], soil
    sinkage z at its lowest point [m], half-length a of its flattened part [m]).

    Wong's criterion (*Theory of Ground Vehicles*, Ch. 2, motion resistance of a rigid wheel
    and of a pneumatic tyre: the rigid and the elastic mode): while the
    soil under the undeformed rim pushes back with less than p_tyre (the critical ground
    pressure of a rigid wheel is below p_i + p_c) the tyre rolls as a rigid wheel: z = delta,
    a = 0 and W = `soil_load_k`. Once it would push harder the tyre flattens: its flat part
    carries p_tyre at the sinkage z where the soil's pressure reaches p_tyre, over the chord
    2a where the undeformed rim lies deeper than z (the rear half of the flat keeps the
    pressure the front half gave it), and the leading arc beyond the flat carries the soil's
    own pressure. Continuous in delta; ``p_tyre`` = inf gives the rigid wheel."""
    if delta <= 0.0:
        return 0.0, 0.0, 0.0
    if soil_pressure_k(P, delta, b, z_ground, max(z_max, delta)) <= p_tyre:
        return _arc_load(P, delta, r0, b, z_ground, max(z_max - delta, 0.0), 0.0), delta, 0.0
    z = sinkage_at_pressure_k(P, p_tyre, b, z_ground, z_max, delta)
    rho = delta - z  # tyre deflection
    a = math.sqrt(max(2.0 * r0 * rho - rho * rho, 0.0)) if rho < r0 else r0
    return 2.0 * a * b * p_tyre + _arc_load(P, delta, r0, b, z_ground, max(z_max - z, 0.0), a), z, a


# the memo of `tyre_soil_capacity_k`, one float64 row per wheel: its key (whether it holds a
# value, the inputs it holds it for: r0, b, z_ground, p_tyre; `memo_holds`), the outputs of
# `tyre_soil_load_k` at delta = r0 and no memory (load, sinkage, rigid mode) and the soil's
# packed parameters of the key. `agro_mj.terrain.wong_reece.wr_capacity_k`'s memo starts with
# the same key.
M_VALID, M_R0, M_B, M_ZG, M_PTYRE, M_LOAD, M_Z, M_RIGID, M_SOIL = range(9)
N_MEMO_KEY = M_PTYRE + 1
N_CAPACITY_MEMO = M_SOIL + N_SOIL_PARAMS


@njit(cache=True)
def memo_holds(memo, soil_at, P, r0, b, z_ground, p_tyre):
    """Whether a capacity memo holds its value for these inputs: its key (``M_VALID`` ..
    ``M_PTYRE``) and the soil's packed parameters ``P`` at ``memo[soil_at:]``."""
    same = (memo[M_VALID] > 0.5 and memo[M_R0] == r0 and memo[M_B] == b and memo[M_ZG] == z_ground
            and memo[M_PTYRE] == p_tyre)
    i = 0
    while same and i < N_SOIL_PARAMS:
        same = memo[soil_at + i] == P[i]
        i += 1
    return same


@njit(cache=True)
def memo_keep(memo, soil_at, P, r0, b, z_ground, p_tyre):
    """Mark a capacity memo as holding its value for these inputs (`memo_holds`)."""
    memo[M_VALID], memo[M_R0], memo[M_B], memo[M_ZG], memo[M_PTYRE] = 1.0, r0, b, z_ground, p_tyre
    for i in range(N_SOIL_PARAMS):
        memo[soil_at + i] = P[i]


@njit(cache=True)
def tyre_soil_capacity_k(P, r0, b, z_ground, z_max, p_tyre, memo):
    """The most the soil under a tyre carries: the load [N] of `tyre_soil_load_k` at a
    penetration of r0, bit for bit ``tyre_soil_load_k(P, r0, r0, b, z_ground, z_max,
    p_tyre)[0]``, for the bogging rule (`agro_mj.physics.wheel_ground`) that asks it every step.

    ``memo`` (`N_CAPACITY_MEMO`) keeps the value without memory (z_max = 0) for its inputs; it
    is returned whenever the memory z_max [m] takes none of the law's branches that read it:
    z_max <= r0 (the rim pressed to r0 lies deeper), and in the elastic mode z_max <= the
    flat's sinkage without ruts (its closed form, unless z_max already carries p_tyre), or
    z_max = 0 on rutted ground (the bisection reads z_max). Otherwise it computes the law."""
    if not memo_holds(memo, M_SOIL, P, r0, b, z_ground, p_tyre):
        load, z, _ = tyre_soil_load_k(P, r0, r0, b, z_ground, 0.0, p_tyre)
        memo[M_LOAD], memo[M_Z] = load, z
        memo[M_RIGID] = 1.0 if soil_pressure_k(P, r0, b, z_ground, r0) <= p_tyre else 0.0
        memo_keep(memo, M_SOIL, P, r0, b, z_ground, p_tyre)
    reuse = z_max <= r0
    if reuse and memo[M_RIGID] < 0.5 and z_max > 0.0:
        if not (z_max <= memo[M_Z]) or z_ground > 0.0:
            reuse = False
        elif p_tyre <= bekker_pressure_k(P, z_max, b):
            reuse = False
    if reuse:
        return memo[M_LOAD]
    return tyre_soil_load_k(P, r0, r0, b, z_ground, z_max, p_tyre)[0]


@njit(cache=True)
def compaction_resistance_k(P, z, b, z_ground, z_max):
    """Compaction resistance Rc = b·int_0^z p(s) ds [N] of a wheel of width b [m] sunk z [m]
    (Bekker 1969): the horizontal resultant of the pressure on the leading arc. On virgin
    ground loaded to its deepest point this is (kc + b·kphi)·z^(n+1)/(n+1); otherwise the
    pressure of `soil_pressure_k` with the memory z_max as in `soil_load_k` (Gauss–Legendre)."""
    if z <= 0.0:
        return 0.0
    if z_ground <= 0.0 and z_max <= z:
        k = P[S_KC] / b + P[S_KPHI]
        n = P[S_N]
        return b * k * z ** (n + 1.0) / (n + 1.0)
    dz = max(z_max - z, 0.0)
    total = 0.0
    for k in range(8):
        s = 0.5 * z * (_GL_X[k] + 1.0)
        total += _GL_W[k] * soil_pressure_k(P, s, b, z_ground, s + dz)
    return b * 0.5 * z * total


@njit(cache=True)
def shear_strength_k(P, area, normal_load):
    """Mohr–Coulomb maximum shear force [N] over a contact of ``area`` [m^2] carrying
    ``normal_load`` [N]: c·A + W·tan(phi)."""
    return P[S_C] * area + normal_load * P[S_TANPHI]


@njit(cache=True)
def janosi_hanamoto_k(j, k_shear):
    """Janosi–Hanamoto (1961) shear mobilisation tau/tau_max = 1 - exp(-j/K) at shear
    displacement j [m], shear deformation modulus K = ``k_shear`` [m]; odd in j."""
    f = -math.expm1(-abs(j) / k_shear)
    return f if j >= 0.0 else -f


@njit(cache=True)
def janosi_mean_factor_k(j, k_shear):
    """Mean of the Janosi–Hanamoto factor over a patch whose shear displacement grows linearly
    from 0 to j [m] (Wong §2.4): 1 - K/j·(1 - exp(-j/K)), K = ``k_shear`` [m], evaluated as
    1 + expm1(-x)/x (x = |j|/K), and by its series x/2 - x^2/6 + x^3/24 below x = 1e-4, so it
    keeps full relative precision down to j = 0; odd in j."""
    x = abs(j) / k_shear
    if x < 1e-4:
        f = x * (0.5 - x * (1.0 / 6.0 - x / 24.0))
    else:
        f = 1.0 + math.expm1(-x) / x
    return f if j >= 0.0 else -f


@njit(cache=True)
def _janosi_integral(x, k_shear):
    """G(x) = int_0^x of the Janosi–Hanamoto factor [m]: |x| + K expm1(-|x|/K), even in x
    (series K u^2 (1/2 - u/6 + u^2/24), u = |x|/K, below u = 1e-4)."""
    u = abs(x) / k_shear
    if u < 1e-4:
        return k_shear * u * u * (0.5 - u * (1.0 / 6.0 - u / 24.0))
    return abs(x) + k_shear * math.expm1(-u)


@njit(cache=True)
def janosi_profile_factor_k(a, b, k_shear):
    """Mean of the Janosi–Hanamoto factor over a patch whose shear displacement varies linearly
    from a [m] at its front to a + b [m] at its rear: (G(a + b) - G(a))/b with G its integral.
    a = 0 is `janosi_mean_factor_k` (a rolling patch on fresh soil); for |b| < 1e-4 K with the
    profile away from zero, the midpoint value with its curvature term J(m) + b^2/24 J''(m)
    (relative error below 1e-16); b = 0 is `janosi_hanamoto_k` (a patch displaced as a whole)."""
    if a == 0.0:
        return janosi_mean_factor_k(b, k_shear)
    if abs(b) < 1e-4 * k_shear and abs(a) > abs(b):
        mid = a + 0.5 * b
        e = math.exp(-abs(mid) / k_shear)
        f = -math.expm1(-abs(mid) / k_shear) - b * b / (24.0 * k_shear * k_shear) * e
        return f if mid >= 0.0 else -f
    return (_janosi_integral(a + b, k_shear) - _janosi_integral(a, k_shear)) / b


@njit(cache=True)
def shear_profile_step_k(m, r, slip_velocity, tread_speed, length, dt):
    """Advance the shear displacement of the soil under a contact patch by dt [s]: returns the
    new (mean m, rear r) [m] of one component of the displacement profile.

    The tread slides over the soil at ``slip_velocity`` [m/s] everywhere in the patch, and the
    soil passes through the patch (front to rear, ``length`` [m]) at the tread speed
    ``tread_speed`` = |Omega Re| >= 0 [m/s] (Wong, *Theory of Ground Vehicles*, Ch. 2, the
    shear displacement under a track or tyre: a soil element at distance x behind the front
    edge has been under the tread, and sheared by it, for x / (Omega Re)). The profile j(x, t)
    obeys dj/dt + u dj/dx = v_s with j = 0 at the front;
    it is carried as the linear profile a + b x/l through its exact mean and rear rates
    (dm/dt = v_s - u r/l, dr/dt = v_s - 2u(r - m)/l), integrated exactly for inputs constant
    over dt. Steady rolling: m = r/2 and r = v_s l/u, i.e. Wong's j = i x with his slip
    i = (Omega Re - V)/(Omega Re) = kappa/(1 + kappa) (Ch. 1; braking: the same expression,
    negative), and laterally j = (1 - i) x tan(alpha) = x V_y/(Omega Re) (Ch. 2, a tyre with a
    slip angle); a wheel at rest (u = 0) integrates the slip displacement, uncapped."""
    c = tread_speed / length
    cdt = c * dt
    if cdt < 1e-6:
        return m + dt * (slip_velocity - c * r), r + dt * (slip_velocity - 2.0 * c * (r - m))
    r_ss = slip_velocity / c
    m_ss = 0.5 * r_ss
    dm, dr = m - m_ss, r - r_ss
    e = math.exp(-cdt)
    co, si = e * math.cos(cdt), e * math.sin(cdt)
    return m_ss + co * dm + si * (dm - dr), r_ss + co * dr + si * (2.0 * dm - dr)


@njit(cache=True)
def compaction_mobilisation_step_k(q, v, build_length, dt):
    """Advance the mobilised fraction q in [-1, 1] of the compaction resistance by dt [s] at
    the wheel's travel speed v [m/s]: q relaxes to sign(v) over a travel of ``build_length``
    [m] (exact for constant v), and does not change at rest, so the resistance acts like
    friction (a reaction up to Rc once displaced), never like a viscous damper."""
    if v == 0.0:
        return q
    target = 1.0 if v > 0.0 else -1.0
    return target + (q - target) * math.exp(-abs(v) * dt / build_length)
