"""The robot at rest on its springs and tyres: the quasi-static equilibrium on any ground
planes, and the static tip-over angles with that roll compliance.

`equilibrium` solves, for a robot standing with its chassis origin above (x, y) at heading
yaw, for the chassis height, roll and pitch, the four suspension travels and the ground's
tangential traction: the whole robot's force and moment balance (the moment about its centre
of mass in the ground plane's two directions; the yaw balance is left to the tyres), and each
corner's slide (unsprung weight, tyre force, spring preload, bump stops, and the virtual work
of Eq. 23's camber law, `agro_mj.vehicle.camber`, as both plants have it). Each wheel stands on
its own plane (a point and a unit normal) and carries the load ``load(k, penetration,
gamma)`` of the plant's vertical law at the penetration of the contact kernel,
r0 cos(gamma) - n.(C - Q); it acts at the kernel's contact point. The ground's tangential
forces are shared in proportion to the wheels' loads (one traction ratio for all). Unsprung
masses sit at the wheel centres.

`tip_over` finds, on a plane tilted about the body's x axis (roll) or y axis (pitch), the
inclination at which the uphill wheels' load falls to zero: with the springs and tyres
giving (the body rolls towards the valley and its centre of mass moves with it) this comes
before the rigid robot's atan(half track / centre-of-mass height), `Vehicle.rigid_tip_over_angles`.
Beyond it there is no equilibrium on four wheels (nor on two: the centre of mass is then
past the downhill contact line). The tyres' vertical law is the .tir's MF 6.1 one on rigid
ground, continued linearly below zero load only to locate the root.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from agro_mj.exact_keys import frozen

from agro_mj import constants as C

_W_TOL = 1e-10
"""Residual (in units of the robot's weight) below which the equilibrium counts as solved."""


@dataclass(frozen=True)
class StaticPose:
    """A solved (or best) static pose: chassis origin height z [m], roll, pitch, yaw [rad]
    (ZYX, world frame), suspension travels (bump > 0), penetrations, tyre deflections and
    normal loads per wheel ``fl fr rl rr`` [m, m, N], the ground's tangential traction ratio,
    and whether the balance was solved (``residual`` below 1e-10 of the weight)."""

    x: float
    y: float
    z: float
    roll: float
    pitch: float
    yaw: float
    travel: np.ndarray
    penetration: np.ndarray
    deflection: np.ndarray
    load: np.ndarray
    traction: np.ndarray
    residual: float

    @property
    def solved(self) -> bool:
        return self.residual < _W_TOL


@dataclass(frozen=True)
class TipOver:
    """The static tip-over of a robot [rad]: the ground inclination it tips over at in roll
    (about its x axis, the smaller of left and right side up) and in pitch (front or rear up)
    with its springs and tyres giving, the chassis' world roll and pitch there (the attitude
    `agro_mj.run.events.rolled_over` compares a run with), and the rigid robot's angles."""

    slope_roll: float
    slope_pitch: float
    body_roll: float
    body_pitch: float
    rigid_roll: float
    rigid_pitch: float


def rotation(roll, pitch, yaw) -> np.ndarray:
    """Body-to-world rotations of ZYX Tait-Bryan angles [rad] (yaw about z, then pitch about
    y, then roll about x): (3, 3) for scalars, (n, 3, 3) for arrays of n."""
    cr, sr, cp, sp, cy, sy = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    return np.stack([
        np.stack([cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr], -1),
        np.stack([sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr], -1),
        np.stack([-sp, cp * sr, cp * cr], -1),
    ], -2)


def _geometry(vehicle, u, x, y, yaw):
    """Chassis origin, rotation, wheel centres, spin axes, headings, body z for unknowns u."""
    z, roll, pitch = u[0], u[1], u[2]
    s = u[3:7]
    R = rotation(roll, pitch, yaw)
    origin = np.array([x, y, z])
    law = vehicle.suspension.inclination_law
    gamma = law[:, 0] + law[:, 1] * s
    centres = origin + (vehicle.corner_positions + np.outer(s, [0.0, 0.0, 1.0])) @ R.T
    axes = np.column_stack([np.zeros(4), np.cos(gamma), np.sin(gamma)]) @ R.T
    return origin, R, centres, axes, law


def _spring_force(vehicle, s):
    """The slide's force on the wheel along the body z axis [N]: preloaded spring, bump stops."""
    susp = vehicle.suspension
    f = -susp.stiffness * (s - susp.springref)
    f -= susp.bump_stop_stiffness * (np.maximum(s - susp.travel_max, 0.0) + np.minimum(s - susp.travel_min, 0.0))
    return f


def _residual(u, vehicle, points, normals, load, x, y, yaw, basis, details=False):
    g = np.array([0.0, 0.0, -C.GRAVITY])
    weight = vehicle.mass * C.GRAVITY
    origin, R, centres, axes, law = _geometry(vehicle, u, x, y, yaw)
    r0 = vehicle.wheel_radius
    na = np.einsum("ij,ij->i", normals, axes).clip(-1.0, 1.0)
    penetration = r0 * np.sqrt(1.0 - na * na) - np.einsum("ij,ij->i", normals, centres - points)
    normal_load, deflection = np.empty(4), np.empty(4)
    gamma = np.arcsin(na)
    for k in range(4):
        normal_load[k], deflection[k] = load(k, penetration[k], gamma[k])
    down = -(normals - na[:, None] * axes)
    down /= np.linalg.norm(down, axis=1)[:, None]
    contact = centres + (r0 - deflection)[:, None] * down
    tau = u[7] * basis[0] + u[8] * basis[1]
    tangential = tau[None, :] - np.einsum("ij,j->i", normals, tau)[:, None] * normals
    force = normal_load[:, None] * (normals + tangential)
    m_u = vehicle.unsprung_mass
    com = (vehicle.sprung_mass * (origin + R @ vehicle.chassis_com) + m_u @ centres) / vehicle.mass
    total = force.sum(axis=0) + vehicle.mass * g
    moment = np.cross(contact - com, force).sum(axis=0)
    ez, hx = R[:, 2], R[:, 0]
    arm_moment = np.cross(contact - centres, force)
    slide = force @ ez + m_u * (g @ ez) + _spring_force(vehicle, u[3:7]) + law[:, 1] * (arm_moment @ hx)
    span = max(vehicle.wheelbase, vehicle.track_front)
    res = np.concatenate([total / weight, [moment @ R[:, 0] / (weight * span), moment @ R[:, 1] / (weight * span)],
                          slide / weight])
    if details:
        return res, penetration, deflection, normal_load
    return res


def equilibrium(vehicle, points, normals, load, x=0.0, y=0.0, yaw=0.0, guess=None) -> StaticPose:
    """The robot at rest with its chassis origin above (x, y), heading ``yaw`` [rad], each wheel
    ``fl fr rl rr`` on its ground plane (``points`` (4, 3) [m], unit ``normals`` (4, 3)),
    ``load(k, penetration, gamma) -> (normal load [N], tyre deflection [m])`` the plant's
    vertical law at wheel k and inclination gamma [rad] (module docstring). ``guess``: a
    `StaticPose` to start from (continuation)."""
    from scipy.optimize import least_squares

    points, normals = np.asarray(points, float), np.asarray(normals, float)
    mean = normals.mean(axis=0)
    mean /= np.linalg.norm(mean)
    t1 = np.cross([0.0, 1.0, 0.0], mean) if abs(mean[1]) < 0.9 else np.cross([1.0, 0.0, 0.0], mean)
    t1 /= np.linalg.norm(t1)
    basis = (t1, np.cross(mean, t1))
    if guess is None:
        u0 = _plane_guess(vehicle, points, normals, x, y, yaw)
    else:
        u0 = np.concatenate([[guess.z, guess.roll, guess.pitch], guess.travel, guess.traction])
    scale = np.array([0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.1, 0.1])
    sol = least_squares(_residual, u0, args=(vehicle, points, normals, load, x, y, yaw, basis), x_scale=scale,
                        method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=4000)
    res, penetration, deflection, normal_load = _residual(sol.x, vehicle, points, normals, load, x, y, yaw, basis,
                                                          details=True)
    u = sol.x
    return StaticPose(float(x), float(y), float(u[0]), float(u[1]), float(u[2]), float(yaw), u[3:7].copy(),
                      penetration, deflection, normal_load, u[7:9].copy(), float(np.max(np.abs(res))))


def standing(vehicle, points, normals, load, x=0.0, y=0.0, yaw=0.0, steps: int = 10) -> StaticPose:
    """`equilibrium` on four wheels: solved directly, or, where that lands on another branch (a
    wheel unloaded: the balance on two wheels of a robot tipping over), followed from level
    ground, the planes' heights and slopes scaled up from 0 in ``steps`` (each solve started
    from the last). The last pose found, not `StaticPose.solved`, where there is none."""
    points, normals = np.asarray(points, float), np.asarray(normals, float)
    pose = equilibrium(vehicle, points, normals, load, x, y, yaw)
    if pose.solved and np.all(pose.load > 0.0):
        return pose
    mean = points[:, 2].mean()
    slope = -normals[:, :2] / normals[:, 2:3]  # dz/dx, dz/dy of each plane
    for f in np.linspace(0.0, 1.0, steps + 1):
        scaled = points.copy()
        scaled[:, 2] = mean + f * (points[:, 2] - mean)
        n = np.column_stack([-f * slope, np.ones(4)])
        pose = equilibrium(vehicle, scaled, n / np.linalg.norm(n, axis=1)[:, None], load, x, y, yaw,
                           guess=pose if f > 0.0 else None)
        if not (pose.solved and np.all(pose.load > 0.0)):
            break
    return pose


def _plane_guess(vehicle, points, normals, x, y, yaw) -> np.ndarray:
    """A start for the solve: the chassis parallel to the mean ground plane at its design
    height above it, springs at their static travel."""
    mean = normals.mean(axis=0)
    mean /= np.linalg.norm(mean)
    c, s = math.cos(yaw), math.sin(yaw)
    heading = np.array([c, s, 0.0])
    side = np.array([-s, c, 0.0])
    pitch = math.asin(float(np.clip(mean @ heading, -1.0, 1.0)))  # R z = (sin pitch, -sin roll cos pitch, ...)
    roll = -math.asin(float(np.clip(mean @ side, -1.0, 1.0)))
    centre = points.mean(axis=0)
    height = centre[2] + (vehicle.chassis_z0 - mean[0] * (x - centre[0]) - mean[1] * (y - centre[1])
                          ) / max(mean[2], 1e-6)
    share = vehicle.static_wheel_loads - C.GRAVITY * vehicle.unsprung_mass
    travel = (share - vehicle.suspension.preload) / vehicle.suspension.stiffness
    return np.concatenate([[height, roll, pitch], travel, [0.0, 0.0]])


def _tyre_law(vehicle):
    """The tyre's MF 6.1 vertical law at rest on rigid ground, linear below zero load
    (`tip_over` locates a zero load with it)."""
    from agro_mj.tyre import MagicFormula
    from agro_mj.tyre.kernel import mf_vertical_force

    tyre = MagicFormula.shared(vehicle.tyre_path)
    P, stiffness = tyre.packed, tyre.vertical_stiffness

    def load(k, delta, gamma):
        if delta <= 0.0:
            return stiffness * delta, delta
        return mf_vertical_force(P, delta, 0.0, 0.0, 0.0, gamma, 0.0), delta

    return load


def _tilted(vehicle, axis: str, angle: float, law, guess=None) -> StaticPose:
    """Equilibrium on the plane through the origin tilted by ``angle`` [rad] about the body's
    x (``axis`` "roll": left side up for angle > 0) or y axis ("pitch": front up for angle > 0)."""
    if axis == "roll":
        n = np.array([0.0, -math.sin(angle), math.cos(angle)])
    else:
        n = np.array([-math.sin(angle), 0.0, math.cos(angle)])
    return equilibrium(vehicle, np.zeros((4, 3)), np.tile(n, (4, 1)), law, guess=guess)


def _tip(vehicle, axis: str, sign: float, law, rigid: float) -> tuple[float, StaticPose]:
    """(inclination, pose) where the uphill wheels' load vanishes, tilting by ``sign``: followed
    from level ground in steps of a tenth of the rigid robot's angle (each solve started from
    the last), then bracketed (the continued law's equilibria beyond the root leave this branch
    within a few degrees)."""
    from scipy.optimize import brentq

    uphill = {("roll", 1.0): [0, 2], ("roll", -1.0): [1, 3], ("pitch", 1.0): [0, 1], ("pitch", -1.0): [2, 3]}[
        (axis, sign)]
    poses = {}

    def uphill_load(angle):
        near = min(poses, key=lambda a: abs(a - angle)) if poses else None
        pose = _tilted(vehicle, axis, sign * angle, law, poses.get(near))
        poses[angle] = pose
        return float(pose.load[uphill].min())

    step = 0.1 * rigid
    lo = 0.0
    uphill_load(lo)
    while uphill_load(lo + step) > 0.0:
        lo += step
        if lo > 0.5 * math.pi:
            raise ValueError(f"{vehicle.name}: no static tip-over in {axis} below 90 deg")
    root = brentq(uphill_load, lo, lo + step, xtol=1e-8)
    return root, poses[root] if root in poses else _tilted(vehicle, axis, sign * root, law)


def tip_over(vehicle) -> TipOver:
    """The vehicle's static tip-over angles with its springs' and tyres' compliance
    (module docstring), and its rigid ones (`Vehicle.rigid_tip_over_angles`). Found once per
    process for robots equal in everything it reads (`statics_key`): the candidates of a
    ``fit vehicle``, each a new robot with other tyre coefficients, share it."""
    try:
        key = statics_key(vehicle)
    except TypeError:  # a field that cannot be keyed exactly: solved afresh
        return _tip_over(vehicle)
    found = _TIP_OVERS.pop(key, None)
    if found is None:
        found = _tip_over(vehicle)
    _TIP_OVERS[key] = found  # the most recent last
    while len(_TIP_OVERS) > _TIP_OVERS_KEPT:
        _TIP_OVERS.pop(next(iter(_TIP_OVERS)))
    return found


_TIP_OVERS: dict = {}
_TIP_OVERS_KEPT = 32


def statics_key(vehicle) -> tuple:
    """Everything the statics read of ``vehicle``, exactly (floats by their bits): every field
    but its name, its file paths and its inertias (a static balance has none: a ``fit vehicle``
    of Izz changes only them), and of its tyre file the vertical law's parameters
    (`agro_mj.tyre.kernel.vertical.VERTICAL_FORCE_INPUTS`) and the vertical stiffness
    (`agro_mj.exact_keys.frozen`; `TypeError` for a field that cannot be keyed)."""
    import dataclasses

    from agro_mj.tyre import MagicFormula
    from agro_mj.tyre import params as tp
    from agro_mj.tyre.kernel.vertical import VERTICAL_FORCE_INPUTS

    skip = {"name", "mjcf_path", "scene_path", "toml_path", "tyre_path", "inertia", "chassis_inertia",
            "wheel_spin_inertia"}
    fields = tuple((f.name, frozen(getattr(vehicle, f.name))) for f in dataclasses.fields(vehicle)
                   if f.name not in skip)
    tyre = MagicFormula.shared(vehicle.tyre_path)
    law = tyre.packed[[getattr(tp, "I_" + n) for n in VERTICAL_FORCE_INPUTS]]
    return fields, frozen(law), frozen(float(tyre.vertical_stiffness))


def _tip_over(vehicle) -> TipOver:
    law = _tyre_law(vehicle)
    rigid_roll, rigid_pitch = vehicle.rigid_tip_over_angles
    found = {}
    for axis, rigid in (("roll", rigid_roll), ("pitch", rigid_pitch)):
        found[axis] = min((_tip(vehicle, axis, sign, law, rigid) for sign in (1.0, -1.0)), key=lambda t: t[0])
    (slope_roll, roll_pose), (slope_pitch, pitch_pose) = found["roll"], found["pitch"]
    return TipOver(slope_roll, slope_pitch, abs(roll_pose.roll), abs(pitch_pose.pitch), rigid_roll, rigid_pitch)
