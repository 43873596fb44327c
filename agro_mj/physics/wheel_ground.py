"""One wheel-on-ground path for both plants: the ground under each wheel -> its tyre-soil wrench.

Per wheel and physics step: terrain height and normal under the wheel centre
(`agro_mj.terrain.heightfield.hf_height_normal`) -> the soil there (`agro_mj.terrain.soilmap.soilmap_params`)
-> the permanent rut depth there (`agro_mj.terrain.ruts.rut_depth_k`, ruts on) -> the kinematics of
the contact centre (`contact_centre_kinematics`: its velocity, the wheel plane's yaw rate) ->
`agro_mj.physics.contact.wheel_contact` -> finite check -> ground memory (bogged flag, the
wheel's rut imprinted into the ground, `agro_mj.terrain.ruts.imprint_k`).

A wheel is bogged (`agro_mj.run.events`, one rule for both plants) when the soil under it
cannot carry its static load at any sinkage up to its radius (the soil law at rest at a
penetration of r0: `agro_mj.terrain.wong_reece.wr_static_load_k`, or
`agro_mj.terrain.soil_laws.tyre_soil_load_k` with ``soil_model="uniform"``), or when it has
sunk deeper than its radius.

The kernel reads three bundles, each packed once per plant:

- the ground (`Ground`, `pack_ground`): heightfield, its grid, the soil map's table, field, grid and
  mode, the rut-depth grid (on the heightfield's grid);
- the tyres (`Tyres`, `pack_tyres`): each wheel's Magic Formula parameters (the tyre of the side it
  was measured on, mirrored on the other side: `agro_mj.tyre.mirror`), unloaded radius [m], width [m], and the
  contact options ``opt`` (``OPT_*``: resistances, ruts, MF inflation pressure, the tyre's
  inflation plus carcass pressure on soil, the wheels' static loads);
- the contact state (`ContactState`, `pack_contact`): per wheel, the tyre's and soil's memory
  (`agro_mj.physics.contact` ``ST_*``), its diagnostics (``D_*``), the soil under it and the
  memo of the bogging rule's soil capacity.

and per-wheel rows ``W_*`` (world frame): the plant writes each wheel's centre, centre
velocity, spin axis and angular velocity (body rates, steering rate, suspension kinematics;
a component along the spin axis is ignored), the kernel writes the contact force and its
moment about the centre, and the kinematics of the contact centre it used.

Slip point (``opt[OPT_SLIP_POINT]``). The Magic Formula's slips are those of the contact
centre C (Pacejka 2012, §1.2, §4.3): the point of the wheel plane on the ground below the
centre, at r = C - centre = -R_l (n - sin(gamma) a)/cos(gamma) (in the wheel plane, normal
to the spin axis a, reaching the ground normal n at depth R_l cos(gamma) = n.(centre - G)
+ z below the centre: the tyre's loaded radius R_l, to the bottom of its sinkage z, the
contact state's). C moves with the wheel plane (not with the spinning tread), so

    V_C = V_centre + omega_perp x r,   omega_perp = omega - (omega.a) a,

and the yaw rate of the wheel plane about the normal, the turn-slip input, is
psi_dot = omega_perp.n / cos^2(gamma) (exact for a plane ground). ``SLIP_CONTACT`` (the
default) takes the slips at C, ``SLIP_CENTRE`` at the wheel centre (V_C = V_centre, the
model before the slip point was added; kept for comparison). With a body rolling at rate p
the two differ by p R_l laterally: tan(alpha) changes by p R_l / V_x.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from agro_mj.physics.borrowed import borrowed
from agro_mj.physics.contact import (D_DUG, D_FZ, D_SINKAGE, N_DIAG, N_STATE, SOIL_MODELS, SOIL_WONG_REECE, ST_ZMAX,
                                     wheel_contact)
from agro_mj.physics.contact_state import (N_WHEEL_ROW, W_AXIS, W_CENTRE, W_FORCE, W_NORMAL, W_RATE,  # noqa: F401
                                           W_TORQUE, W_VC, W_VEL, W_YAW)
from agro_mj.terrain.heightfield import Heightfield, hf_height_normal
from agro_mj.terrain.ruts import RutMap, imprint_k, rut_depth_k
from agro_mj.terrain.soil import N_SOIL_PARAMS, S_RIGID
from agro_mj.terrain.soil_laws import N_CAPACITY_MEMO, tyre_soil_capacity_k
from agro_mj.terrain.soilmap import SoilMap, soilmap_params
from agro_mj.terrain.wong_reece import N_WR_MEMO, wr_capacity_k

# contact options ``opt``: resistances scale (0 switches them off), ruts on/off, MF inflation
# pressure [Pa] (0: the file's), the tyre's inflation plus carcass pressure on soil [Pa], the
# slip point (SLIP_*), the static load of each wheel fl fr rl rr [N] (the bogging rule), the law
# on soil (`agro_mj.physics.contact.SOIL_MODELS`)
OPT_RESIST, OPT_RUTS, OPT_PRESSURE, OPT_TYRE_GROUND_PRESSURE, OPT_SLIP_POINT, OPT_LOAD0 = 0, 1, 2, 3, 4, 5
OPT_SOIL_MODEL = 9
N_OPT = 10
SLIP_CENTRE, SLIP_CONTACT = 0.0, 1.0
SLIP_POINTS = {"contact": SLIP_CONTACT, "centre": SLIP_CENTRE}
"""Where the tyre's slips are taken, by name (the plants' ``slip_point`` option)."""


class Ground(NamedTuple):
    """The ground under the wheels (`pack_ground`); its arrays are the plant's own."""

    heights: np.ndarray
    """The heightfield's heights [m] (ny, nx), imprinted in place by the ruts."""
    meta: np.ndarray
    """The heightfield's grid (`agro_mj.terrain.heightfield.Heightfield.meta`)."""
    soil_table: np.ndarray
    """The soil map's soils (`agro_mj.terrain.soilmap.SoilMap.table`)."""
    soil_field: np.ndarray
    """The soil map's field of soil indices or weights (`agro_mj.terrain.soilmap.SoilMap.field`)."""
    soil_meta: np.ndarray
    """The soil map's grid (`agro_mj.terrain.soilmap.SoilMap.meta`)."""
    soil_mode: int
    """The soil map's blend (``BLEND_*`` of `agro_mj.terrain.soilmap`)."""
    ruts: np.ndarray
    """The permanent rut depth [m] on the heightfield's grid (a 2 x 2 zero grid with ruts off)."""


