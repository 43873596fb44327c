"""Magic Formula 6.1 kernels: numba-compiled scalar functions on the packed array ``P``.

Equations: Pacejka & Besselink, *Tire and Vehicle Dynamics*, 3rd ed. (2012), §4.3.2
(4.E1-4.E78), with the MF 6.1 inflation-pressure terms of Besselink, Schmeitz & Pacejka
(2010), turn slip off (all zeta = 1). Axes and slips ISO-W as MFeval: x forward along
the wheel heading, y left, z up; kappa = (Omega*Re - Vcx)/|Vcx|, tan(alpha) = Vcy/|Vcx|;
with PKY1 < 0 (the usual fit) a positive alpha gives a negative Fy. Units SI.

All kernels are scalar and allocation-free (``cache=True``, ``fastmath=False``,
``error_model="numpy"``: IEEE arithmetic, no Python exceptions in the hot path).
``pressure <= 0`` means the file's INFLPRES. See docs/tyre.md for where this departs
from the book and from MFeval.
"""
# ruff: noqa: F403, F405
import math

import numba

from . import params as _params
from .params import *

# params.NAMES fingerprint this file was written against. numba's cache only watches this
# file, so a change of the layout must come with an edit here (which also drops the cache).
_LAYOUT_ID = 1582011539
if _params.LAYOUT_ID != _LAYOUT_ID:
    raise ImportError(
        f"agro_mj.tyre.params layout changed (LAYOUT_ID {_params.LAYOUT_ID}); review the "
        f"kernels and set _LAYOUT_ID = {_params.LAYOUT_ID} in {__file__}"
    )

_EPS = 1e-6  # MFeval's epsilon (Pacejka 4.E6a) guarding divisions
_TWO_OVER_PI = 2.0 / math.pi

_jit = numba.njit(cache=True, fastmath=False, error_model="numpy")


@_jit
def _sgn(x):
    """sign with sgn(0) = +1 (MFeval's choice, keeps divisors non-zero)."""
    return 1.0 if x >= 0.0 else -1.0


@_jit
def _dpi(P, pressure):
    """dpi = (p - p0)/p0 [-] of the pressure [Pa] (<= 0: INFLPRES) clipped to [PRESMIN, PRESMAX]."""
    p = pressure if pressure > 0.0 else P[I_INFLPRES]
    p = min(max(p, P[I_PRESMIN]), P[I_PRESMAX])
    return (p - P[I_NOMPRES]) * P[I_DRV_INV_NOMPRES]


@_jit
def _low_speed_weight(P, avx):
    """MF-Tyre's smooth low-speed reduction of the shifts: 0 at standstill, 1 from VXLOW
    up, 0.5*(1 - cos(pi*|vx|/VXLOW)) in between."""
    vlow = P[I_VXLOW]
    if avx >= vlow:
        return 1.0
    return 0.5 * (1.0 - math.cos(math.pi * avx / vlow))


@_jit
def _mf(b, c, d, e, x):
    """The Magic Formula D sin(C atan(Bx - E(Bx - atan Bx)))."""
    bx = b * x
    return d * math.sin(c * math.atan(bx - e * (bx - math.atan(bx))))


@_jit
def _weight(b, c, e, sh, x):
    """Combined-slip weighting cos(C atan(B x_s - E(...))) / cos(... at x = 0), x_s = x + sh
    (4.E51-4.E52, 4.E59-4.E60)."""
    bs = b * sh
    bx = b * (x + sh)
    g0 = math.cos(c * math.atan(bs - e * (bs - math.atan(bs))))
    return math.cos(c * math.atan(bx - e * (bx - math.atan(bx)))) / g0


@_jit
def _kxk(P, fz, dfz, dpi):
    """Longitudinal slip stiffness Kxk = dFx0/dkappa at kappa = -SHx [N] (4.E15)."""
    return (fz * (P[I_PKX1] + P[I_PKX2] * dfz) * math.exp(P[I_PKX3] * dfz)
            * (1.0 + P[I_PPX1] * dpi + P[I_PPX2] * dpi * dpi) * P[I_LKX])


