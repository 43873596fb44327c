"""Loops of the scalar kernels over 1-D arrays, for the Python API (agro_mj.tyre.magic_formula).

numba compiles a kernel once per argument type, and an array's type includes whether it is
writable: the callers pass the packed parameters and the inputs read-only (`read_only`), the
outputs writable, so that each loop has one compiled specialisation whatever the inputs' origin
(a broadcast scalar, a caller's array, a probe's grid).
"""

import numpy as np

from agro_mj.tyre.kernel.common import jit
from agro_mj.tyre.kernel.forces import mf_forces
from agro_mj.tyre.kernel.relaxation import mf_relaxation_lengths, mf_slip_stiffnesses, slip_state_step
from agro_mj.tyre.kernel.vertical import mf_effective_radius, mf_vertical_force, mf_vertical_stiffness


def read_only(a: np.ndarray) -> np.ndarray:
    """A read-only view of ``a`` (the array loops' inputs, module docstring)."""
    view = a.view()
    view.flags.writeable = False
    return view


@jit
def mf_forces_array(P, fz, kappa, alpha, gamma, vx, pressure, psi_dot, omega, out):
    """``mf_forces`` over 1-D arrays of equal length n; writes out[0:5, i] = fx, fy, mz, mx, my."""
    for i in range(fz.shape[0]):
        f = mf_forces(P, fz[i], kappa[i], alpha[i], gamma[i], vx[i], pressure[i], psi_dot[i], omega[i])
        out[0, i] = f[0]
        out[1, i] = f[1]
        out[2, i] = f[2]
        out[3, i] = f[3]
        out[4, i] = f[4]


@jit
def slip_state_step_array(P, u, v, vsx, vsy, vx, fz, gamma, pressure, dt, kappa, alpha):
    """``slip_state_step`` over 1-D arrays: updates u, v in place, writes kappa, alpha."""
    for i in range(u.shape[0]):
        u[i], v[i], kappa[i], alpha[i] = slip_state_step(
            P, u[i], v[i], vsx[i], vsy[i], vx[i], fz[i], gamma[i], pressure[i], dt)


@jit
def vertical_array(P, deflection, omega, fx, fy, gamma, pressure, out):
    """out[0, i] = Fz, out[1, i] = dFz/d(deflection) over 1-D arrays."""
    for i in range(deflection.shape[0]):
        out[0, i] = mf_vertical_force(P, deflection[i], omega[i], fx[i], fy[i], gamma[i], pressure[i])
        out[1, i] = mf_vertical_stiffness(P, deflection[i], omega[i], fx[i], fy[i], gamma[i], pressure[i])


@jit
def load_array(P, fz, omega, gamma, pressure, out):
    """Load-dependent properties over 1-D arrays: out[0..4, i] = Re, Kxk, Kya, sigma_kappa, sigma_alpha."""
    for i in range(fz.shape[0]):
        out[0, i] = mf_effective_radius(P, fz[i], omega[i], pressure[i])
        out[1, i], out[2, i] = mf_slip_stiffnesses(P, fz[i], gamma[i], pressure[i])
        out[3, i], out[4, i] = mf_relaxation_lengths(P, fz[i], gamma[i], pressure[i])

