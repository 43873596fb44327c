"""The analytic plant as a continuous-time system dx/dt = f(x, u), y = g(x, u).

Assembled from the analytic plant's own compiled kernels (wheel kinematics, the one contact
path, aerodynamics, chassis controllers, equations of motion: `agro_mj.plants.analytic`,
`agro_mj.physics`, imported from the modules that own them), in coordinates fit for a linear
model:

- path frame (``s, e_y, e_yaw``): along-track position relative to the trim motion, lateral
  offset of the sprung centre of mass from the trim path (left > 0) and heading relative to
  the trim heading on that path (Frenet frame of a straight line or of the trim circle of
  curvature ``kappa``);
- sprung body: height z, roll and pitch (ZYX), body-frame velocity of its centre of mass and
  body rates; suspension travels and rates; wheel spin rates (relative to the knuckle);
- tyre transient-slip deflections u, v per wheel (MF 6.1 relaxation, `slip_state_step`), the
  soil's shear-displacement profile under each patch (mean and rear, x and y:
  `agro_mj.terrain.soil_laws.shear_profile_step_k`) and the mobilised fraction of its compaction
  resistance, the vehicle speed loop's integral and the actuated steering angle delta_s.

The plant's discrete memories become rates: the tyre states and the tyre's penetration-rate
damping are taken over a vanishing step ``tau`` (the states' rates are (u(tau) - u) / tau, the
penetration rate the difference to the pose a time tau earlier along the velocities). The soil
is linearised on its loading branch (a rolling wheel meets fresh ground), the steering rate
limit and the motors' torque limits are not binding for small inputs, and the brakes are off.
Inputs: the chassis commands, steering delta_s [rad] and speed [m/s], as ``plant.advance``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from agro_mj.constants import WHEELS
from agro_mj.physics import contact as K
from agro_mj.physics.drivetrain import (CP_BF, CP_DMAX, CP_L, CP_LAG, CS_DELTA, CS_INT0, MODE_DRIVE, N_CS, ackermann,
                                        ackermann_rates, speed_targets, wheel_torques)
from agro_mj.physics.rotations import quat_rate, quat_to_mat, quat_to_rpy
from agro_mj.physics.wheel_ground import ContactState
from agro_mj.plants import layout as AL
from agro_mj.plants.analytic.dynamics import accelerations
from agro_mj.plants.analytic.loads import body_loads
from agro_mj.plants.analytic.rigid_body import N_SCRATCH
from agro_mj.plants.analytic.wheels import wheel_kinematics, wheel_wrenches
from agro_mj.terrain.soil_laws import N_CAPACITY_MEMO

_W = WHEELS
STATES = (
    ("s", "m"), ("e_y", "m"), ("e_yaw", "rad"), ("z", "m"), ("roll", "rad"), ("pitch", "rad"),
    ("vx", "m/s"), ("vy", "m/s"), ("vz", "m/s"), ("wx", "rad/s"), ("wy", "rad/s"), ("wz", "rad/s"),
    *((f"susp_{w}", "m") for w in _W), *((f"susp_rate_{w}", "m/s") for w in _W),
    *((f"omega_{w}", "rad/s") for w in _W), *((f"slip_u_{w}", "m") for w in _W),
    *((f"slip_v_{w}", "m") for w in _W), *((f"shear_mean_x_{w}", "m") for w in _W),
    *((f"shear_mean_y_{w}", "m") for w in _W), *((f"shear_rear_x_{w}", "m") for w in _W),
    *((f"shear_rear_y_{w}", "m") for w in _W), *((f"compaction_{w}", "-") for w in _W), ("speed_int", "m"),
    ("steer", "rad"),
)
"""Linear-model states (name, unit): `L_*` are their indices."""
(L_S, L_EY, L_EYAW, L_Z, L_ROLL, L_PITCH, L_VX, L_VY, L_VZ, L_WX, L_WY, L_WZ) = range(12)
L_SUSP, L_SUSPD, L_OMEGA, L_U, L_V, L_JMX, L_JMY, L_JRX, L_JRY, L_RC = 12, 16, 20, 24, 28, 32, 36, 40, 44, 48
L_INT, L_STEER = 52, 53
_SOIL_STATES = ((L_JMX, K.ST_JM_X), (L_JMY, K.ST_JM_Y), (L_JRX, K.ST_JR_X), (L_JRY, K.ST_JR_Y), (L_RC, K.ST_RC))
N_LX = len(STATES)
L_DYNAMIC = L_Z  # states from here on are the vehicle's own (the path frame states drive nothing)

INPUTS = (("steer_cmd", "rad"), ("speed_cmd", "m/s"))
U_STEER, U_SPEED = 0, 1
N_LU = len(INPUTS)

OUTPUTS = (("e_y", "m"), ("e_yaw", "rad"), ("vx", "m/s"), ("vy", "m/s"), ("vz", "m/s"), ("wx", "rad/s"),
           ("wy", "rad/s"), ("wz", "rad/s"), ("roll", "rad"), ("pitch", "rad"), ("ax", "m/s^2"),
           ("ay", "m/s^2"), ("az", "m/s^2"), ("steer", "rad"))
"""Outputs (name, unit): ax, ay, az as the plants' columns (body-frame kinematic acceleration
of the sprung centre of mass, without gravity); steer the actuated delta_s."""
N_LY = len(OUTPUTS)

# trim constants the right-hand side reads: path curvature [1/m], trim sideslip of the
# centre of mass [rad], trim horizontal speed [m/s], then per wheel the last tyre forces Fx,
# Fy [N] (the MF vertical force's horizontal-force terms)
T_KAPPA, T_BETA, T_SPEED, T_FX0, T_FY0 = 0, 1, 2, 3, 7
N_TRIM = 11
TAU = 1e-7  # vanishing step of the discrete memories [s]


@njit(cache=True)
def _quat_rp(roll, pitch, q):
    """(w, x, y, z) of ZYX roll, pitch and zero yaw."""
    cr, sr = math.cos(0.5 * roll), math.sin(0.5 * roll)
    cp, sp = math.cos(0.5 * pitch), math.sin(0.5 * pitch)
    q[0], q[1], q[2], q[3] = cr * cp, sr * cp, cr * sp, -sr * sp


@njit(cache=True)
def _plant_state(x, X, R):
    """The analytic plant's state X (at the origin, zero yaw) and rotation of linear state x."""
    for i in range(AL.N_X):
        X[i] = 0.0
    _quat_rp(x[L_ROLL], x[L_PITCH], X[AL.X_Q:AL.X_Q + 4])
    quat_to_mat(X[AL.X_Q:AL.X_Q + 4], R)
    X[AL.X_P + 2] = x[L_Z]
    vx, vy, vz = x[L_VX], x[L_VY], x[L_VZ]
    for i in range(3):
        X[AL.X_V + i] = R[3 * i] * vx + R[3 * i + 1] * vy + R[3 * i + 2] * vz
        X[AL.X_W + i] = x[L_WX + i]
    for k in range(4):
        X[AL.X_S + k] = x[L_SUSP + k]
        X[AL.X_SD + k] = x[L_SUSPD + k]
        X[AL.X_OM + k] = x[L_OMEGA + k]


