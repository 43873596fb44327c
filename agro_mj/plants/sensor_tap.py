"""The sensor tap: the chassis' kinematics at every ``stride``-th physics step, logged by the
plants' compiled step loops for the IMU (`agro_mj.sensors.imu`).

A tapped row (`TAP_*`, body axes) holds, at the state before the step: the angular velocity
ω [rad/s], the angular acceleration α [rad/s²], the inertial acceleration of the plant's
reference point [m/s²] and gravity [m/s²] — the accelerations the step's dynamics computes
at that state (multibody: MuJoCo's ``qacc`` of the free joint, the chassis frame's origin,
as MuJoCo's own accelerometer reads them; analytic: the Newton–Euler accelerations of the
sprung centre of mass). ``reference`` is that point in the body frame.

The control array (`CTL_*`): the stride (0: off), the steps counted since the pass began
(row j is tapped at step j x stride of its pass) and the rows written. Off, the loops pay
one comparison per step; the rows (and the run's results) are the same whether it is on or
off.
"""

from __future__ import annotations

from contextlib import contextmanager
from typing import NamedTuple

import numpy as np
from numba import njit

TAP_OMEGA, TAP_ALPHA, TAP_ACCEL, TAP_GRAVITY = 0, 3, 6, 9
N_TAP = 12
CTL_STRIDE, CTL_COUNT, CTL_ROWS = 0, 1, 2
N_CTL = 3


class TapArrays(NamedTuple):
    """The tap as the compiled step loops write it (`SensorTap.arrays`)."""

    rows: np.ndarray
    """The tapped rows ``TAP_*`` (capacity, N_TAP)."""
    ctl: np.ndarray
    """The control ``CTL_*`` (N_CTL,)."""


@njit(cache=True)
def tap_due(rows, ctl):
    """The row to write at this step, or -1 (off, not a tapped step, or the rows are full)."""
    stride = ctl[CTL_STRIDE]
    if stride > 0 and ctl[CTL_COUNT] % stride == 0 and ctl[CTL_ROWS] < rows.shape[0]:
        ctl[CTL_ROWS] += 1
        return ctl[CTL_ROWS] - 1
    return -1


class SensorTap:
    """A plant's tap: ``rows`` (capacity, `N_TAP`) and ``ctl`` (`N_CTL`,), shared with its
    compiled loop; ``reference`` [m], body frame."""

    def __init__(self, reference):
        self.reference = np.asarray(reference, dtype=float)
        self.rows = np.zeros((0, N_TAP))
        self.ctl = np.zeros(N_CTL, dtype=np.int64)
        self.pass_starts: list[int] = []

    def start(self, stride: int, capacity: int) -> None:
        """Tap every ``stride``-th step, for at most ``capacity`` rows (0: off)."""
        self.rows = np.zeros((capacity, N_TAP))
        self.ctl[:] = 0
        self.ctl[CTL_STRIDE] = stride if capacity > 0 else 0
        self.pass_starts = []

    def new_pass(self) -> None:
        """Count the steps of a new pass from 0 (called at each reset)."""
        self.ctl[CTL_COUNT] = 0
        if self.on:
            self.pass_starts.append(int(self.ctl[CTL_ROWS]))

    def arrays(self) -> TapArrays:
        """The current rows and control for the compiled loops (`start` replaces the rows)."""
        return TapArrays(self.rows, self.ctl)

    @contextmanager
    def paused(self):
        """Off for the steps inside (a plant settling before t = 0), on again after."""
        stride = int(self.ctl[CTL_STRIDE])
        self.ctl[CTL_STRIDE] = 0
        try:
            yield
        finally:
            self.ctl[CTL_STRIDE] = stride

    @property
    def on(self) -> bool:
        return bool(self.ctl[CTL_STRIDE] > 0)

    def kinematics(self) -> dict[str, np.ndarray]:
        """The rows written, by name (``omega``, ``alpha``, ``accel``, ``gravity``: (n, 3)) and
        the ``reference`` point."""
        rows = self.rows[:self.ctl[CTL_ROWS]]
        return {"omega": rows[:, TAP_OMEGA:TAP_OMEGA + 3], "alpha": rows[:, TAP_ALPHA:TAP_ALPHA + 3],
                "accel": rows[:, TAP_ACCEL:TAP_ACCEL + 3], "gravity": rows[:, TAP_GRAVITY:TAP_GRAVITY + 3],
                "reference": self.reference}

    def times(self, dt: float, duration: float) -> np.ndarray:
        """The time [s] of each row written: pass p's row j at p x duration + j x stride x dt."""
        n = int(self.ctl[CTL_ROWS])
        starts = self.pass_starts + [n]
        t = np.empty(n)
        for p in range(len(self.pass_starts)):
            j = np.arange(starts[p + 1] - starts[p])
            t[starts[p]:starts[p + 1]] = p * duration + j * self.ctl[CTL_STRIDE] * dt
        return t