@_jit
def _kya(P, fz, gs, dpi):
    """Cornering stiffness Kya = dFy0/dalpha at alpha_y = 0 [N/rad] (4.E25); gs = sin(gamma)."""
    den = (P[I_PKY2] + P[I_PKY5] * gs * gs) * (1.0 + P[I_PPY2] * dpi)
    return (P[I_PKY1] * P[I_DRV_FZ0P] * (1.0 + P[I_PPY1] * dpi) * (1.0 - P[I_PKY3] * abs(gs))
            * math.sin(P[I_PKY4] * math.atan(fz * P[I_DRV_INV_FZ0P] / den)) * P[I_LKY])


@_jit
def _mux(P, dfz, dpi, gamma, lmux):
    """Longitudinal friction coefficient (4.E13)."""
    return ((P[I_PDX1] + P[I_PDX2] * dfz) * (1.0 + P[I_PPX3] * dpi + P[I_PPX4] * dpi * dpi)
            * (1.0 - P[I_PDX3] * gamma * gamma) * lmux)


@_jit
def _muy(P, dfz, dpi, gs, lmuy):
    """Lateral friction coefficient (4.E23)."""
    return ((P[I_PDY1] + P[I_PDY2] * dfz) * (1.0 + P[I_PPY3] * dpi + P[I_PPY4] * dpi * dpi)
            * (1.0 - P[I_PDY3] * gs * gs) * lmuy)


@_jit
def _fx0(P, fz, kappa, gamma, dfz, dpi, lmux, w):
    """Pure-slip Fx0 [N] and Kxk [N] (4.E9-4.E18); shifts scaled by the low-speed weight w."""
    cx = P[I_PCX1] * P[I_LCX]
    dx = _mux(P, dfz, dpi, gamma, lmux) * fz
    kxk = _kxk(P, fz, dfz, dpi)
    bx = kxk / (cx * dx + _EPS * _sgn(dx))
    shx = (P[I_PHX1] + P[I_PHX2] * dfz) * P[I_LHX] * w
    svx = fz * (P[I_PVX1] + P[I_PVX2] * dfz) * P[I_LVX] * lmux * w
    kx = kappa + shx
    ex = (P[I_PEX1] + P[I_PEX2] * dfz + P[I_PEX3] * dfz * dfz) * (1.0 - P[I_PEX4] * _sgn(kx)) * P[I_LEX]
    return _mf(bx, cx, dx, min(ex, 1.0), kx) + svx, kxk


@_jit
def _fy0(P, fz, ta, gs, dfz, dpi, lmuy, w):
    """Pure-slip Fy0 [N] (4.E19-4.E30, MF 6.1 camber terms); ta = tan(alpha), gs = sin(gamma).
    Returns (Fy0, muy, Kya, By, Cy, SHy, SVy); shifts scaled by the low-speed weight w."""
    kya = _kya(P, fz, gs, dpi)
    svyg = fz * (P[I_PVY3] + P[I_PVY4] * dfz) * gs * P[I_LKYC] * lmuy
    kyg0 = fz * (P[I_PKY6] + P[I_PKY7] * dfz) * (1.0 + P[I_PPY5] * dpi) * P[I_LKYC]
    shy = ((P[I_PHY1] + P[I_PHY2] * dfz) * P[I_LHY] + (kyg0 * gs - svyg) / (kya + _EPS * _sgn(kya))) * w
    svy = (fz * (P[I_PVY1] + P[I_PVY2] * dfz) * P[I_LVY] * lmuy + svyg) * w
    ay = ta + shy
    cy = P[I_PCY1] * P[I_LCY]
    muy = _muy(P, dfz, dpi, gs, lmuy)
    dy = muy * fz
    ey = ((P[I_PEY1] + P[I_PEY2] * dfz) * (1.0 + P[I_PEY5] * gs * gs - (P[I_PEY3] + P[I_PEY4] * gs) * _sgn(ay))
          * P[I_LEY])
    by = kya / (cy * dy + _EPS * _sgn(dy))
    return _mf(by, cy, dy, min(ey, 1.0), ay) + svy, muy, kya, by, cy, shy, svy


