"""Layout of the packed Magic Formula 6.1 parameter array ``P`` read by the numba kernels.

``NAMES`` lists, in pack order, every ``.tir`` key the kernels read followed by the
constants derived from them at pack time (prefix ``DRV_``). For each name there is a
module-level int ``I_<NAME>`` (``P[I_FNOMIN]``); numba freezes these globals as
compile-time constants. ``LAYOUT_ID`` fingerprints the layout so that each kernel module
refuses to import against a different one (``check_layout``): numba's on-disk cache only
watches the file a kernel is defined in, not the globals it imports.

Defaults for keys missing from a file, as MFeval: coefficients 0, scaling factors
(``L*``) 1, except those in ``DEFAULTS``. Required keys are ``REQUIRED`` plus one key
of each group in ``REQUIRED_ONE_OF``.
"""

import math
import zlib

_MODEL = ("LONGVL", "VXLOW")
_DIMENSION = ("UNLOADED_RADIUS", "WIDTH", "RIM_RADIUS")
_OPERATING = ("INFLPRES", "NOMPRES")
_VERTICAL = (
    "FNOMIN", "VERTICAL_STIFFNESS", "VERTICAL_DAMPING", "BREFF", "DREFF", "FREFF",
    "Q_RE0", "Q_V1", "Q_V2", "Q_FZ1", "Q_FZ2", "Q_FZ3", "Q_FCX", "Q_FCY", "PFZ1",
)
_STRUCTURAL = (
    "LONGITUDINAL_STIFFNESS", "LATERAL_STIFFNESS", "DAMP_VLOW",
    "PCFX1", "PCFX2", "PCFX3", "PCFY1", "PCFY2", "PCFY3",
)
_LIMITS = (
    "PRESMIN", "PRESMAX", "FZMIN", "FZMAX", "KPUMIN", "KPUMAX",
    "ALPMIN", "ALPMAX", "CAMMIN", "CAMMAX",
)
_SCALING = (
    "LFZO", "LCX", "LMUX", "LEX", "LKX", "LHX", "LVX", "LCY", "LMUY", "LEY", "LKY",
    "LHY", "LVY", "LTR", "LRES", "LXAL", "LYKA", "LVYKA", "LS", "LKYC", "LKZC",
    "LVMX", "LMX", "LMY", "LMUV", "LSGKP", "LSGAL", "LMP",
)
_LONGITUDINAL = (
    "PCX1", "PDX1", "PDX2", "PDX3", "PEX1", "PEX2", "PEX3", "PEX4", "PKX1", "PKX2",
    "PKX3", "PHX1", "PHX2", "PVX1", "PVX2", "PPX1", "PPX2", "PPX3", "PPX4",
    "RBX1", "RBX2", "RBX3", "RCX1", "REX1", "REX2", "RHX1", "PTX1", "PTX2", "PTX3",
)
_OVERTURNING = tuple(f"QSX{i}" for i in range(1, 15)) + ("PPMX1",)
_LATERAL = (
    "PCY1", "PDY1", "PDY2", "PDY3", "PEY1", "PEY2", "PEY3", "PEY4", "PEY5",
    "PKY1", "PKY2", "PKY3", "PKY4", "PKY5", "PKY6", "PKY7", "PHY1", "PHY2",
    "PVY1", "PVY2", "PVY3", "PVY4", "PPY1", "PPY2", "PPY3", "PPY4", "PPY5",
    "RBY1", "RBY2", "RBY3", "RBY4", "RCY1", "REY1", "REY2", "RHY1", "RHY2",
    "RVY1", "RVY2", "RVY3", "RVY4", "RVY5", "RVY6", "PTY1", "PTY2",
)
_ROLLING = tuple(f"QSY{i}" for i in range(1, 9))
_ALIGNING = (
    "QBZ1", "QBZ2", "QBZ3", "QBZ4", "QBZ5", "QBZ9", "QBZ10", "QCZ1",
    "QDZ1", "QDZ2", "QDZ3", "QDZ4", "QDZ6", "QDZ7", "QDZ8", "QDZ9", "QDZ10", "QDZ11",
    "QEZ1", "QEZ2", "QEZ3", "QEZ4", "QEZ5", "QHZ1", "QHZ2", "QHZ3", "QHZ4",
    "PPZ1", "PPZ2", "SSZ1", "SSZ2", "SSZ3", "SSZ4",
)
_TURN_SLIP = (
    "PDXP1", "PDXP2", "PDXP3", "PKYP1", "PDYP1", "PDYP2", "PDYP3", "PDYP4",
    "PHYP1", "PHYP2", "PHYP3", "PHYP4", "PECP1", "PECP2",
    "QDTP1", "QCRP1", "QCRP2", "QBRP1", "QDRP1",
)

