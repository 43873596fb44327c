"""A TIR file's parameters as the packed array the tyre kernels read (`pack`), with the
constants derived at pack time, and whether its turn slip can be used (`turn_slip_problem`)."""

import math

import numpy as np

from . import params as tp
from .probe import check_ranges
from .tir import TirError, TirFile


def pack(tir: TirFile) -> np.ndarray:
    """The parameter array ``P`` (layout ``params.NAMES``) of a parsed file, read-only.

    Missing keys take ``params.default``; sizes, loads and validity ranges are checked
    (`agro_mj.tyre.probe.check_ranges`); Q_FZ1 missing or 0 is derived from
    VERTICAL_STIFFNESS as MFeval does (stiffness at FNOMIN: Q_FZ1 = sqrt((Cz r0/Fz0)^2
    - 4 Q_FZ2)); INFLPRES defaults to NOMPRES; VXLOW <= 0 is taken as 1e-3 m/s. Turn slip
    is on (``DRV_TURN_SLIP`` = 1) when the file carries usable turn-slip coefficients
    (`turn_slip_problem` is None).
    """
    fittyp = tir.get("FITTYP")
    if fittyp is not None and int(fittyp) not in tp.FITTYPES:
        raise TirError(tir.path, tir.line_of("FITTYP"), "FITTYP",
                       f"FITTYP {fittyp} is not a Magic Formula 6.1/6.2 file (need one of {tp.FITTYPES})")
    P = np.empty(tp.N_PARAMS)
    for i, name in enumerate(tp.FILE_NAMES):
        value = tir.get(name)
        P[i] = tp.default(name) if value is None else float(value)
    check_ranges(tir, P)
    if tir.get("INFLPRES") is None:
        P[tp.I_INFLPRES] = P[tp.I_NOMPRES]
    P[tp.I_VXLOW] = max(P[tp.I_VXLOW], 1e-3)
    r0, fz0, q2 = P[tp.I_UNLOADED_RADIUS], P[tp.I_FNOMIN], P[tp.I_Q_FZ2]
    cz = P[tp.I_VERTICAL_STIFFNESS]
    q1 = P[tp.I_Q_FZ1]
    if q1 == 0.0:
        if not cz > 0.0:
            raise TirError(tir.path, tir.line_of("VERTICAL_STIFFNESS"), "VERTICAL_STIFFNESS",
                           "must be > 0 when Q_FZ1 is absent")
        q1 = math.sqrt(max((cz * r0 / fz0) ** 2 - 4.0 * q2, 0.0))
    if not cz > 0.0:
        cz = fz0 / r0 * math.sqrt(q1 * q1 + 4.0 * q2)
    nompres = P[tp.I_NOMPRES]
    derived = {
        "DRV_FZ0P": P[tp.I_LFZO] * fz0,
        "DRV_INV_FZ0P": 1.0 / (P[tp.I_LFZO] * fz0),
        "DRV_INV_FNOMIN": 1.0 / fz0,
        "DRV_INV_R0": 1.0 / r0,
        "DRV_INV_NOMPRES": 1.0 / nompres if nompres > 0.0 else 0.0,
        "DRV_INV_LONGVL": 1.0 / P[tp.I_LONGVL],
        "DRV_QFZ1": q1,
        "DRV_CZ": cz,
        "DRV_PEAK_X": _peak_factor(P[tp.I_PCX1] * P[tp.I_LCX]),
        "DRV_PEAK_Y": _peak_factor(P[tp.I_PCY1] * P[tp.I_LCY]),
        "DRV_SIGMA_MIN": 1e-3 * r0,
        "DRV_TURN_SLIP": 1.0 if turn_slip_problem(tir) is None else 0.0,
    }
    for name, value in derived.items():
        P[getattr(tp, "I_" + name)] = value
    for i, name in enumerate(tp.NAMES):
        if math.isnan(P[i]):
            raise TirError(tir.path, tir.line_of(name), name, "is NaN")
    P.flags.writeable = False
    return P


def turn_slip_problem(tir: TirFile) -> str | None:
    """Why the file's turn slip cannot be used (None: it can): the keys of
    ``params.TURN_SLIP_REQUIRED`` it lacks, or the one whose value the equations cannot take
    (PHYP1 = C_Hyphi > 0, PHYP2 != 0, 0 < QDRP1 = C_Drphi < 2)."""
    missing = [k for k in tp.TURN_SLIP_REQUIRED if tir.get(k) is None]
    if missing:
        return f"{tir.path.name} has no turn-slip coefficient(s) {', '.join(missing)} ([TURNSLIP_COEFFICIENTS])"
    value = {k: float(tir.get(k)) for k in tp.TURN_SLIP_REQUIRED}
    if not value["PHYP1"] > 0.0:
        return f"{tir.path.name}: PHYP1 = {value['PHYP1']:g} must be > 0 for turn slip"
    if value["PHYP2"] == 0.0:
        return f"{tir.path.name}: PHYP2 = 0 (no spin shift of Fy) cannot be used for turn slip"
    if not 0.0 < value["QDRP1"] < 2.0:
        return f"{tir.path.name}: QDRP1 = {value['QDRP1']:g} must be in (0, 2) for turn slip"
    return None


def _peak_factor(c: float) -> float:
    """x = C tan(pi/2C): a Magic Formula curve with E = 0 peaks at slip x*D/K. Shapes with
    C <= 1.1 have no distinct peak and are taken as C = 1.1 (x = 7.7)."""
    c = max(abs(c), 1.1)
    return c * math.tan(0.5 * math.pi / c)