@_jit
def mf_forces(P, fz, kappa, alpha, gamma, vx, pressure):
    """Steady-state MF 6.1 forces and moments at the contact point, ISO-W axes.

    fz: vertical load [N] (<= 0: all outputs 0); kappa: longitudinal slip [-]; alpha:
    slip angle [rad]; gamma: inclination [rad]; vx: longitudinal speed of the wheel
    centre [m/s]; pressure [Pa] (<= 0: INFLPRES). Returns (fx, fy, mz, mx, my) [N, N·m].

    Inputs are clipped to the file's KPU/ALP/CAM/PRES ranges; above FZMAX the coefficients
    are those at FZMAX and all outputs grow in proportion to fz. Below VXLOW the shifts,
    the pneumatic trail and the residual torque fade to 0 at standstill, and My follows
    the rolling speed vx + kappa*|vx| through sin(pi/2 * clip(v/VXLOW, -1, 1)), so
    a wheel at rest has no rolling resistance. For vx < 0 the forward model is evaluated
    in the frame turned 180° about z (kappa, alpha, gamma -> -kappa, -alpha, -gamma;
    fx, fy, mx, my change sign, mz does not).
    """
    if not (fz > 0.0):
        return 0.0, 0.0, 0.0, 0.0, 0.0
    s = 1.0 if vx >= 0.0 else -1.0
    avx = abs(vx)
    fzc = min(fz, P[I_FZMAX])
    rz = fz / fzc
    k_raw = s * kappa
    k = min(max(k_raw, P[I_KPUMIN]), P[I_KPUMAX])
    a = min(max(s * alpha, P[I_ALPMIN]), P[I_ALPMAX])
    g = min(max(s * gamma, P[I_CAMMIN]), P[I_CAMMAX])
    ta = math.tan(a)
    ca = 1.0 / math.sqrt(1.0 + ta * ta)  # cos(alpha') of 4.E6: Vcx/Vc for Vcy = tan(alpha)*|Vcx|
    gs = math.sin(g)
    dpi = _dpi(P, pressure)
    dfz = (fzc - P[I_DRV_FZ0P]) * P[I_DRV_INV_FZ0P]
    w = _low_speed_weight(P, avx)
    # friction decay with slip speed (4.E7), Amu = 1 as MFeval/TNO (4.E8: lambda' = lambda*)
    speed = 1.0 + P[I_LMUV] * avx * math.sqrt(k * k + ta * ta) * P[I_DRV_INV_LONGVL]
    lmux = P[I_LMUX] / speed
    lmuy = P[I_LMUY] / speed

    # pure slip
    fx0, kxk = _fx0(P, fzc, k, g, dfz, dpi, lmux, w)
    fy0, muy, kya, by, cy, shy, svy = _fy0(P, fzc, ta, gs, dfz, dpi, lmuy, w)

    # combined slip Fx (4.E50-4.E57)
    rbx2k = P[I_RBX2] * k
    bxa = (P[I_RBX1] + P[I_RBX3] * gs * gs) / math.sqrt(1.0 + rbx2k * rbx2k) * P[I_LXAL]
    exa = min(P[I_REX1] + P[I_REX2] * dfz, 1.0)
    fx = _weight(bxa, P[I_RCX1], exa, P[I_RHX1], ta) * fx0

    # combined slip Fy (4.E58-4.E67)
    rvy4a = P[I_RVY4] * ta
    dvyk = muy * fzc * (P[I_RVY1] + P[I_RVY2] * dfz + P[I_RVY3] * gs) / math.sqrt(1.0 + rvy4a * rvy4a)
    svyk = dvyk * math.sin(P[I_RVY5] * math.atan(P[I_RVY6] * k)) * P[I_LVYKA] * w
    rby2a = P[I_RBY2] * (ta - P[I_RBY3])
    byk = (P[I_RBY1] + P[I_RBY4] * gs * gs) / math.sqrt(1.0 + rby2a * rby2a) * P[I_LYKA]
    eyk = min(P[I_REY1] + P[I_REY2] * dfz, 1.0)
    gyk = _weight(byk, P[I_RCY1], eyk, P[I_RHY1] + P[I_RHY2] * dfz, k)
    fy = gyk * fy0 + svyk

    # aligning moment (4.E31-4.E49, 4.E71-4.E78; Bt and Dt camber terms as the 2010 paper)
    r0 = P[I_UNLOADED_RADIUS]
    lmuy_d = max(lmuy, _EPS)
    kya_p = kya + _EPS * _sgn(kya)
    alpha_r = ta + shy + svy / kya_p
    alpha_t = ta + P[I_QHZ1] + P[I_QHZ2] * dfz + (P[I_QHZ3] + P[I_QHZ4] * dfz) * gs
    bt = ((P[I_QBZ1] + P[I_QBZ2] * dfz + P[I_QBZ3] * dfz * dfz)
          * (1.0 + P[I_QBZ4] * g + P[I_QBZ5] * abs(g)) * P[I_LKY] / lmuy_d)
    ct = P[I_QCZ1]
    dtr = (fzc * r0 * P[I_DRV_INV_FZ0P] * (P[I_QDZ1] + P[I_QDZ2] * dfz) * (1.0 - P[I_PPZ1] * dpi)
          * (1.0 + P[I_QDZ3] * g + P[I_QDZ4] * g * g) * P[I_LTR])
    br = P[I_QBZ9] * P[I_LKY] / lmuy_d + P[I_QBZ10] * by * cy
    dr = (fzc * r0 * ((P[I_QDZ6] + P[I_QDZ7] * dfz) * P[I_LRES]
                      + ((P[I_QDZ8] + P[I_QDZ9] * dfz) * (1.0 + P[I_PPZ2] * dpi)
                         + (P[I_QDZ10] + P[I_QDZ11] * dfz) * abs(gs)) * gs * P[I_LKZC])
          * lmuy * ca)
    kk = kxk / kya_p * k
    alpha_t_eq = math.sqrt(alpha_t * alpha_t + kk * kk) * _sgn(alpha_t)
    alpha_r_eq = math.sqrt(alpha_r * alpha_r + kk * kk) * _sgn(alpha_r)
    et = ((P[I_QEZ1] + P[I_QEZ2] * dfz + P[I_QEZ3] * dfz * dfz)
          * (1.0 + (P[I_QEZ4] + P[I_QEZ5] * gs) * _TWO_OVER_PI * math.atan(bt * ct * alpha_t)))
    bta = bt * alpha_t_eq
    et = min(et, 1.0)
    t = dtr * math.cos(ct * math.atan(bta - et * (bta - math.atan(bta)))) * ca * w
    brar = br * alpha_r_eq
    mzr = dr / math.sqrt(1.0 + brar * brar) * w
    if gs != 0.0:  # Fy' of 4.E74 uses Fy0 at zero camber
        fy0_g0 = _fy0(P, fzc, ta, 0.0, dfz, dpi, lmuy, w)[0]
    else:
        fy0_g0 = fy0
    s_arm = r0 * (P[I_SSZ1] + P[I_SSZ2] * fy * P[I_DRV_INV_FNOMIN] + (P[I_SSZ3] + P[I_SSZ4] * dfz) * g) * P[I_LS]
    mz = -t * gyk * fy0_g0 + mzr + s_arm * fx

    # overturning moment (TNO MF 6.1 form, as MFeval)
    fzn = fzc * P[I_DRV_INV_FNOMIN]
    fyn = fy * P[I_DRV_INV_FNOMIN]
    qsx6 = P[I_QSX6] * fzn
    mx = (r0 * fzc * P[I_LMX] * (
        P[I_QSX1] * P[I_LVMX] - P[I_QSX2] * g * (1.0 + P[I_PPMX1] * dpi) + P[I_QSX3] * fyn
        + P[I_QSX4] * math.cos(P[I_QSX5] * math.atan(qsx6 * qsx6))
        * math.sin(P[I_QSX7] * g + P[I_QSX8] * math.atan(P[I_QSX9] * fyn))
        + P[I_QSX10] * math.atan(P[I_QSX11] * fzn) * g)
        + r0 * P[I_LMX] * (fy * (P[I_QSX13] + P[I_QSX14] * abs(g)) - fzc * P[I_QSX12] * g * abs(g)))

    # rolling resistance moment (2010 paper / MF 6.1 manual; the book's 4.E70 has Fz for Fz0)
    vn = avx * P[I_DRV_INV_LONGVL]
    my = -r0 * P[I_FNOMIN] * P[I_LMY] * (
        P[I_QSY1] + P[I_QSY2] * fx * P[I_DRV_INV_FNOMIN] + P[I_QSY3] * vn + P[I_QSY4] * vn * vn * vn * vn
        + (P[I_QSY5] + P[I_QSY6] * fzn) * g * g) * math.pow(fzn, P[I_QSY7])
    if dpi != 0.0:
        my *= math.pow(1.0 + dpi, P[I_QSY8])
    vr = avx * (1.0 + k_raw) / P[I_VXLOW]
    my *= math.sin(0.5 * math.pi * min(max(vr, -1.0), 1.0))

    return s * fx * rz, s * fy * rz, mz * rz, s * mx * rz, s * my * rz


