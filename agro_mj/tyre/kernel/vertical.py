"""Vertical force, its stiffness and the effective rolling radius (MF 6.1, 2010 paper
Eqs. 1, 7, 20)."""
import math

from agro_mj.tyre.kernel.common import jit, pressure_increment
from agro_mj.tyre.params import *
from agro_mj.tyre.params import check_layout

_LAYOUT_ID = 162908533  # params.LAYOUT_ID this file was written for (see params.check_layout)
check_layout(_LAYOUT_ID, __file__)

VERTICAL_FORCE_INPUTS = ("UNLOADED_RADIUS", "DRV_INV_LONGVL", "Q_RE0", "Q_V1", "Q_FCX", "Q_FCY", "DRV_INV_FNOMIN",
                         "Q_V2", "PFZ1", "INFLPRES", "PRESMIN", "PRESMAX", "NOMPRES", "DRV_INV_NOMPRES", "FNOMIN",
                         "DRV_INV_R0", "DRV_QFZ1", "Q_FZ3", "Q_FZ2")
"""The packed parameters (``I_*`` names) `mf_vertical_force` and `mf_vertical_stiffness` read:
two tyres equal in these give the same vertical law (a test perturbs every other one)."""


@jit
def _vertical_terms(P, deflection, omega, fx, fy, pressure):
    """Shared terms of Eq. 20: rho (deflection + free-radius growth with speed) [m], the speed
    and horizontal-force correction factor [-], and the pressure-scaled Fz0 [N]."""
    r0 = P[I_UNLOADED_RADIUS]
    x = omega * r0 * P[I_DRV_INV_LONGVL]
    rho = deflection + r0 * (P[I_Q_RE0] - 1.0 + P[I_Q_V1] * x * x)
    fxn = P[I_Q_FCX] * fx * P[I_DRV_INV_FNOMIN]
    fyn = P[I_Q_FCY] * fy * P[I_DRV_INV_FNOMIN]
    corr = 1.0 + P[I_Q_V2] * abs(x) - fxn * fxn - fyn * fyn
    return rho, corr, (1.0 + P[I_PFZ1] * pressure_increment(P, pressure)) * P[I_FNOMIN]


@jit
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


@jit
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


@jit
def mf_effective_radius(P, fz, omega, pressure):
    """Effective rolling radius Re [m] (2010 paper Eqs. 1, 7; Re = Vx/Omega in free rolling):

    Re = r0 (Q_RE0 + Q_V1 (omega r0/V0)^2) - (Fz0/Cz)(DREFF atan(BREFF Fz/Fz0) + FREFF Fz/Fz0),

    Cz = VERTICAL_STIFFNESS (1 + PFZ1 dpi); fz [N] (taken as 0 if negative), omega [rad/s].
    """
    r0 = P[I_UNLOADED_RADIUS]
    x = omega * r0 * P[I_DRV_INV_LONGVL]
    dpi = pressure_increment(P, pressure)
    fzn = max(fz, 0.0) * P[I_DRV_INV_FNOMIN]
    cz = P[I_DRV_CZ] * (1.0 + P[I_PFZ1] * dpi)
    return (r0 * (P[I_Q_RE0] + P[I_Q_V1] * x * x)
            - P[I_FNOMIN] / cz * (P[I_DREFF] * math.atan(P[I_BREFF] * fzn) + P[I_FREFF] * fzn))