@njit(cache=True)
def _contact(cstate, x, trim, delta_back, fx, fy):
    """The contact state the right-hand side starts each evaluation from."""
    for k in range(4):
        cstate[k, K.ST_U] = x[L_U + k]
        cstate[k, K.ST_V] = x[L_V + k]
        cstate[k, K.ST_ZMAX] = 0.0  # loading branch: fresh ground
        for lx, st in _SOIL_STATES:
            cstate[k, st] = x[lx + k]
        cstate[k, K.ST_FX] = fx[k]
        cstate[k, K.ST_FY] = fy[k]
        cstate[k, K.ST_DELTA] = delta_back[k]


@njit(cache=True)
def evaluate(x, u, trim, AP, cp, ground, tyres, environment, dx, y):
    """dx/dt = f(x, u) into ``dx`` (`N_LX`) and the outputs g(x, u) into ``y`` (`N_LY`).

    ``trim``: the `N_TRIM` constants above; ``AP``, ``cp``, ``ground``, ``tyres``,
    ``environment``: the analytic plant's (`agro_mj.control.plant_access.rhs_arguments`). Returns
    False when the mass matrix is singular."""
    X = np.zeros(AL.N_X)
    Xb = np.zeros(AL.N_X)
    R = np.empty(9)
    Rb = np.empty(9)
    work = np.zeros((4, AL.N_WORK))
    spin = np.zeros(4)
    Mm = np.zeros((10, 10))
    acc = np.zeros(10)
    omd = np.zeros(4)
    aero_w = np.zeros(6)
    tau = np.zeros(4)
    motor = np.zeros(4)
    brakes = np.zeros(4)
    cstate = np.zeros((4, K.N_STATE))
    diag = np.zeros((4, K.N_DIAG))
    soil_buf = np.zeros((4, ground.soil_table.shape[1]))
    contact = ContactState(cstate, diag, soil_buf, np.zeros((4, N_CAPACITY_MEMO)))
    scr = np.empty(N_SCRATCH)
    qd = np.empty(4)
    cs = np.zeros(N_CS)  # drive mode: the brake anchors are not read
    _plant_state(x, X, R)
    delta_s = x[L_STEER]
    target = min(max(u[U_STEER], -cp[CP_DMAX]), cp[CP_DMAX])
    delta_rate = (target - delta_s) / cp[CP_LAG]
    dfl, dfr, ddfl, ddfr = ackermann_rates(delta_s, delta_rate, cp[CP_L], cp[CP_BF])
    # penetration a time TAU earlier (positions moved back along the velocities)
    for i in range(AL.N_X):
        Xb[i] = X[i]
    quat_rate(X[AL.X_Q:AL.X_Q + 4], X[AL.X_W:AL.X_W + 3], qd)
    for i in range(3):
        Xb[AL.X_P + i] -= TAU * X[AL.X_V + i]
    for i in range(4):
        Xb[AL.X_Q + i] -= TAU * qd[i]
        Xb[AL.X_S + i] -= TAU * X[AL.X_SD + i]
    quat_to_mat(Xb[AL.X_Q:AL.X_Q + 4], Rb)
    bfl, bfr = ackermann(delta_s - TAU * delta_rate, cp[CP_L], cp[CP_BF])
    wheel_kinematics(AP, Xb, Rb, bfl, bfr, ddfl, ddfr, work, spin)
    delta_back = np.zeros(4)
    fx = trim[T_FX0:T_FX0 + 4].copy()
    fy = trim[T_FY0:T_FY0 + 4].copy()
    _contact(cstate, x, trim, delta_back, fx, fy)
    wheel_wrenches(Rb, ground, tyres, contact, work, spin, TAU, False, False)
    for k in range(4):
        delta_back[k] = diag[k, K.D_DEFLECTION] + diag[k, K.D_SINKAGE] if diag[k, K.D_FZ] > 0.0 else 0.0
    # the contact over TAU, twice: the second with the first's horizontal forces in Eq. 20
    wheel_kinematics(AP, X, R, dfl, dfr, ddfl, ddfr, work, spin)
    for _ in range(2):
        _contact(cstate, x, trim, delta_back, fx, fy)
        wheel_wrenches(R, ground, tyres, contact, work, spin, TAU, False, True)
        for k in range(4):
            fx[k] = cstate[k, K.ST_FX]
            fy[k] = cstate[k, K.ST_FY]
    body_loads(AP, X, R, ground, environment, aero_w)
    # the vehicle speed loop: one unit step of its integrator gives the integrator's rate
    cs[CS_DELTA] = delta_s
    cs[CS_INT0] = x[L_INT]
    speed_targets(cp, cs, u[U_SPEED])
    wheel_torques(cp, cs, X[AL.X_OM:AL.X_OM + 4], np.zeros(4), MODE_DRIVE, 1.0, motor, brakes)
    for k in range(4):
        tau[k] = motor[k] + brakes[k]
    if not accelerations(AP, X, R, work, aero_w, tau, dfl, dfr, ddfl, ddfr, Mm, acc, omd, scr):
        return False
    w0, w1, w2 = x[L_WX], x[L_WY], x[L_WZ]
    v0, v1, v2 = x[L_VX], x[L_VY], x[L_VZ]
    roll, pitch = x[L_ROLL], x[L_PITCH]
    dx[L_VX] = acc[0] - (w1 * v2 - w2 * v1)
    dx[L_VY] = acc[1] - (w2 * v0 - w0 * v2)
    dx[L_VZ] = acc[2] - (w0 * v1 - w1 * v0)
    for i in range(3):
        dx[L_WX + i] = acc[3 + i]
    sr, cr = math.sin(roll), math.cos(roll)
    dx[L_ROLL] = w0 + (w1 * sr + w2 * cr) * math.tan(pitch)
    dx[L_PITCH] = w1 * cr - w2 * sr
    yaw_rate = (w1 * sr + w2 * cr) / math.cos(pitch)
    dx[L_Z] = X[AL.X_V + 2]
    # path frame: the horizontal velocity turned by the heading relative to the path tangent
    th = x[L_EYAW] - trim[T_BETA]
    c, s = math.cos(th), math.sin(th)
    vt = c * X[AL.X_V] - s * X[AL.X_V + 1]
    vn = s * X[AL.X_V] + c * X[AL.X_V + 1]
    progress = vt / (1.0 - trim[T_KAPPA] * x[L_EY])
    dx[L_S] = progress - trim[T_SPEED]
    dx[L_EY] = vn
    dx[L_EYAW] = yaw_rate - trim[T_KAPPA] * progress
    for k in range(4):
        dx[L_SUSP + k] = x[L_SUSPD + k]
        dx[L_SUSPD + k] = acc[6 + k]
        dx[L_OMEGA + k] = omd[k]
        dx[L_U + k] = (cstate[k, K.ST_U] - x[L_U + k]) / TAU
        dx[L_V + k] = (cstate[k, K.ST_V] - x[L_V + k]) / TAU
        for lx, st in _SOIL_STATES:
            dx[lx + k] = (cstate[k, st] - x[lx + k]) / TAU
    dx[L_INT] = cs[CS_INT0] - x[L_INT]
    dx[L_STEER] = delta_rate
    y[0], y[1] = x[L_EY], x[L_EYAW]
    for i in range(3):
        y[2 + i] = x[L_VX + i]
        y[5 + i] = x[L_WX + i]
        y[10 + i] = acc[i]
    y[8], y[9] = roll, pitch
    y[13] = delta_s
    return True