@_jit
def mf_slip_stiffnesses(P, fz, gamma, pressure):
    """(Kxk [N], Kya [N/rad]): longitudinal slip stiffness (4.E15) and cornering stiffness
    (4.E25) at load fz [N], inclination gamma [rad]; proportional to fz above FZMAX."""
    if not (fz > 0.0):
        return 0.0, 0.0
    fzc = min(fz, P[I_FZMAX])
    rz = fz / fzc
    dpi = _dpi(P, pressure)
    dfz = (fzc - P[I_DRV_FZ0P]) * P[I_DRV_INV_FZ0P]
    g = min(max(gamma, P[I_CAMMIN]), P[I_CAMMAX])
    return _kxk(P, fzc, dfz, dpi) * rz, _kya(P, fzc, math.sin(g), dpi) * rz


@_jit
def _sigmas(P, fzc, rz, dfz, dpi, g, kxk, kya):
    """Relaxation lengths (sigma_kappa, sigma_alpha) [m] from Kxk, Kya at the clipped load."""
    r0 = P[I_UNLOADED_RADIUS]
    cx0 = P[I_LONGITUDINAL_STIFFNESS]
    if cx0 > 0.0:
        cx = cx0 * (1.0 + P[I_PCFX1] * dfz + P[I_PCFX2] * dfz * dfz) * (1.0 + P[I_PCFX3] * dpi)
        sk = abs(kxk) / max(cx, 0.01 * cx0)
    else:
        sk = ((P[I_PTX1] + P[I_PTX2] * dfz) * math.exp(-P[I_PTX3] * dfz) * P[I_LSGKP] * r0
              * fzc * P[I_DRV_INV_FNOMIN])
    cy0 = P[I_LATERAL_STIFFNESS]
    if cy0 > 0.0:
        cy = cy0 * (1.0 + P[I_PCFY1] * dfz + P[I_PCFY2] * dfz * dfz) * (1.0 + P[I_PCFY3] * dpi)
        sa = abs(kya) / max(cy, 0.01 * cy0)
    else:
        sa = (P[I_PTY1] * math.sin(2.0 * math.atan(fzc / (P[I_PTY2] * P[I_DRV_FZ0P])))
              * (1.0 - P[I_PKY3] * abs(g)) * r0 * P[I_LFZO] * P[I_LSGAL])
    smin = P[I_DRV_SIGMA_MIN]
    return max(sk * rz, smin), max(sa * rz, smin)