#: ``.tir`` keys read by the kernels, in pack order.
FILE_NAMES = (
    _MODEL + _DIMENSION + _OPERATING + _VERTICAL + _STRUCTURAL + _LIMITS + _SCALING
    + _LONGITUDINAL + _OVERTURNING + _LATERAL + _ROLLING + _ALIGNING + _TURN_SLIP
)
#: The ``[TURNSLIP_COEFFICIENTS]`` of MF 6.1 (Pacejka 2012, 4.76-4.106).
TURN_SLIP_NAMES = _TURN_SLIP
#: Turn-slip keys without which the turn-slip equations are undefined (they divide by
#: C_Hyphi = PHYP1, D_Hyphi = PHYP2 + PHYP3 dfz, sin(pi/2 C_Drphi), C_Drphi = QDRP1, and
#: M_zphiinf ~ QCRP1): a file carrying them has turn slip on by default.
TURN_SLIP_REQUIRED = ("PHYP1", "PHYP2", "QCRP1", "QDRP1")

#: Constants computed at pack time (``agro_mj.tyre.packing.pack``).
DERIVED_NAMES = (
    "DRV_FZ0P",        # LFZO * FNOMIN [N]
    "DRV_INV_FZ0P",    # 1 / (LFZO * FNOMIN) [1/N]
    "DRV_INV_FNOMIN",  # 1 / FNOMIN [1/N]
    "DRV_INV_R0",      # 1 / UNLOADED_RADIUS [1/m]
    "DRV_INV_NOMPRES",  # 1 / NOMPRES [1/Pa], 0 when the file has no NOMPRES (no pressure effects)
    "DRV_INV_LONGVL",  # 1 / LONGVL [s/m]
    "DRV_QFZ1",        # Q_FZ1 used (from the file, or derived from VERTICAL_STIFFNESS) [-]
    "DRV_CZ",          # vertical stiffness at FNOMIN, nominal pressure [N/m]
    "DRV_PEAK_X",      # C*tan(pi/(2C)) of the Fx curve: peak slip = DRV_PEAK_X * Dx / Kxk
    "DRV_PEAK_Y",      # C*tan(pi/(2C)) of the Fy curve: peak tan(alpha) = DRV_PEAK_Y * Dy / |Kya|
    "DRV_SIGMA_MIN",   # floor of the relaxation lengths, 1e-3 * UNLOADED_RADIUS [m]
    "DRV_TURN_SLIP",   # 1: turn slip on (MF 6.1 zeta factors from phi, phi_t), 0: off (all zeta = 1)
)

NAMES = FILE_NAMES + DERIVED_NAMES
N_PARAMS = len(NAMES)

#: Non-zero defaults of optional keys (anything else missing is 0, ``L*`` factors are 1).
DEFAULTS = {
    "VXLOW": 1.0,
    "Q_RE0": 1.0,
    "LMUV": 0.0,
    "PRESMIN": 0.0,
    "PRESMAX": math.inf,
    "FZMIN": 0.0,
    "FZMAX": math.inf,
    "KPUMIN": -math.inf,
    "KPUMAX": math.inf,
    "ALPMIN": -math.inf,
    "ALPMAX": math.inf,
    "CAMMIN": -math.inf,
    "CAMMAX": math.inf,
}
#: Keys that must be in every file.
REQUIRED = ("UNLOADED_RADIUS", "WIDTH", "FNOMIN", "LONGVL")
#: Groups of keys of which at least one must be in the file.
REQUIRED_ONE_OF = (("VERTICAL_STIFFNESS", "Q_FZ1"),)
#: FITTYP values whose equations the kernels implement (MF 6.1; 6.2 files share them).
FITTYPES = (61, 62)


def default(name: str) -> float:
    """Value used for ``name`` when the file lacks it."""
    if name in DEFAULTS:
        return DEFAULTS[name]
    return 1.0 if name.startswith("L") and name in _SCALING else 0.0


for _i, _name in enumerate(NAMES):
    globals()["I_" + _name] = _i
del _i, _name

LAYOUT_ID = zlib.crc32(",".join(NAMES).encode())


def check_layout(written_for: int, kernel_file: str) -> None:
    """Refuse to import a kernel module written for another layout of ``P``."""
    if LAYOUT_ID != written_for:
        raise ImportError(
            f"agro_mj.tyre.params layout changed (LAYOUT_ID {LAYOUT_ID}); review the "
            f"kernels and set _LAYOUT_ID = {LAYOUT_ID} in {kernel_file}"
        )


__all__ = ["NAMES", "N_PARAMS", "LAYOUT_ID"] + ["I_" + n for n in NAMES]
