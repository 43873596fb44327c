"""Friendly, vectorised Magic Formula 6.1 API over the numba kernels of ``agro_mj.tyre.kernel``.

>>> mf = MagicFormula.from_tir("models/hunter_se_paper/tyre.tir")
>>> f = mf.steady_state(fz=250.0, kappa=0.05, alpha=np.radians(3.0))
>>> f.fx, f.fy                      # N, ISO-W axes (positive alpha -> negative fy)

Inputs broadcast against each other (NumPy rules); outputs have the broadcast shape
(plain floats when every input is a scalar). Non-finite inputs raise ``ValueError``.
"""

import dataclasses
import hashlib
import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from agro_mj.terrain.input_files import InputFileError, read_bytes

from . import kernel
from .kernel.forces import OMEGA_LIMIT
from . import params as tp
from .mirror import measured_side, mirror_packed
from .packing import pack, turn_slip_problem
from .probe import probe
from .tir import TirError, TirFile, read_tir


def _finite(name: str, value) -> np.ndarray:
    a = np.asarray(value, dtype=np.float64)
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return a


def _broadcast(**arrays):
    """Validated float64 inputs broadcast to one shape, flattened: (shape, [1-D arrays]), each
    read-only (`agro_mj.tyre.kernel.arrays.read_only`: one compiled specialisation of the array
    kernels whichever inputs were scalars)."""
    checked = {k: _finite(k, v) for k, v in arrays.items()}
    try:
        shape = np.broadcast_shapes(*(a.shape for a in checked.values()))
    except ValueError:
        shapes = ", ".join(f"{k}{a.shape}" for k, a in checked.items())
        raise ValueError(f"inputs do not broadcast: {shapes}") from None
    flat = [kernel.read_only(np.ascontiguousarray(np.broadcast_to(a, shape)).ravel()) for a in checked.values()]
    return shape, flat


def _pressure_arg(pressure):
    if pressure is None:
        return 0.0
    p = _finite("pressure", pressure)
    if np.any(p <= 0.0):
        raise ValueError(f"pressure must be > 0 Pa (or None for the file's INFLPRES), got {pressure!r}")
    return p


def _shaped(a: np.ndarray, shape):
    a = a.reshape(shape)
    return float(a) if shape == () else a


@dataclass(frozen=True)
class TyreForces:
    """Steady-state tyre forces [N] and moments [N·m] at the contact point, ISO-W axes."""

    fx: np.ndarray
    fy: np.ndarray
    mz: np.ndarray
    mx: np.ndarray
    my: np.ndarray


@lru_cache(maxsize=16)
def _shared_tyre(path: str, digest: str) -> "MagicFormula":
    return MagicFormula.from_tir(path)