@_jit
def mf_relaxation_lengths(P, fz, gamma, pressure):
    """(sigma_kappa, sigma_alpha) [m] at load fz [N], inclination gamma [rad].

    MF 6.1 (2010 paper, Eqs. 17-19): sigma = K/C with the carcass stiffnesses
    C = C0 (1 + PCF*1 dfz + PCF*2 dfz^2)(1 + PCF*3 dpi) (LONGITUDINAL_/LATERAL_STIFFNESS);
    a file without them falls back to the MF 5.2 PTX1-3 / PTY1-2 formulas. Floored at
    1e-3 * UNLOADED_RADIUS (also at fz <= 0).
    """
    if not (fz > 0.0):
        return P[I_DRV_SIGMA_MIN], P[I_DRV_SIGMA_MIN]
    fzc = min(fz, P[I_FZMAX])
    rz = fz / fzc
    dpi = _dpi(P, pressure)
    dfz = (fzc - P[I_DRV_FZ0P]) * P[I_DRV_INV_FZ0P]
    g = min(max(gamma, P[I_CAMMIN]), P[I_CAMMAX])
    return _sigmas(P, fzc, rz, dfz, dpi, g, _kxk(P, fzc, dfz, dpi), _kya(P, fzc, math.sin(g), dpi))


@_jit
def _relax(x, a, b, dt):
    """Exact solution after dt of dx/dt = a - b x for constant a, b >= 0."""
    bdt = b * dt
    if bdt > 1e-9:
        e = math.exp(-bdt)
        return x * e + a * (-math.expm1(-bdt) / b)
    return x * (1.0 - bdt) + a * dt * (1.0 - 0.5 * bdt)


