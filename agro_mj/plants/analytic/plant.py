"""The analytic plant (`AnalyticPlant`): the paper's 14-DOF model behind the plants' interface."""

from __future__ import annotations

import math

import mujoco
import numpy as np
from scipy.integrate import solve_ivp

from agro_mj import constants as C
from agro_mj.physics.drivetrain import CS_INT0, MODE_BRAKE, new_chassis_state, speed_targets, wheel_torques
from agro_mj.physics.rotations import quat_to_mat
from agro_mj.physics.wheel_ground import ContactState, pack_contact
from agro_mj.plants.analytic.integrators import (actuator_trajectory, advance_fixed, commit_contacts, new_dynamics,
                                                 ode_rhs)
from agro_mj.plants.analytic.loop_kernel import AnalyticKernel, MjcfAddresses
from agro_mj.plants.analytic.observe import energy_of, mjcf_qpos, mjcf_qvel, observe_row
from agro_mj.physics.hitch import HITCH_CLOCK
from agro_mj.plants.analytic.params import DEFAULT_EFFECTS, pack_analytic
from agro_mj.plants.base import TyreSoilPlant
from agro_mj.plants.initial_pose import InitialPose
from agro_mj.plants.loop_contract import LoopArgs
from agro_mj.plants.mujoco_model import shared_model
from agro_mj.plants.sensor_tap import SensorTap
from agro_mj.plants.layout import (A_SJ, AUX_DDFL, AUX_DDFR, BAD_SOLVER, BAD_STATE, BAD_WHEEL, CMD_MODE, CMD_SPEED,
                                   CMD_STEER, N_AUX, N_WORK, N_X, ODE_STATE_NAMES, OK, PS_BOGGED, PS_CODE, PS_WHEEL,
                                   STATE_NAMES, X_DEL, X_DELD, X_OM, X_P, X_PHI, X_Q, X_S, X_SD, X_V, X_W, Y_INT,
                                   state_columns)

INTEGRATORS = C.ANALYTIC_INTEGRATORS
ODE_RTOL = 1e-6
ODE_ATOL = 1e-8