class Tyres(NamedTuple):
    """The wheels' tyres and the contact options (`pack_tyres`)."""

    params: np.ndarray
    """Each wheel's Magic Formula parameters (4, N)."""
    radius: float
    """Unloaded radius [m]."""
    width: float
    """Width [m]."""
    opt: np.ndarray
    """The contact options ``OPT_*``."""


class ContactState(NamedTuple):
    """Each wheel's contact memory (`pack_contact`), updated in place by the kernel."""

    state: np.ndarray
    """The tyre's and soil's memory, `agro_mj.physics.contact` ``ST_*`` (n_wheels, N_STATE)."""
    diag: np.ndarray
    """Its diagnostics ``D_*`` (n_wheels, N_DIAG)."""
    soil: np.ndarray
    """The soil under each wheel (n_wheels, N_SOIL_PARAMS)."""
    capacity_memo: np.ndarray
    """The memo of the bogging rule's soil capacity, `agro_mj.terrain.soil_laws.tyre_soil_capacity_k`
    or `agro_mj.terrain.wong_reece.wr_capacity_k`."""


@njit(cache=True, inline="always")
def borrowed_ground(ground):
    """``ground`` (`Ground`) with its arrays borrowed (`agro_mj.physics.borrowed`). Robots of a
    batch share one terrain: a kernel that borrows the ground once per call, before its steps,
    counts no references to the shared arrays in them (on two threads each count moves the
    array's reference cache line between the cores)."""
    return Ground(borrowed(ground.heights), borrowed(ground.meta), borrowed(ground.soil_table),
                  borrowed(ground.soil_field), borrowed(ground.soil_meta), ground.soil_mode, borrowed(ground.ruts))


def pack_ground(heightfield: Heightfield, soil_map: SoilMap, ruts: RutMap | None) -> Ground:
    """The ground bundle the kernel reads. Its arrays are the plant's own: ruts imprinted by
    the kernel change ``heightfield.heights`` and ``ruts.depth`` in place."""
    rut_grid = ruts.depth if ruts is not None else np.zeros((2, 2))
    return Ground(heightfield.heights, heightfield.meta, soil_map.table, soil_map.field, soil_map.meta,
                  soil_map.mode_int, rut_grid)


