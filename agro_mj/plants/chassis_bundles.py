"""The chassis' named bundles both plants' compiled kernels read (packed once per plant by
`agro_mj.plants.base.TyreSoilPlant`, their arrays shared with its attributes)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class Actuators(NamedTuple):
    """The chassis' embedded controllers (`agro_mj.physics.drivetrain`) and what they act on."""

    cp: np.ndarray
    """The packed chassis parameters ``CP_*``."""
    cs: np.ndarray
    """The controllers' state ``CS_*``."""
    cmd: np.ndarray
    """The command ``CMD_*`` (`agro_mj.plants.layout`)."""
    motor: np.ndarray
    """Each wheel's motor torque [N m] (4,)."""
    brakes: np.ndarray
    """Each wheel's brake torque [N m] (4,)."""


class Environment(NamedTuple):
    """The loads on the chassis besides the wheels."""

    aero: np.ndarray
    """The packed aerodynamics (`agro_mj.physics.aero.pack_aero`)."""
    wind: np.ndarray
    """The wind velocity, world frame [m/s] (3,)."""
    hitch: np.ndarray
    """The packed drawbar load ``HITCH_*`` with its clock (`agro_mj.physics.hitch`)."""