class AnalyticPlant(TyreSoilPlant):
    """The Hunter SE as the paper's 14-DOF model with Magic Formula tyres on Bekker soil.

    Constructor (`agro_mj.plants.base.TyreSoilPlant`) and methods as
    `agro_mj.plants.multibody.MultibodyPlant`, with its own keyword options: ``integrator``
    ``"fixed"`` (default), ``"rk45"`` or ``"lsoda"``; ``camber`` (Eq. 23: the spin axis turned
    about the heading, as the MJCF's camber hinges; default True, False as the multibody
    plant's ``camber=False``) and ``effects`` (subset
    of `EFFECTS`, default `DEFAULT_EFFECTS`; ``()``: the paper's model).
    """

    name = "analytic"
    mechanics_options = ("integrator", "camber", "effects")

    def _build(self, integrator: str = "fixed", camber: bool = True, effects=DEFAULT_EFFECTS) -> None:
        if integrator not in INTEGRATORS:
            raise ValueError(f"unknown integrator {integrator!r}; known: {', '.join(INTEGRATORS)}")
        vehicle = self.vehicle
        self.integrator = integrator
        self.effects = tuple(effects)
        self.ap = pack_analytic(vehicle, camber, self.effects)
        self.X = np.zeros(N_X)
        self.aux = np.zeros(N_AUX)
        self.work = np.zeros((4, N_WORK))  # the wheel rows, extended by their body-frame columns
        self.dynamics = new_dynamics(self.work, self.spin)
        # the ODE form's scratch copies of the contact state and chassis controller state
        fresh = pack_contact()
        self.contact_scratch = ContactState(fresh.state, fresh.diag, self.soil_buf, self.contact.capacity_memo)
        self.cs_scratch = new_chassis_state()
        model = shared_model(vehicle)
        self._qpos = np.zeros(model.nq)
        self._qvel = np.zeros(model.nv)
        qadr = lambda names: np.array([model.jnt_qposadr[model.joint(n).id] for n in names], dtype=np.int64)
        dadr = lambda names: np.array([model.jnt_dofadr[model.joint(n).id] for n in names], dtype=np.int64)
        camber_joints = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, C.CAMBER[w]) for w in C.WHEELS]
        susp, steer, wheel = ([C.SUSPENSION[w] for w in C.WHEELS], [C.STEER[w] for w in C.FRONT_WHEELS],
                              [C.WHEEL[w] for w in C.WHEELS])
        self._mjcf = MjcfAddresses(
            qadr(susp), qadr(steer), qadr(wheel),
            np.array([model.jnt_qposadr[j] if j >= 0 else -1 for j in camber_joints], dtype=np.int64),
            dadr(susp), dadr(steer), dadr(wheel),
            np.array([model.jnt_dofadr[j] if j >= 0 else -1 for j in camber_joints], dtype=np.int64))
        self.state_columns = state_columns(model)
        self.clock = np.zeros(1)  # the plant's time [s] (an array: the compiled run loop advances it)
        self._solver_message = ""
        self.ode_stats = {"nfev": 0, "periods": 0}
        self.sensor_tap = SensorTap(vehicle.chassis_com)  # the Newton-Euler accelerations of the sprung CoM
        # at rest in the MJCF's design pose (its qpos0: where a built multibody plant stands), unsettled
        # until `reset`
        self._place(InitialPose(float(model.qpos0[2]), 0.0, 0.0, 0.0, np.zeros(4), np.zeros(4), np.zeros(4), False),
                    0.0, 0.0, 0.0, 0.0, np.zeros(4))

    # ------------------------------------------------------------------ state

    def _place(self, pose: InitialPose, x: float, y: float, yaw: float, speed: float, spin: np.ndarray) -> None:
        self.aux[:] = 0.0
        self.clock[0] = 0.0
        self._solver_message = ""
        X = self.X
        X[:] = 0.0
        X[X_Q:X_Q + 4] = pose.quaternion()
        R = np.zeros(9)
        quat_to_mat(X[X_Q:X_Q + 4], R)
        X[X_P:X_P + 3] = np.array([x, y, pose.z]) + R.reshape(3, 3) @ self.vehicle.chassis_com
        X[X_S:X_S + 4] = pose.travel
        c, s = math.cos(yaw), math.sin(yaw)
        X[X_V:X_V + 3] = (speed * c, speed * s, 0.0)
        X[X_OM:X_OM + 4] = spin

    def _set_motion(self, yaw: float, speed: float, spin: np.ndarray) -> None:
        self.X[X_V:X_V + 3] = (speed * math.cos(yaw), speed * math.sin(yaw), 0.0)
        self.X[X_OM:X_OM + 4] = spin

    def _kinetic_energy(self) -> float:
        """1/2 (M |V|^2 + w.I_s w + sum m_u sdot^2 + I_w Omega^2 + J delta_dot^2): the body and
        corner terms of the kinetic energy without their couplings."""
        X, A = self.X, self.ap
        v = self.vehicle
        ke = v.mass * float(X[X_V:X_V + 3] @ X[X_V:X_V + 3])
        w = X[X_W:X_W + 3]
        ke += float(w @ v.chassis_inertia @ w) + float(v.unsprung_mass @ X[X_SD:X_SD + 4] ** 2)
        ke += float(v.wheel_spin_inertia @ X[X_OM:X_OM + 4] ** 2)
        if "steer_servo" in self.effects:
            ke += float(A[A_SJ:A_SJ + 2] @ X[X_DELD:X_DELD + 2] ** 2)
        return 0.5 * ke

    def _stop(self) -> None:
        for start, n in ((X_V, 3), (X_W, 3), (X_SD, 4), (X_OM, 4), (X_DELD, 2)):
            self.X[start:start + n] = 0.0
        self.aux[AUX_DDFL] = self.aux[AUX_DDFR] = 0.0

    def _restart_clock(self) -> None:
        self.clock[0] = 0.0

    def _mechanics_arrays(self) -> tuple:
        """Every array of its own mechanics a step or a period may write: the state X, its
        auxiliaries, the clock, the MJCF pose, the equations' scratch and the ODE form's copies."""
        return (self.X, self.aux, self.clock, self._qpos, self._qvel, *self.dynamics, self.contact_scratch.state,
                self.contact_scratch.diag, self.cs_scratch)

    def _mechanics_state(self) -> tuple:
        """Copies of `_mechanics_arrays`, the solver's message and its counts."""
        return [a.copy() for a in self._mechanics_arrays()], self._solver_message, dict(self.ode_stats)

    def _restore_mechanics(self, state: tuple) -> None:
        arrays, self._solver_message, stats = state
        for a, saved in zip(self._mechanics_arrays(), arrays, strict=True):
            a[...] = saved  # in place: the compiled loop's views stay valid
        self.ode_stats = dict(stats)

    def _settle_steps(self, n: int) -> int:
        """n physics steps of `settle` by the fixed-step kernel whatever the integrator (the
        equilibrium does not depend on it)."""
        self.cmd[CMD_STEER], self.cmd[CMD_MODE], self.cmd[CMD_SPEED] = 0.0, MODE_BRAKE, 0.0
        done = self._fixed_steps(n)
        self.clock[0] += done * self.dt
        return done

    @property
    def time(self) -> float:
        return float(self.clock[0])

    def _fixed_steps(self, n: int) -> int:
        """n steps of `advance_fixed` (it advances the hitch's clock itself); the steps done."""
        return advance_fixed(n, self.dt, self.ap, self.X, self.aux, self.dynamics, self.ground, self.tyres,
                             self.contact, self.actuators, self.environment, self.status, self.sensor_tap.arrays())

    def _advance(self, n: int) -> int:
        if self.integrator == "fixed":
            done = self._fixed_steps(n)
        else:
            done = self._advance_ode(n)
            self.hitch[HITCH_CLOCK] += done * self.dt  # the drawbar load held over the period
        self.clock[0] += done * self.dt
        return done

    def loop_args(self) -> LoopArgs | None:
        """What the compiled run loop (`agro_mj.run.loop`) hands this plant: its kernels'
        arguments (`AnalyticKernel`) and the arrays the loop reads (`LoopArgs`; no MuJoCo: no
        heightfield to sync, warnings stay zero); None for the ODE integrators (solve_ivp runs
        in Python)."""
        if self.integrator != "fixed":
            return None
        kernel = AnalyticKernel(self.dt, self.ap, self.X, self.aux, self.dynamics, self.ground, self.tyres,
                                self.contact, self.actuators, self.environment, self.status, self.sensor_tap.arrays(),
                                self.clock, self._row, self._mjcf, self._qpos, self._qvel)
        return LoopArgs(kernel, self.cmd, self._row, self._qpos, self._qvel, self.status, self.warnings, None)

    def _advance_ode(self, n: int) -> int:
        """One control period by solve_ivp (tyre and soil states committed once at its end)."""
        st = self.status
        st[PS_CODE] = OK
        st[PS_BOGGED] = 0
        dt, period, t0 = self.dt, n * self.dt, self.time
        if not np.all(np.isfinite(self.X[:N_X if "steer_servo" in self.effects else X_DEL])):
            st[PS_CODE] = BAD_STATE
            return 0
        # the targets of the period's speed command, and mode changes (brake anchors, integrator
        # resets), as the fixed-step loop's first step
        speed_targets(self.cp, self.cs, self.cmd[CMD_SPEED])
        wheel_torques(self.cp, self.cs, self.X[X_OM:X_OM + 4], self.X[X_PHI:X_PHI + 4], int(self.cmd[CMD_MODE]), 0.0,
                      self.motor, self.brake)
        traj = np.empty(n + 1)
        actuator_trajectory(self.cp, self.cs, self.cmd[CMD_STEER], dt, n, traj)
        y0 = np.concatenate([self.X, self.cs[CS_INT0:CS_INT0 + 4]])

        def fun(t, y):
            return ode_rhs(t, y, t0, dt, traj, self.ap, self.dynamics, self.ground, self.tyres, self.contact,
                           self.contact_scratch, self.actuators, self.cs_scratch, self.environment, st, period)

        method = "RK45" if self.integrator == "rk45" else "LSODA"
        dy0 = fun(t0, y0)
        if not np.all(np.isfinite(dy0)):  # solve_ivp would loop on a NaN initial step size
            if st[PS_CODE] == BAD_WHEEL:
                return 0
            bad = int(np.flatnonzero(~np.isfinite(dy0))[0])
            st[PS_CODE] = BAD_SOLVER
            self._solver_message = (f"{method} cannot start: the rate of state '{ODE_STATE_NAMES[bad]}' "
                                    f"is not finite at t={t0:.4f} s")
            return 0
        with np.errstate(all="ignore"):
            sol = solve_ivp(fun, (t0, t0 + period), y0, method=method, rtol=ODE_RTOL, atol=ODE_ATOL,
                            max_step=period)
        self.ode_stats["nfev"] += int(sol.nfev)
        self.ode_stats["periods"] += 1
        y_end = sol.y[:, -1]
        if sol.status < 0 or not np.all(np.isfinite(y_end)):
            wheel_fault = st[PS_CODE] == BAD_WHEEL
            name, t_bad = self._diagnose(fun, sol, y0, t0)
            st[PS_CODE] = BAD_SOLVER
            what = f"wheel {C.WHEELS[st[PS_WHEEL]]} force turned non-finite" if wheel_fault else ""
            self._solver_message = (f"{method} failed ({sol.message.strip().rstrip('.')}): state "
                                    f"'{name}' diverged at t={t_bad:.4f} s" + (f" ({what})" if what else ""))
            return int(max(0, min(n - 1, math.floor((float(sol.t[-1]) - t0) / dt + 1e-9))))
        st[PS_CODE] = OK  # trial evaluations the solver rejected may have flagged a wheel
        self.X[:] = y_end[:N_X]
        q = self.X[X_Q:X_Q + 4]
        q /= np.linalg.norm(q)
        self.cs[CS_INT0:CS_INT0 + 4] = y_end[Y_INT:Y_INT + 4]
        ddfl = ddfr = 0.0
        if "steer_servo" in self.effects:
            ddfl, ddfr = self.X[X_DELD], self.X[X_DELD + 1]
        bad = commit_contacts(self.ap, self.X, self.aux, self.dynamics, self.ground, self.tyres, self.contact,
                              self.actuators, self.cs_scratch, self.environment, st, period, ddfl, ddfr)
        if bad >= 0:
            st[PS_CODE] = BAD_WHEEL
            st[PS_WHEEL] = bad
            return n - 1
        return n

    @staticmethod
    def _diagnose(fun, sol, y0, t0) -> tuple[str, float]:
        """The state that diverged first in a failed solve and when."""
        ys = sol.y
        for j in range(ys.shape[1]):
            bad = np.flatnonzero(~np.isfinite(ys[:, j]))
            if bad.size:
                return ODE_STATE_NAMES[int(bad[0])], float(sol.t[j])
        y = ys[:, -1]
        t = float(sol.t[-1])
        dy = fun(t, y)
        bad = np.flatnonzero(~np.isfinite(dy))
        if bad.size:
            return ODE_STATE_NAMES[int(bad[0])], t
        growth = np.abs(y - y0) / (np.abs(y0) + 1e-3)
        return ODE_STATE_NAMES[int(np.argmax(growth))], t

    @property
    def fault(self) -> str | None:
        """A description of the fault that stopped the last `advance`, or None."""
        if self.status[PS_CODE] == BAD_SOLVER:
            return self._solver_message
        return super().fault

    def _bad_state(self) -> str:
        bad = np.flatnonzero(~np.isfinite(self.X))
        return STATE_NAMES[int(bad[0])] if bad.size else "mass matrix"

    def sync_hfield(self) -> None:
        """Nothing to copy (no MuJoCo model); clears ``hfield_dirty`` like the multibody plant."""
        self.hfield_dirty = False

    def observe(self) -> np.ndarray:
        """The plant's signals at the current state, in `agro_mj.plants.layout.PLANT_COLUMNS` order."""
        observe_row(self.ap, self.X, self.aux, self.cs, self.diag, self.motor, self.brake, self._row)
        return self._row

    def qpos(self) -> np.ndarray:
        """The MJCF qpos of this pose (render the analytic run on the same model)."""
        adr = self._mjcf
        mjcf_qpos(self.ap, self.X, self.aux, adr.qpos_susp, adr.qpos_steer, adr.qpos_wheel, adr.qpos_camber,
                  self._qpos)
        return self._qpos.copy()

    def qvel(self) -> np.ndarray:
        """The MJCF qvel of this motion (free joint: world linear, body angular velocity)."""
        adr = self._mjcf
        mjcf_qvel(self.ap, self.X, self.aux, adr.dof_susp, adr.dof_steer, adr.dof_wheel, adr.dof_camber, self._qvel)
        return self._qvel.copy()

    def energy(self) -> float:
        """Kinetic + gravitational + suspension spring (and bump-stop) energy [J]."""
        return float(energy_of(self.ap, self.X, self.aux))