@_jit
def slip_state_step(P, u, v, vsx, vsy, vx, fz, gamma, pressure, dt):
    """Advance the transient-slip states by dt and return (u, v, kappa_t, alpha_t).

    u, v: longitudinal and lateral slip displacements [m] (contact deflections, signed like
    kappa and tan(alpha)); vsx = Vcx - Omega*Re and vsy = Vcy: slip velocities of the
    contact centre in ISO-W wheel axes [m/s]; vx = Vcx [m/s]; fz [N]; gamma [rad];
    pressure [Pa] (<= 0: INFLPRES); dt [s]. Model (first-order, Pacejka 3rd ed. §7.2):

        du/dt = -vsx - |vx| u / sigma_kappa,    dv/dt = +vsy - |vx| v / sigma_alpha,

    so the steady states are u/sigma_kappa = -vsx/|vx| = kappa and v/sigma_alpha =
    vsy/|vx| = tan(alpha) (ISO-W). Integrated exactly for inputs constant over dt (any
    speed, any dt, including vx = 0 where u, v integrate the slip velocity like a spring).
    The contact patch slides once its deflection reaches the friction limit:
    |u| <= sigma_kappa * max(k_pk, |vsx|/max(|vx|, VXLOW)) with k_pk = C tan(pi/2C) Dx/Kxk
    the peak slip of the Fx curve (likewise v with the Fy curve), which bounds the state
    at standstill and never binds in steady rolling. Below VXLOW the damping of MF-Tyre,
    k = DAMP_VLOW * 0.5 (1 + cos(pi |vx|/VXLOW)) [s], is added:

        kappa_t = (u - k vsx) / sigma_kappa,    tan(alpha_t) = (v + k vsy) / sigma_alpha,

    i.e. a force Cx*k*du/dt at standstill. fz <= 0 resets the states (0, 0, 0, 0).
    """
    if not (fz > 0.0):
        return 0.0, 0.0, 0.0, 0.0
    fzc = min(fz, P[I_FZMAX])
    rz = fz / fzc
    dpi = _dpi(P, pressure)
    dfz = (fzc - P[I_DRV_FZ0P]) * P[I_DRV_INV_FZ0P]
    g = min(max(gamma, P[I_CAMMIN]), P[I_CAMMAX])
    gs = math.sin(g)
    kxk = _kxk(P, fzc, dfz, dpi)
    kya = _kya(P, fzc, gs, dpi)
    sk, sa = _sigmas(P, fzc, rz, dfz, dpi, g, kxk, kya)
    avx = abs(vx)
    u = _relax(u, -vsx, avx / sk, dt)
    v = _relax(v, vsy, avx / sa, dt)
    vref = max(avx, P[I_VXLOW], _EPS)
    dx = abs(_mux(P, dfz, dpi, g, P[I_LMUX]) * fzc)
    dy = abs(_muy(P, dfz, dpi, gs, P[I_LMUY]) * fzc)
    cap_u = sk * max(P[I_DRV_PEAK_X] * dx / (abs(kxk) + _EPS), abs(vsx) / vref)
    cap_v = sa * max(P[I_DRV_PEAK_Y] * dy / (abs(kya) + _EPS), abs(vsy) / vref)
    u = min(max(u, -cap_u), cap_u)
    v = min(max(v, -cap_v), cap_v)
    vlow = P[I_VXLOW]
    k = 0.5 * P[I_DAMP_VLOW] * (1.0 + math.cos(math.pi * avx / vlow)) if avx < vlow else 0.0
    return u, v, (u - k * vsx) / sk, math.atan((v + k * vsy) / sa)


