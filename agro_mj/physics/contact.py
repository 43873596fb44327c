"""Tyre on soil: the one contact path both plants call, every step, for every wheel.

Per wheel (``wheel_contact``, compiled with numba, scalar):

1. geometry: wheel centre C, unit spin axis a (wheel's left), ground height h and unit
   normal n under C. Camber gamma = asin(n.a) (rotation about the contact x axis). The
   penetration of the unloaded tyre circle into the ground plane is
   ``delta = r0 cos(gamma) - n.(C - G)``.
2. soil plasticity (Wong): loading follows Bekker's curve; unloading and reloading follow
   the elastic stiffness k_unload from the deepest sinkage reached, which each wheel
   remembers while it stays on the same ground (the memory fades over one contact length
   of travel). Ground already compacted by ruts reloads as p = min(k_u s, p_B(z_g + s)).
3. on rigid ground (``hard``) the tyre alone deflects: Fz = MF 6.1's vertical force at the
   deflection delta (paper Eq. 20), and the Magic Formula's forces and moments (with its
   transient slips and turn slip) make the wrench, at the contact point.
4. on soil, one of two laws (``model``, `SOIL_MODELS`, the run value ``soil_model``):

   - ``wong_reece`` (default): the normal and shear stresses of Wong and Reece over the contact
     arc, with Ishigami's lateral shear and Lyasko's slip-sinkage, the tyre rigid or flattened at
     its inflation plus carcass pressure (`agro_mj.terrain.wong_reece`), their state between
     steps and the slip radius (`agro_mj.physics.wong_reece_contact`); the wrench through the
     centre with the stresses' moments;
   - ``uniform``: the tyre's mode by Wong's criterion (`agro_mj.terrain.soil_laws.tyre_soil_load_k`:
     rigid, sinkage z = delta, Bekker's pressure (paper Eq. 21, read as a pressure) over the
     leading arc; or flattened at p_i + p_c); MF 6.1's combined-slip forces at that load,
     bounded by the soil's shear strength (c A + Fz tan(phi), A = b l) times the mean
     Janosi-Hanamoto factor over the patch's shear-displacement profile (a per-wheel state,
     `agro_mj.terrain.soil_laws.shear_profile_step_k`: in steady rolling Wong's j = i x and
     (1 - i) x tan(alpha); at rest the integrated slip, uncapped, so a braked wheel holds up to
     the soil's Mohr-Coulomb strength); compaction resistance Rc = b int_0^z p ds through the
     centre, mobilised by forward travel (a wall of elastic give Rc/(k_u b z)), so at rest a
     reaction up to Rc against forward motion and none backward (the wheel rolls back over its
     own rut), never a viscous damper.

   In both the slips are taken with the soil's slip radius: the undeformed radius r0 in the
   rigid mode, the flat's distance r0 - rho from the axle in the elastic one (on hard ground
   the tyre's effective rolling radius); the same law is used at rest (a parked wheel sinks as
   a slowly rolling one; documented departure: a static wheel would bear symmetrically).
5. slips: transient slip states of the tyre (relaxation lengths of MF 6.1, low-speed
   damping) from the contact-centre slip velocities (the caller passes the contact centre's
   velocity, `agro_mj.physics.wheel_ground`) -> kappa', alpha' (the table's kappa, alpha).
6. wrench: world frame, about the wheel centre.

The soil laws are the compiled kernels of `agro_mj.terrain.soil_laws` and
`agro_mj.terrain.wong_reece`; this module only combines them. Bulldozing resistance is not
modelled (small for sinkage << wheel radius; said in docs).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from agro_mj.physics.contact_state import (D_ALPHA, D_DEFLECTION, D_DUG, D_FLAT, D_FX, D_FY, D_FZ, D_GAMMA,  # noqa: F401
                                           D_KAPPA, D_LENGTH, D_MX, D_MY, D_MZ, D_RC, D_RE, D_RESIST, D_SHEAR,
                                           D_SINKAGE, D_SLIP, D_THRUST, D_VX, N_DIAG, N_STATE, ST_DELTA, ST_DUG, ST_FX,
                                           ST_FY,
                                           ST_GEOM, ST_JM_X, ST_JM_Y, ST_JR_X, ST_JR_Y, ST_RC, ST_SLIP, ST_U, ST_V,
                                           ST_ZMAX, N_WHEEL_ROW, W_AXIS, W_CENTRE, W_FORCE, W_NORMAL, W_TORQUE,
                                           W_VC, wheel_row)
from agro_mj.physics.wong_reece_contact import RC_BUILD_MIN, wong_reece_wrench
from agro_mj.tyre.kernel import mf_effective_radius, mf_forces, mf_vertical_force, slip_state_step
from agro_mj.tyre import params as TP
from agro_mj.terrain.soil_laws import (
    S_K,
    S_KU,
    S_RIGID,
    compaction_mobilisation_step_k,
    compaction_resistance_k,
    janosi_profile_factor_k,
    shear_profile_step_k,
    shear_strength_k,
    tyre_soil_load_k,
)
from agro_mj.terrain.wong_reece import N_WR, wr_static_load_k

# the kernel under the name earlier callers use
compaction_resistance = compaction_resistance_k

SOIL_WONG_REECE, SOIL_UNIFORM = 1.0, 0.0
SOIL_MODELS = {"wong_reece": SOIL_WONG_REECE, "uniform": SOIL_UNIFORM}
"""The laws of a wheel on soil, by name (the run value ``soil_model``): Wong–Reece stresses over
the arc (`agro_mj.physics.wong_reece_contact`) or the uniform-pressure law (the Magic Formula's
forces bounded by the soil's strength, plus compaction resistance; this module)."""


@njit(cache=True)
def _reset_ground_memory(state, delta):
    for i in range(N_STATE):
        state[i] = 0.0
    state[ST_DELTA] = delta


@njit(cache=True)
def _shear_mobilisation(state, vsx, vsy, tread_speed, length, k_shear, dt):
    """Advance the patch's shear-displacement profile (x and y) and return the mean
    Janosi-Hanamoto factor over it (its magnitude along the rear displacement)."""
    mx, rx = shear_profile_step_k(state[ST_JM_X], state[ST_JR_X], vsx, tread_speed, length, dt)
    my, ry = shear_profile_step_k(state[ST_JM_Y], state[ST_JR_Y], vsy, tread_speed, length, dt)
    state[ST_JM_X], state[ST_JR_X], state[ST_JM_Y], state[ST_JR_Y] = mx, rx, my, ry
    # the linear profile a + b x/l along the direction of the rear displacement
    nr = math.sqrt(rx * rx + ry * ry)
    nm = math.sqrt(mx * mx + my * my)
    if nr > 0.0:
        ex, ey = rx / nr, ry / nr
    elif nm > 0.0:
        ex, ey = mx / nm, my / nm
    else:
        return 0.0
    m = mx * ex + my * ey
    r = rx * ex + ry * ey
    return abs(janosi_profile_factor_k(2.0 * m - r, 2.0 * (r - m), k_shear))


@njit(cache=True, inline="always")
def wheel_contact(P, soil, row, omega, psi_dot, h, r0, b, pressure, p_tyre, z_ground, resist, dt, state, diag,
                  model=SOIL_WONG_REECE):
    """One wheel's tyre-soil wrench (world frame) about its centre; updates ``state``.

    P: packed MF 6.1 parameters; soil: packed soil; row: the wheel's row (`agro_mj.physics.contact_state`
    ``W_*``), of which it reads the centre, the unit spin axis (wheel's left), the velocity of the
    contact centre the slips are taken at (``W_VC``) and the unit ground normal under the centre,
    world frame [m, -, m/s, -], and writes the force ``W_FORCE`` [N] and its moment about the centre
    ``W_TORQUE`` [N m]; omega: spin rate about the axis [rad/s] (forward rolling > 0); psi_dot: yaw
    rate of the wheel plane about the normal [rad/s], the turn-slip input of the tyre
    (`agro_mj.tyre.kernel.mf_forces`); h: ground height [m] under the centre; r0, b: unloaded
    radius and width [m]; pressure [Pa] (<= 0: the file's);
    p_tyre: the tyre's inflation plus carcass pressure [Pa], the most it presses on soil;
    z_ground: permanent rut depth already in the ground here [m]; resist: scale of the rolling
    resistance moment My and the compaction resistance (1 normally, 0 switches them off);
    dt [s]; model: the law on soil, one of `SOIL_MODELS` (hard ground: the Magic Formula).
    Writes the wrench and diag (N_DIAG); returns nothing. Inlined into its caller, it reads and
    writes the row in place, not through views (each view costs an atomic reference count).
    """
    for i in range(3):
        row[W_FORCE + i] = 0.0
        row[W_TORQUE + i] = 0.0
    for i in range(N_DIAG):
        diag[i] = 0.0
    nx, ny, nz = row[W_NORMAL], row[W_NORMAL + 1], row[W_NORMAL + 2]
    ax, ay, az = row[W_AXIS], row[W_AXIS + 1], row[W_AXIS + 2]
    na = nx * ax + ny * ay + nz * az
    na = min(1.0, max(-1.0, na))
    gamma = math.asin(na)
    hc = nz * (row[W_CENTRE + 2] - h)  # n.(C - G), G = (cx, cy, h) the ground point under the centre
    delta = r0 * math.sqrt(max(1.0 - na * na, 0.0)) - hc
    diag[D_GAMMA] = gamma
    # contact frame: x forward in the ground plane, y left, z = n
    fxv, fyv, fzv = ay * nz - az * ny, az * nx - ax * nz, ax * ny - ay * nx
    norm = math.sqrt(fxv * fxv + fyv * fyv + fzv * fzv)
    if norm < 1e-9:
        return
    fxv /= norm
    fyv /= norm
    fzv /= norm
    lxv, lyv, lzv = ny * fzv - nz * fyv, nz * fxv - nx * fzv, nx * fyv - ny * fxv
    vcx = row[W_VC] * fxv + row[W_VC + 1] * fyv + row[W_VC + 2] * fzv
    vcy = row[W_VC] * lxv + row[W_VC + 1] * lyv + row[W_VC + 2] * lzv
    diag[D_VX] = vcx
    if delta <= 0.0:  # wheel in the air: the slip states relax, memory of the ground is lost
        _reset_ground_memory(state, delta)
        return
    rigid = soil[S_RIGID] > 0.5
    # soil memory fades with the distance travelled over fresh ground
    s_max = state[ST_ZMAX]
    if not rigid and s_max > 0.0:
        lc = math.sqrt(max(2.0 * r0 * s_max, 1e-12))
        s_max *= math.exp(-abs(vcx) * dt / lc)
    if not rigid and model == SOIL_WONG_REECE:
        fx, fy, fz, mx, my, mz, s_max = wong_reece_wrench(P, soil, delta, vcx, vcy, omega, gamma, r0, b, pressure,
                                                          p_tyre, z_ground, s_max, resist, dt, state, np.empty(N_WR),
                                                          diag)
        # the stresses' resultant through the centre, their moments about it
        row[W_FORCE], row[W_TORQUE] = fx * fxv + fy * lxv + fz * nx, mx * fxv + my * lxv + mz * nx
        row[W_FORCE + 1], row[W_TORQUE + 1] = fx * fyv + fy * lyv + fz * ny, mx * fyv + my * lyv + mz * ny
        row[W_FORCE + 2], row[W_TORQUE + 2] = fx * fzv + fy * lzv + fz * nz, mx * fzv + my * lzv + mz * nz
        state[ST_ZMAX], state[ST_FX], state[ST_FY], state[ST_DELTA] = s_max, fx, fy, delta
        diag[D_FZ], diag[D_FX], diag[D_FY], diag[D_MZ], diag[D_MX], diag[D_MY] = fz, fx, fy, mz, mx, my
        return
    if rigid:  # no soil to shear or compact
        for i in range(ST_JM_X, ST_RC + 1):
            state[i] = 0.0
        z, flat = 0.0, 0.0
        rho = delta
        fz = mf_vertical_force(P, rho, omega, state[ST_FX], state[ST_FY], gamma, pressure)
    else:
        fz, z, flat = tyre_soil_load_k(soil, delta, r0, b, z_ground, s_max, p_tyre)
        rho = delta - z
    # tyre vertical damping on the penetration rate, never pulling the wheel down
    ddelta = (delta - state[ST_DELTA]) / dt if state[ST_DELTA] > 0.0 else 0.0
    fz_damped = fz + P[TP.I_VERTICAL_DAMPING] * ddelta * (rho / delta)
    fz_damped = max(fz_damped, 0.0)
    if fz_damped <= 0.0:
        state[ST_DELTA] = delta
        return
    # slip radius: the tyre's effective rolling radius on hard ground; on soil the undeformed
    # radius in the rigid mode, the flat's distance from the axle r0 - rho in the elastic one
    re = mf_effective_radius(P, fz_damped, omega, pressure) if rigid else r0 - rho
    vsx = vcx - omega * re
    vsy = vcy
    u, v, kappa, alpha = slip_state_step(P, state[ST_U], state[ST_V], vsx, vsy, vcx, fz_damped, gamma, pressure, dt)
    fx, fy, mz, mx, my = mf_forces(P, fz_damped, kappa, alpha, gamma, vcx, pressure, psi_dot, omega)
    my *= resist
    rc = 0.0
    rcx = 0.0
    if not rigid:
        # soil shear strength bounds the horizontal force (Mohr-Coulomb, Janosi-Hanamoto over
        # the shear profile the tread's slip displacement builds)
        x0 = r0 if delta >= r0 else math.sqrt(2.0 * r0 * delta - delta * delta)
        length = x0 + flat + 1e-6
        mobilised = _shear_mobilisation(state, -vsx, vsy, abs(omega * re), length, soil[S_K], dt)
        limit = shear_strength_k(soil, b * length, fz_damped) * mobilised
        fh = math.sqrt(fx * fx + fy * fy)
        if fh > limit and fh > 0.0:
            scale = limit / fh
            fx *= scale
            fy *= scale
            mz *= scale
        rc = resist * compaction_resistance_k(soil, z, b, z_ground, s_max)
        build = max(rc / (soil[S_KU] * b * max(z, 1e-9)), RC_BUILD_MIN)
        state[ST_RC] = compaction_mobilisation_step_k(state[ST_RC], vcx, build, dt)
        rcx = -rc * max(state[ST_RC], 0.0)  # backward the wheel rolls over its own rut: no reaction
        diag[D_THRUST] = fx
        diag[D_RESIST] = -rcx
        s_max = max(s_max, z)
        diag[D_SHEAR] = mobilised
        diag[D_LENGTH] = length
        diag[D_FLAT] = flat
    # wrench: the tyre's force at the contact point, the compaction resistance (the
    # horizontal resultant of the radial rim pressure) through the wheel centre, so it
    # brakes the wheel's travel without spinning it; moments about the centre
    Fx = fx * fxv + fy * lxv + fz_damped * nx
    Fy = fx * fyv + fy * lyv + fz_damped * ny
    Fz = fx * fzv + fy * lzv + fz_damped * nz
    row[W_FORCE], row[W_FORCE + 1], row[W_FORCE + 2] = Fx + rcx * fxv, Fy + rcx * fyv, Fz + rcx * fzv
    # lowest point of the sunk wheel: the centre moved along the in-plane down direction
    dx, dy, dz = -(nx - na * ax), -(ny - na * ay), -(nz - na * az)
    dn = math.sqrt(dx * dx + dy * dy + dz * dz)
    reach = (r0 - rho) / dn if dn > 1e-9 else 0.0
    px, py, pz = dx * reach, dy * reach, dz * reach
    row[W_TORQUE] = py * Fz - pz * Fy + mx * fxv + my * lxv + mz * nx
    row[W_TORQUE + 1] = pz * Fx - px * Fz + mx * fyv + my * lyv + mz * ny
    row[W_TORQUE + 2] = px * Fy - py * Fx + mx * fzv + my * lzv + mz * nz
    fx += rcx
    state[ST_U] = u
    state[ST_V] = v
    state[ST_ZMAX] = s_max
    state[ST_FX] = fx
    state[ST_FY] = fy
    state[ST_DELTA] = delta
    diag[D_FZ] = fz_damped
    diag[D_FX] = fx
    diag[D_FY] = fy
    diag[D_MZ] = mz
    diag[D_MX] = mx
    diag[D_MY] = my
    diag[D_KAPPA] = kappa
    diag[D_ALPHA] = alpha
    diag[D_SINKAGE] = z
    diag[D_DEFLECTION] = rho
    diag[D_RC] = rc
    diag[D_RE] = re


class StaticSinkage(NamedTuple):
    """A wheel at rest under a load: soil sinkage and tyre deflection [m], and whether they
    carry the load (False: no sinkage up to the wheel radius does; the values are those at
    penetration r0)."""

    sinkage: float
    deflection: float
    equilibrium: bool


def static_sinkage(P, soil: np.ndarray, load: float, r0: float, b: float, pressure: float = 0.0,
                   p_tyre: float = math.inf, model: float = SOIL_WONG_REECE) -> StaticSinkage:
    """The soil sinkage and tyre deflection of a wheel at rest under ``load`` [N] on flat
    ground (the vertical law of step 2 solved for the penetration that carries it, by
    bisection on [0, r0]); ``p_tyre`` [Pa] the tyre's inflation plus carcass pressure (inf: a
    rigid wheel on soil); ``model`` the law on soil (`SOIL_MODELS`: Wong–Reece's normal stresses
    at rest, `agro_mj.terrain.wong_reece.wr_static_load_k`, or the uniform law's leading arc).
    ``equilibrium`` is False when even a penetration of r0 does not carry the load (the wheel
    bogs: `agro_mj.run.events`)."""
    rigid = soil[S_RIGID] > 0.5
    law = wr_static_load_k if model == SOIL_WONG_REECE else tyre_soil_load_k

    def carried(delta: float) -> tuple[float, float]:
        if rigid:
            return float(mf_vertical_force(P, delta, 0.0, 0.0, 0.0, 0.0, pressure)), 0.0
        w, z, _ = law(soil, delta, r0, b, 0.0, 0.0, p_tyre)
        return float(w), float(z)

    w_max, z_max = carried(r0)
    if w_max < load:
        return StaticSinkage(z_max, r0 - z_max, False)
    lo, hi = 0.0, r0
    for _ in range(200):
        delta = 0.5 * (lo + hi)
        if carried(delta)[0] > load:
            hi = delta
        else:
            lo = delta
        if hi - lo < 1e-12:
            break
    delta = 0.5 * (lo + hi)
    z = carried(delta)[1]
    return StaticSinkage(z, delta - z, True)