def pack_tyres(tyre_packed: np.ndarray, radius: float, width: float, resistances: bool, ruts: bool,
               pressure: float | None, ground_pressure: float = math.inf,
               static_loads: np.ndarray | None = None, slip_point: str = "contact",
               soil_model: str = "wong_reece") -> Tyres:
    """The tyre bundle: parameters per wheel (``tyre_packed`` (n_wheels, N), or one set (N,)
    for every wheel), unloaded radius [m], width [m], options ``opt``;
    ``ground_pressure`` [Pa]: the tyre's inflation plus carcass pressure (inf: rigid on soil,
    `agro_mj.tyre.MagicFormula.ground_pressure`); ``static_loads`` [N] per wheel (None: 0);
    ``slip_point`` one of `SLIP_POINTS`; ``soil_model`` one of
    `agro_mj.physics.contact.SOIL_MODELS`."""
    if slip_point not in SLIP_POINTS:
        raise ValueError(f"slip_point = {slip_point!r}: must be one of {', '.join(SLIP_POINTS)}")
    if soil_model not in SOIL_MODELS:
        raise ValueError(f"soil_model = {soil_model!r}: must be one of {', '.join(SOIL_MODELS)}")
    opt = np.zeros(N_OPT)
    opt[OPT_RESIST] = 1.0 if resistances else 0.0
    opt[OPT_RUTS] = 1.0 if ruts else 0.0
    opt[OPT_PRESSURE] = pressure or 0.0
    opt[OPT_TYRE_GROUND_PRESSURE] = ground_pressure
    opt[OPT_SLIP_POINT] = SLIP_POINTS[slip_point]
    opt[OPT_SOIL_MODEL] = SOIL_MODELS[soil_model]
    if static_loads is not None:
        opt[OPT_LOAD0:OPT_LOAD0 + 4] = static_loads
    per_wheel = np.ascontiguousarray(np.broadcast_to(tyre_packed, (4, np.shape(tyre_packed)[-1])), dtype=np.float64)
    return Tyres(per_wheel, float(radius), float(width), opt)


def pack_contact(n_wheels: int = 4) -> ContactState:
    """A fresh contact-state bundle (`ContactState`)."""
    return ContactState(np.zeros((n_wheels, N_STATE)), np.zeros((n_wheels, N_DIAG)),
                        np.zeros((n_wheels, N_SOIL_PARAMS)), np.zeros((n_wheels, max(N_CAPACITY_MEMO, N_WR_MEMO))))


@njit(cache=True, inline="always")
def contact_centre_kinematics(row, h, r0, sinkage, at_contact):
    """Velocity of the slip point (into ``row[W_VC]``) and the wheel plane's yaw rate about
    the normal (into ``row[W_YAW]``, returned) from the row's centre, velocity, axis, angular
    velocity and normal, the ground height h [m] under the centre, the unloaded radius r0
    and the sinkage [m] (module docstring)."""
    ax, ay, az = row[W_AXIS], row[W_AXIS + 1], row[W_AXIS + 2]
    nx, ny, nz = row[W_NORMAL], row[W_NORMAL + 1], row[W_NORMAL + 2]
    wx, wy, wz = row[W_RATE], row[W_RATE + 1], row[W_RATE + 2]
    sg = min(1.0, max(-1.0, nx * ax + ny * ay + nz * az))
    cg2 = max(1.0 - sg * sg, 1e-12)
    wa = wx * ax + wy * ay + wz * az
    wx, wy, wz = wx - wa * ax, wy - wa * ay, wz - wa * az
    yaw = (wx * nx + wy * ny + wz * nz) / cg2
    row[W_YAW] = yaw
    vx, vy, vz = row[W_VEL], row[W_VEL + 1], row[W_VEL + 2]
    if at_contact:
        # depth of C below the centre along n: to the ground, plus the sinkage, at most r0 cos(gamma)
        depth = min(max(nz * (row[W_CENTRE + 2] - h) + sinkage, 0.0), r0 * math.sqrt(cg2))
        s = -depth / cg2
        rx, ry, rz = s * (nx - sg * ax), s * (ny - sg * ay), s * (nz - sg * az)
        vx += wy * rz - wz * ry
        vy += wz * rx - wx * rz
        vz += wx * ry - wy * rx
    row[W_VC], row[W_VC + 1], row[W_VC + 2] = vx, vy, vz
    return yaw