@_jit
def _vertical_terms(P, deflection, omega, fx, fy, pressure):
    """Shared terms of Eq. 20: rho (deflection + free-radius growth with speed) [m], the speed
    and horizontal-force correction factor [-], and the pressure-scaled Fz0 [N]."""
    r0 = P[I_UNLOADED_RADIUS]
    x = omega * r0 * P[I_DRV_INV_LONGVL]
    rho = deflection + r0 * (P[I_Q_RE0] - 1.0 + P[I_Q_V1] * x * x)
    fxn = P[I_Q_FCX] * fx * P[I_DRV_INV_FNOMIN]
    fyn = P[I_Q_FCY] * fy * P[I_DRV_INV_FNOMIN]
    corr = 1.0 + P[I_Q_V2] * abs(x) - fxn * fxn - fyn * fyn
    return rho, corr, (1.0 + P[I_PFZ1] * _dpi(P, pressure)) * P[I_FNOMIN]


@_jit
def mf_vertical_force(P, deflection, omega, fx, fy, gamma, pressure):
    """MF 6.1 vertical force [N] (book A3.3 / 2010 paper Eq. 20).

    deflection = r0 - rl [m] (r0 = UNLOADED_RADIUS, rl loaded radius); omega: spin rate
    [rad/s]; fx, fy: horizontal forces [N]; gamma [rad]; pressure [Pa] (<= 0: INFLPRES).
    rho = deflection + r0 (Q_RE0 - 1 + Q_V1 (omega r0/V0)^2) (free radius at speed minus rl),

        Fz = (1 + Q_V2 |omega| r0/V0 - (Q_FCX fx/Fz0)^2 - (Q_FCY fy/Fz0)^2)
             * ((Q_FZ1 + Q_FZ3 gamma^2) rho/r0 + Q_FZ2 (rho/r0)^2) (1 + PFZ1 dpi) Fz0,

    0 for rho <= 0 and never negative. The camber deflection r_c (1 - cos gamma) and
    bottoming are not modelled.
    """
    rho, corr, scale = _vertical_terms(P, deflection, omega, fx, fy, pressure)
    if not (rho > 0.0):
        return 0.0
    xr = rho * P[I_DRV_INV_R0]
    fz = (corr * ((P[I_DRV_QFZ1] + P[I_Q_FZ3] * gamma * gamma) * xr + P[I_Q_FZ2] * xr * xr)
          * scale)
    return max(fz, 0.0)