@dataclass(frozen=True, eq=False)
class MagicFormula:
    """A Magic Formula 6.1 tyre: the parsed file and its packed parameters; ``mirrored``: the
    tyre mounted on the other side of the vehicle than the file's (`mirror`)."""

    tir: TirFile
    packed: np.ndarray
    mirrored: bool = False

    @classmethod
    def from_tir(cls, path) -> "MagicFormula":
        """Read, pack and probe a ``.tir`` file (``TirError``, a ``ValueError``, naming the file,
        line and key if it is unusable, `agro_mj.tyre.probe`, or is no regular file)."""
        tir = read_tir(path)
        measured_side(tir)  # TYRESIDE, when given, is LEFT or RIGHT
        packed = pack(tir)
        probe(tir, packed)
        return cls(tir=tir, packed=packed)

    @classmethod
    def shared(cls, path) -> "MagicFormula":
        """`from_tir`, read once per process and file content (the plants and run descriptions
        of a sweep share it): treat it as read-only (its ``packed`` array above all)."""
        try:
            data = read_bytes(path, "tyre")
        except InputFileError as exc:
            raise TirError(Path(exc.value), None, None, f"cannot read: {exc}") from exc
        return _shared_tyre(str(Path(path).resolve()), hashlib.sha1(data).hexdigest())

    def _p(self, name: str) -> float:
        return float(self.packed[getattr(tp, "I_" + name)])

    @property
    def path(self) -> Path:
        return self.tir.path

    @property
    def unloaded_radius(self) -> float:
        """Free tyre radius r0 [m]."""
        return self._p("UNLOADED_RADIUS")

    @property
    def width(self) -> float:
        """Nominal section width [m]."""
        return self._p("WIDTH")

    @property
    def rim_radius(self) -> float:
        """Rim radius [m] (0 if the file has none)."""
        return self._p("RIM_RADIUS")

    @property
    def fnomin(self) -> float:
        """Nominal load Fz0 [N]."""
        return self._p("FNOMIN")

    @property
    def longvl(self) -> float:
        """Reference speed V0 [m/s]."""
        return self._p("LONGVL")

    @property
    def vxlow(self) -> float:
        """Speed below which the low-speed treatment acts [m/s]."""
        return self._p("VXLOW")

    @property
    def nompres(self) -> float:
        """Nominal inflation pressure [Pa] (0 if the file has none)."""
        return self._p("NOMPRES")

    @property
    def inflpres(self) -> float:
        """Inflation pressure used when none is given [Pa]."""
        return self._p("INFLPRES")

    @property
    def vertical_stiffness(self) -> float:
        """Vertical stiffness at FNOMIN and nominal pressure [N/m]."""
        return self._p("DRV_CZ")

    @property
    def vertical_damping(self) -> float:
        """VERTICAL_DAMPING [N·s/m]."""
        return self._p("VERTICAL_DAMPING")

    @property
    def turn_slip(self) -> bool:
        """Turn slip on: MF 6.1's zeta factors from the spin and turn slip (Pacejka 2012, §4.3.3)."""
        return self._p("DRV_TURN_SLIP") > 0.5

    @lru_cache(maxsize=8)  # noqa: B019  (one variant per shared tyre: the plants of a sweep share it)
    def with_turn_slip(self, on: bool) -> "MagicFormula":
        """This tyre with turn slip on or off (itself when unchanged); on needs the file's
        turn-slip coefficients (`turn_slip_problem`), else ``ValueError`` says which."""
        on = bool(on)
        if on == self.turn_slip:
            return self
        if on:
            problem = turn_slip_problem(self.tir)
            if problem is not None:
                raise ValueError(f"turn slip cannot be switched on: {problem}")
        packed = self.packed.copy()
        packed[tp.I_DRV_TURN_SLIP] = 1.0 if on else 0.0
        packed.flags.writeable = False
        return dataclasses.replace(self, packed=packed)

    @lru_cache(maxsize=1)  # noqa: B019  (one mirror image per shared tyre)
    def mirror(self) -> "MagicFormula":
        """The same tyre mounted on the other side of the vehicle: its mirror image
        (`agro_mj.tyre.mirror`: Fy, Mz, Mx change sign with alpha, gamma and psi_dot)."""
        return dataclasses.replace(self, packed=mirror_packed(self.packed), mirrored=not self.mirrored)

    def steady_state(self, fz, kappa, alpha, gamma=0.0, vx=None, pressure=None, psi_dot=0.0,
                     omega=None) -> TyreForces:
        """Steady-state forces and moments: fz [N], kappa [-], alpha [rad], gamma [rad],
        vx [m/s] (default LONGVL), pressure [Pa] (default INFLPRES); with turn slip on,
        psi_dot: yaw rate of the wheel plane about the contact normal [rad/s] and omega:
        spin rate [rad/s] (default (1 + kappa) vx / Re, the rolling wheel's)."""
        vx = self.longvl if vx is None else vx
        if omega is None:  # the rolling wheel's, within the spin the kernel reads (OMEGA_LIMIT)
            bound = OMEGA_LIMIT * self.unloaded_radius
            with np.errstate(over="ignore", invalid="ignore"):
                rolling = np.clip((1.0 + _finite("kappa", kappa)) * _finite("vx", vx), -bound, bound)
            omega = rolling / self.effective_radius(fz, rolling / self.unloaded_radius, pressure)
        shape, (fz_, k_, a_, g_, v_, p_, r_, w_) = _broadcast(
            fz=fz, kappa=kappa, alpha=alpha, gamma=gamma, vx=vx, pressure=_pressure_arg(pressure),
            psi_dot=psi_dot, omega=omega)
        out = np.empty((5, fz_.size))
        kernel.mf_forces_array(kernel.read_only(self.packed), fz_, k_, a_, g_, v_, p_, r_, w_, out)
        return TyreForces(*(_shaped(out[i], shape) for i in range(5)))

    def _vertical(self, deflection, omega, fx, fy, gamma, pressure):
        shape, flat = _broadcast(deflection=deflection, omega=omega, fx=fx, fy=fy, gamma=gamma,
                                 pressure=_pressure_arg(pressure))
        out = np.empty((2, flat[0].size))
        kernel.vertical_array(kernel.read_only(self.packed), *flat, out)
        return shape, out

    def vertical_force(self, deflection, omega=0.0, fx=0.0, fy=0.0, gamma=0.0, pressure=None):
        """MF 6.1 vertical force [N] at deflection r0 - rl [m], spin rate omega [rad/s],
        horizontal forces fx, fy [N], inclination gamma [rad]."""
        shape, out = self._vertical(deflection, omega, fx, fy, gamma, pressure)
        return _shaped(out[0], shape)

    def vertical_stiffness_at(self, deflection, omega=0.0, fx=0.0, fy=0.0, gamma=0.0, pressure=None):
        """dFz/d(deflection) [N/m] of ``vertical_force`` at the same arguments."""
        shape, out = self._vertical(deflection, omega, fx, fy, gamma, pressure)
        return _shaped(out[1], shape)

    def _load(self, fz, omega, gamma, pressure):
        shape, flat = _broadcast(fz=fz, omega=omega, gamma=gamma, pressure=_pressure_arg(pressure))
        out = np.empty((5, flat[0].size))
        kernel.load_array(kernel.read_only(self.packed), *flat, out)
        return shape, out

    def effective_radius(self, fz, omega=0.0, pressure=None):
        """Effective rolling radius Re [m] at load fz [N] and spin rate omega [rad/s]."""
        shape, out = self._load(fz, omega, 0.0, pressure)
        return _shaped(out[0], shape)

    def slip_stiffness(self, fz, gamma=0.0, pressure=None):
        """Longitudinal slip stiffness Kxk = dFx/dkappa [N] (4.E15)."""
        shape, out = self._load(fz, 0.0, gamma, pressure)
        return _shaped(out[1], shape)

    def cornering_stiffness(self, fz, gamma=0.0, pressure=None):
        """Cornering stiffness Kya = dFy/dalpha [N/rad] (4.E25; negative for the usual fit)."""
        shape, out = self._load(fz, 0.0, gamma, pressure)
        return _shaped(out[2], shape)

    def relaxation_lengths(self, fz, gamma=0.0, pressure=None):
        """(sigma_kappa, sigma_alpha) [m] at load fz [N]."""
        shape, out = self._load(fz, 0.0, gamma, pressure)
        return _shaped(out[3], shape), _shaped(out[4], shape)

    def deflection_at(self, fz: float, pressure=None) -> float:
        """The deflection [m] at which the tyre carries ``fz`` [N] on rigid ground (bisection on
        ``vertical_force``, at rest)."""
        lo, hi = 0.0, self.unloaded_radius
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if float(self.vertical_force(mid, pressure=pressure)) < fz else (lo, mid)
        return 0.5 * (lo + hi)

    def contact_patch(self, fz: float, pressure=None) -> tuple[float, float]:
        """Half-length a and half-width b [m] of the contact patch on rigid ground at load ``fz``
        [N] (MF-Swift, Pacejka & Besselink 2012, App. 3: a = r0 (Q_RA2 rho/r0 + Q_RA1
        sqrt(rho/r0)), b = w (Q_RB2 rho/r0 + Q_RB1 (rho/r0)^(1/3)), rho the deflection);
        (0, 0) when the file has no contact-patch coefficients."""
        g = self.tir.get
        if g("Q_RA1") is None or g("Q_RB1") is None:
            return 0.0, 0.0
        r = self.deflection_at(fz, pressure) / self.unloaded_radius
        a = self.unloaded_radius * (float(g("Q_RA2", 0.0)) * r + float(g("Q_RA1")) * math.sqrt(r))
        b = self.width * (float(g("Q_RB2", 0.0)) * r + float(g("Q_RB1")) * r ** (1.0 / 3.0))
        return a, b

    @lru_cache(maxsize=32)  # noqa: B019  (tyres are long-lived, shared objects; 80 bisection steps each)
    def ground_pressure(self, pressure=None) -> float:
        """The tyre's inflation plus carcass pressure p_i + p_c [Pa] (Wong, *Theory of Ground
        Vehicles*, Ch. 2: the mean ground pressure of the tyre on a hard surface, which decides
        its rigid or elastic mode on soil): p_i the inflation pressure (``pressure`` or
        INFLPRES), p_c = max(0, FNOMIN / (4 a b) - p_i) from the contact patch at FNOMIN, the
        part of the hard-ground pressure the air does not carry."""
        p_i = float(pressure) if pressure is not None else self.inflpres
        a, b = self.contact_patch(self.fnomin, p_i)
        p_hard = self.fnomin / (4.0 * a * b) if a > 0.0 and b > 0.0 else 0.0
        return p_i + max(0.0, p_hard - p_i)

    def transient(self, n: int = 4) -> "TransientSlip":
        """Transient-slip states for n wheels sharing this tyre."""
        return TransientSlip(self, n)


