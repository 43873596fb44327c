"""The MJCF's camber hinges on Eq. 23 (`agro_mj.vehicle.camber`): the multibody plant's side.

A vehicle with a camber law has, per wheel, a hinge about the heading through the wheel
centre (``camber_w``) held by the equality ``camber_law_w`` on gamma = g0 + g_travel s (its
polycoef, set here from the vehicle); the steering part g_steer |delta| is added to the
equality's polycoef[0] every physics step by the compiled loop
(`agro_mj.plants.multibody_loop.advance_multibody`), before ``mj_step1`` builds the constraints.
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numpy as np

from agro_mj import constants as C
from agro_mj.vehicle import Vehicle


class CamberHinges(NamedTuple):
    """The compiled loop's camber bundle."""

    eq_data: np.ndarray
    """The model's equality data (a view of ``MjModel.eq_data``)."""
    eq: np.ndarray
    """Each wheel's equality id (4,), -1: no camber hinge."""
    steer_qadr: np.ndarray
    """The front steering joints' qpos addresses (2,)."""
    g0: np.ndarray
    """The law's g0 per wheel [rad] (4,)."""
    g_steer: np.ndarray
    """The law's g_steer per wheel [rad/rad] (4,)."""


def camber_hinges(model: mujoco.MjModel, vehicle: Vehicle, steer_qadr: np.ndarray,
                  on: bool) -> tuple[CamberHinges, np.ndarray]:
    """(the compiled loop's `CamberHinges`, the hinges' qpos addresses (4,)). Writes the
    equalities' polycoef from the vehicle's law (zero with ``on`` False: the hinges held at
    zero)."""
    law = vehicle.suspension.inclination_law * (1.0 if on else 0.0)
    eq = np.full(4, -1, dtype=np.int64)
    qadr = np.zeros(4, dtype=np.int64)
    for k, w in enumerate(C.WHEELS):
        e = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, C.CAMBER_LAW[w])
        if e >= 0:
            eq[k], qadr[k] = e, model.jnt_qposadr[model.joint(C.CAMBER[w]).id]
            model.eq_data[e, :5] = (law[k, 0], law[k, 1], 0.0, 0.0, 0.0)
    return CamberHinges(model.eq_data, eq, np.array(steer_qadr, dtype=np.int64), law[:, 0].copy(),
                        law[:, 2].copy()), qadr


def place_camber(qpos: np.ndarray, hinges: CamberHinges, qadr: np.ndarray, travel: np.ndarray) -> None:
    """Put each camber hinge of ``qpos`` on its law at the suspension ``travel`` [m], the
    steering straight."""
    eq_data, eq = hinges.eq_data, hinges.eq
    for k in range(4):
        if eq[k] >= 0:
            qpos[qadr[k]] = eq_data[eq[k], 0] + eq_data[eq[k], 1] * travel[k]