@_jit
def mf_vertical_stiffness(P, deflection, omega, fx, fy, gamma, pressure):
    """dFz/d(deflection) [N/m] of ``mf_vertical_force`` at the same arguments (0 where Fz is 0)."""
    rho, corr, scale = _vertical_terms(P, deflection, omega, fx, fy, pressure)
    if not (rho > 0.0):
        return 0.0
    if corr <= 0.0:
        return 0.0
    xr = rho * P[I_DRV_INV_R0]
    q1 = P[I_DRV_QFZ1] + P[I_Q_FZ3] * gamma * gamma
    if q1 * xr + P[I_Q_FZ2] * xr * xr <= 0.0:
        return 0.0
    return corr * (q1 + 2.0 * P[I_Q_FZ2] * xr) * P[I_DRV_INV_R0] * scale


@_jit
def mf_effective_radius(P, fz, omega, pressure):
    """Effective rolling radius Re [m] (2010 paper Eqs. 1, 7; Re = Vx/Omega in free rolling):

    Re = r0 (Q_RE0 + Q_V1 (omega r0/V0)^2) - (Fz0/Cz)(DREFF atan(BREFF Fz/Fz0) + FREFF Fz/Fz0),

    Cz = VERTICAL_STIFFNESS (1 + PFZ1 dpi); fz [N] (taken as 0 if negative), omega [rad/s].
    """
    r0 = P[I_UNLOADED_RADIUS]
    x = omega * r0 * P[I_DRV_INV_LONGVL]
    dpi = _dpi(P, pressure)
    fzn = max(fz, 0.0) * P[I_DRV_INV_FNOMIN]
    cz = P[I_DRV_CZ] * (1.0 + P[I_PFZ1] * dpi)
    return (r0 * (P[I_Q_RE0] + P[I_Q_V1] * x * x)
            - P[I_FNOMIN] / cz * (P[I_DREFF] * math.atan(P[I_BREFF] * fzn) + P[I_FREFF] * fzn))


# ----------------------------------------------------------------------------------------
# array drivers used by the Python API (agro_mj.tyre.magic_formula)


@_jit
def mf_forces_array(P, fz, kappa, alpha, gamma, vx, pressure, out):
    """``mf_forces`` over 1-D arrays of equal length n; writes out[0:5, i] = fx, fy, mz, mx, my."""
    for i in range(fz.shape[0]):
        f = mf_forces(P, fz[i], kappa[i], alpha[i], gamma[i], vx[i], pressure[i])
        out[0, i] = f[0]
        out[1, i] = f[1]
        out[2, i] = f[2]
        out[3, i] = f[3]
        out[4, i] = f[4]


@_jit
def slip_state_step_array(P, u, v, vsx, vsy, vx, fz, gamma, pressure, dt, kappa, alpha):
    """``slip_state_step`` over 1-D arrays: updates u, v in place, writes kappa, alpha."""
    for i in range(u.shape[0]):
        u[i], v[i], kappa[i], alpha[i] = slip_state_step(
            P, u[i], v[i], vsx[i], vsy[i], vx[i], fz[i], gamma[i], pressure[i], dt)


@_jit
def vertical_array(P, deflection, omega, fx, fy, gamma, pressure, out):
    """out[0, i] = Fz, out[1, i] = dFz/d(deflection) over 1-D arrays."""
    for i in range(deflection.shape[0]):
        out[0, i] = mf_vertical_force(P, deflection[i], omega[i], fx[i], fy[i], gamma[i], pressure[i])
        out[1, i] = mf_vertical_stiffness(P, deflection[i], omega[i], fx[i], fy[i], gamma[i], pressure[i])


@_jit
def load_array(P, fz, omega, gamma, pressure, out):
    """Load-dependent properties over 1-D arrays: out[0..4, i] = Re, Kxk, Kya, sigma_kappa, sigma_alpha."""
    for i in range(fz.shape[0]):
        out[0, i] = mf_effective_radius(P, fz[i], omega[i], pressure[i])
        out[1, i], out[2, i] = mf_slip_stiffnesses(P, fz[i], gamma[i], pressure[i])
        out[3, i], out[4, i] = mf_relaxation_lengths(P, fz[i], gamma[i], pressure[i])