def linear_state_of(X: np.ndarray, cs: np.ndarray, cstate: np.ndarray) -> np.ndarray:
    """The linear-model state of an analytic plant's (X, chassis state, contact state), path
    frame states zero (the plant's position and heading define the trim path)."""
    x = np.zeros(N_LX)
    q = X[AL.X_Q:AL.X_Q + 4]
    roll, pitch, _ = quat_to_rpy(q[0], q[1], q[2], q[3])
    R = np.empty(9)
    quat_to_mat(q, R)
    x[L_Z] = X[AL.X_P + 2]
    x[L_ROLL], x[L_PITCH] = roll, pitch
    x[L_VX:L_VX + 3] = R.reshape(3, 3).T @ X[AL.X_V:AL.X_V + 3]
    x[L_WX:L_WX + 3] = X[AL.X_W:AL.X_W + 3]
    x[L_SUSP:L_SUSP + 4] = X[AL.X_S:AL.X_S + 4]
    x[L_SUSPD:L_SUSPD + 4] = X[AL.X_SD:AL.X_SD + 4]
    x[L_OMEGA:L_OMEGA + 4] = X[AL.X_OM:AL.X_OM + 4]
    x[L_U:L_U + 4] = cstate[:, K.ST_U]
    x[L_V:L_V + 4] = cstate[:, K.ST_V]
    for lx, st in _SOIL_STATES:
        x[lx:lx + 4] = cstate[:, st]
    x[L_INT] = cs[CS_INT0]
    x[L_STEER] = cs[CS_DELTA]
    return x
