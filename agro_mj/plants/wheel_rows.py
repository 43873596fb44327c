"""The per-wheel parts of a plant step both plants' compiled loops share: recording what the
wheel-on-ground kernel found (`wheels_done`) and writing a row's per-wheel columns
(`wheel_columns`, the layout `agro_mj.plants.layout.PLANT_COLUMNS`)."""

from __future__ import annotations

from numba import njit

from agro_mj.physics.contact import D_ALPHA, D_FX, D_FY, D_FZ, D_GAMMA, D_KAPPA, D_MZ, D_SINKAGE
from agro_mj.plants.layout import (BAD_WHEEL, N_WHEEL_SIGNALS, O_DRIVE, O_GAMMA, O_WHEEL, OW_ALPHA, OW_FX, OW_FY,
                                   OW_FZ, OW_KAPPA, OW_MZ, OW_OMEGA, OW_SINKAGE, OW_SUSP, PS_BOGGED, PS_CODE, PS_STEP,
                                   PS_WHEEL)


@njit(cache=True)
def wheels_done(status, step, bad, bogged):
    """Record the outcome of `agro_mj.physics.wheel_ground.wheels_on_ground` at physics step
    ``step``: the bogged wheels, and a ``BAD_WHEEL`` fault when a wheel's wrench is not
    finite (``bad`` >= 0). Returns True on the fault."""
    status[PS_BOGGED] |= bogged
    if bad < 0:
        return False
    status[PS_CODE] = BAD_WHEEL
    status[PS_STEP] = step
    status[PS_WHEEL] = bad
    return True


@njit(cache=True)
def wheel_columns(row, diag, omega, travel, motor, brakes):
    """Write the per-wheel columns of a `PLANT_COLUMNS` row: tyre diagnostics, spin rates
    [rad/s], suspension travels [m], motor and brake torques [N m], the tyres' camber [rad]."""
    for k in range(4):
        g = diag[k]
        j = O_WHEEL + N_WHEEL_SIGNALS * k
        row[j + OW_FZ] = g[D_FZ]
        row[j + OW_FX] = g[D_FX]
        row[j + OW_FY] = g[D_FY]
        row[j + OW_MZ] = g[D_MZ]
        row[j + OW_KAPPA] = g[D_KAPPA]
        row[j + OW_ALPHA] = g[D_ALPHA]
        row[j + OW_SINKAGE] = g[D_SINKAGE]
        row[j + OW_OMEGA] = omega[k]
        row[j + OW_SUSP] = travel[k]
        row[O_DRIVE + 2 * k] = motor[k]
        row[O_DRIVE + 2 * k + 1] = brakes[k]
        row[O_GAMMA + k] = g[D_GAMMA]