@njit(cache=True)
def wheels_on_ground(ground, tyres, contact, rows, spin, dt, commit):
    """Every wheel's tyre-soil wrench on the ground, into ``rows`` (``W_FORCE``, ``W_TORQUE``);
    ``spin``: each wheel's absolute spin rate about its axis [rad/s]; ``dt`` [s] advances the
    contact state. With ``commit`` (a step the plant keeps) the ground remembers: bogged wheels
    are flagged (the soil cannot carry the wheel's static load, scaled by the ground normal, at
    any sinkage up to r0, or the wheel sank deeper than r0), and, ruts on, imprint their
    plastic sinkage.

    Returns (bad, bogged): the index of the first wheel whose wrench is not finite (-1: none;
    the wheels after it are not evaluated) and the bit mask of the bogged wheels."""
    # the caller keeps every array alive: borrowed, its views count no references (agro_mj.physics.borrowed)
    H, hmeta, rut_grid = borrowed(ground.heights), borrowed(ground.meta), borrowed(ground.ruts)
    soil_table, soil_field = borrowed(ground.soil_table), borrowed(ground.soil_field)
    soil_meta = borrowed(ground.soil_meta)
    P, r0, b, opt = borrowed(tyres.params), tyres.radius, tyres.width, borrowed(tyres.opt)
    cstate, diag = borrowed(contact.state), borrowed(contact.diag)
    soil_buf, capacity_memo = borrowed(contact.soil), borrowed(contact.capacity_memo)
    rows, spin = borrowed(rows), borrowed(spin)
    bogged = 0
    for k in range(rows.shape[0]):
        # each wheel's views made once, its row read in place (a view costs an atomic reference count)
        row, soil, state, wheel_diag = rows[k], soil_buf[k], cstate[k], diag[k]
        x, y = row[W_CENTRE], row[W_CENTRE + 1]
        h, row[W_NORMAL], row[W_NORMAL + 1], row[W_NORMAL + 2] = hf_height_normal(H, hmeta, x, y)
        soilmap_params(soil_table, soil_field, soil_meta, ground.soil_mode, x, y, soil)
        zg = rut_depth_k(rut_grid, hmeta, x, y) if opt[OPT_RUTS] > 0.0 else 0.0
        yaw = contact_centre_kinematics(row, h, r0, wheel_diag[D_SINKAGE], opt[OPT_SLIP_POINT] == SLIP_CONTACT)
        wheel_contact(P[k], soil, row, spin[k], yaw, h, r0, b, opt[OPT_PRESSURE], opt[OPT_TYRE_GROUND_PRESSURE], zg,
                      opt[OPT_RESIST], dt, state, wheel_diag, opt[OPT_SOIL_MODEL])
        for i in range(3):
            if not (math.isfinite(row[W_FORCE + i]) and math.isfinite(row[W_TORQUE + i])):
                return k, bogged
        if commit:
            z = wheel_diag[D_SINKAGE]
            if z > r0:
                bogged |= 1 << k
            elif soil[S_RIGID] < 0.5 and wheel_diag[D_FZ] > 0.0:
                if opt[OPT_SOIL_MODEL] == SOIL_WONG_REECE:
                    capacity = wr_capacity_k(soil, r0, b, zg, state[ST_ZMAX],
                                             opt[OPT_TYRE_GROUND_PRESSURE], capacity_memo[k])
                else:
                    capacity = tyre_soil_capacity_k(soil, r0, b, zg, state[ST_ZMAX],
                                                    opt[OPT_TYRE_GROUND_PRESSURE], capacity_memo[k])
                if capacity < opt[OPT_LOAD0 + k] * row[W_NORMAL + 2]:
                    bogged |= 1 << k
            z -= wheel_diag[D_DUG]  # the compacted part: the soil dug out stays the contact's (Wong-Reece)
            if opt[OPT_RUTS] > 0.0 and z > 0.0:
                # the patch: the wheel's width by its leading-arc length, along its heading
                heading = math.atan2(-row[W_AXIS], row[W_AXIS + 1])
                imprint_k(H, rut_grid, hmeta, soil, x, y, heading, z, b, math.sqrt(2.0 * r0 * z))
    return -1, bogged
