"""The analytic plant's side of the compiled run loop (`agro_mj.plants.loop_contract`), for its
fixed-step integrator: its kernel arguments as a named bundle (`AnalyticKernel`) and its
compiled `plant_observe` / `plant_advance` for them."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba.extending import overload

from agro_mj.physics.wheel_ground import ContactState, Ground, Tyres
from agro_mj.plants.analytic.integrators import DynamicsScratch, advance_fixed
from agro_mj.plants.analytic.observe import mjcf_qpos, mjcf_qvel, observe_row
from agro_mj.plants.chassis_bundles import Actuators, Environment
from agro_mj.plants.loop_contract import kernel_of, plant_advance, plant_observe
from agro_mj.plants.sensor_tap import TapArrays


class MjcfAddresses(NamedTuple):
    """The MJCF joints' qpos and dof addresses the plant's pose and motion are written at
    (fl fr rl rr; the steering fl fr; a camber address of -1: no camber hinge there)."""

    qpos_susp: np.ndarray
    qpos_steer: np.ndarray
    qpos_wheel: np.ndarray
    qpos_camber: np.ndarray
    dof_susp: np.ndarray
    dof_steer: np.ndarray
    dof_wheel: np.ndarray
    dof_camber: np.ndarray


class AnalyticKernel(NamedTuple):
    """What the analytic plant's kernels read (`agro_mj.plants.analytic.AnalyticPlant.loop_args`):
    `advance_fixed`'s arguments, the plant's clock, and what the row, qpos and qvel are
    written from and into."""

    dt: float
    """Physics step [s]."""
    ap: np.ndarray
    """The packed model ``A_*`` (`agro_mj.plants.analytic.params.pack_analytic`)."""
    X: np.ndarray
    """The state ``X_*``."""
    aux: np.ndarray
    """The auxiliary outputs ``AUX_*``."""
    dynamics: DynamicsScratch
    ground: Ground
    tyres: Tyres
    contact: ContactState
    actuators: Actuators
    environment: Environment
    status: np.ndarray
    """The plant's status ``PS_*``."""
    tap: TapArrays
    clock: np.ndarray
    """The plant's time [s], (1,): advanced by the steps done."""
    row: np.ndarray
    """The observation row written."""
    mjcf: MjcfAddresses
    qpos: np.ndarray
    """The MJCF qpos written."""
    qvel: np.ndarray
    """The MJCF qvel written."""


@overload(plant_observe, jit_options={"cache": True})
def _observe_row(kernel):
    if kernel_of(kernel, AnalyticKernel):
        def observe(kernel):
            act, adr = kernel.actuators, kernel.mjcf
            observe_row(kernel.ap, kernel.X, kernel.aux, act.cs, kernel.contact.diag, act.motor, act.brakes,
                        kernel.row)
            mjcf_qpos(kernel.ap, kernel.X, kernel.aux, adr.qpos_susp, adr.qpos_steer, adr.qpos_wheel,
                      adr.qpos_camber, kernel.qpos)
            mjcf_qvel(kernel.ap, kernel.X, kernel.aux, adr.dof_susp, adr.dof_steer, adr.dof_wheel, adr.dof_camber,
                      kernel.qvel)
        return observe
    return None


@overload(plant_advance, jit_options={"cache": True})
def _advance_row(n, kernel):
    if kernel_of(kernel, AnalyticKernel):
        def advance(n, kernel):
            done = advance_fixed(n, kernel.dt, kernel.ap, kernel.X, kernel.aux, kernel.dynamics, kernel.ground,
                                 kernel.tyres, kernel.contact, kernel.actuators, kernel.environment, kernel.status,
                                 kernel.tap)
            kernel.clock[0] += done * kernel.dt
            return done
        return advance
    return None