class TransientSlip:
    """Relaxation-length slip states (``kernel.slip_state_step``) of n wheels.

    ``u``, ``v``: slip displacements [m]; ``step`` advances them and returns the slips to
    feed ``MagicFormula.steady_state`` (or ``kernel.mf_forces``).
    """

    def __init__(self, mf: MagicFormula, n: int = 4):
        if n < 1:
            raise ValueError(f"n must be >= 1, got {n}")
        self.mf = mf
        self.n = n
        self.u = np.zeros(n)
        self.v = np.zeros(n)

    def reset(self) -> None:
        """Zero the states (undeflected tyres)."""
        self.u[:] = 0.0
        self.v[:] = 0.0

    def step(self, vsx, vsy, vx, fz, dt, gamma=0.0, pressure=None):
        """Advance by dt [s]: vsx = Vcx - Omega*Re, vsy = Vcy, vx = Vcx [m/s], fz [N],
        gamma [rad], each a scalar or n values. Returns (kappa, alpha) arrays of n."""
        dt = float(_finite("dt", dt))
        if dt < 0.0:
            raise ValueError(f"dt must be >= 0, got {dt}")
        shape, flat = _broadcast(vsx=vsx, vsy=vsy, vx=vx, fz=fz, gamma=gamma,
                                 pressure=_pressure_arg(pressure), n=np.zeros(self.n))
        if shape != (self.n,):
            raise ValueError(f"inputs must be scalars or {self.n} values, got shape {shape}")
        kappa = np.empty(self.n)
        alpha = np.empty(self.n)
        kernel.slip_state_step_array(kernel.read_only(self.mf.packed), self.u, self.v, *flat[:6], dt, kappa, alpha)
        return kappa, alpha
