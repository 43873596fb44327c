"""One control period of many plants in one compiled parallel call: the vectorised Gymnasium
environment's physics.

All plants whose kernels have the same numba types run in one call of the caller's `Period`
kernel (a numba ``prange`` over the plants: on each plant's thread its command set as
`agro_mj.plants.base.TyreSoilPlant.advance` sets it, its steps, its
observation row, `plant.observe()`'s, and what the caller does with it), and each plant then
gets what ``advance`` does after its steps: a multibody plant's MuJoCo warning check
(``check_warnings``, for the plants whose warning counts `warned` finds set: it returns the
steps done unchanged for the others) and the ruts' dirty flag. Plants without a compiled
integrator (the analytic plant's ODE integrators) advance one by one.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numba
import numpy as np
from numba import njit

from agro_mj.batch.kernels import launch, quietly, robot_list
from agro_mj.plants.loop_contract import plant_advance, plant_observe
from agro_mj.run.loop import set_command


class Period(NamedTuple):
    """What a batched period runs for each plant j."""

    kernel: Callable
    """``kernel(robots, members, n, steer, speed, mode, active, done, states)``, compiled,
    parallel over m: if ``active[m]``, plant j = ``members[m]`` (``robots[m]``, `step_args`)
    advances a period (`advance_robot` with ``steer[j]``, ``speed[j]``, ``mode``; the steps
    done into ``done[m]``) and calls ``after(j, row, status, states[0])``
    (``states``: a typed list of the one ``state``, as a parallel kernel takes no tuple of
    mixed types)."""
    after: Callable
    """``after(j, row, status, state)``, compiled: what follows plant j's period, from its
    observation row and its ``PS_*`` status (called from Python for the plants without a
    compiled integrator)."""


def step_args(plant) -> tuple | None:
    """A plant's robot for a `Period` kernel: (kernel bundle (`agro_mj.plants.loop_contract.
    LoopArgs.kernel`), observation row, status, command array), or None (no compiled
    integrator)."""
    args = plant.loop_args()
    return None if args is None else (args.kernel, args.obs, plant.status, plant.cmd)


@njit(cache=True)
def advance_robot(robot, n, steer, speed, mode) -> int:
    """One period of a `Period` kernel's robot (`step_args`): its command (``steer`` [rad],
    ``speed`` [m/s], ``mode``) set as the run loop sets it (`agro_mj.run.loop.set_command`), n
    physics steps (`plant_advance`) and its observation row (`plant_observe`); the steps done."""
    kernel = robot[0]
    set_command(robot[3], speed, steer, mode)
    done = plant_advance(n, kernel)
    plant_observe(kernel)
    return done


@njit(cache=True)
def warned(counts, members, which, out):
    """``out[m]``: whether plant j = ``members[m]``, where ``which[j]``, has a MuJoCo warning
    count set (``counts[m]``)."""
    for m in range(members.size):
        out[m] = False
        if which[members[m]]:
            for c in counts[m]:
                if c != 0:
                    out[m] = True
                    break


class PlantBatch:
    """The batched calls of a fixed list of plants; build a new one when a plant is replaced.
    The arguments are gathered once: the plants' arrays are updated in place by every step."""

    def __init__(self, plants: list, threads: int):
        self.plants, self.threads = list(plants), threads
        groups: dict = {}
        self.alone: list[int] = []
        for j, plant in enumerate(self.plants):
            args = step_args(plant)
            if args is None:
                self.alone.append(j)
            else:
                js, same = groups.setdefault((plant.name, numba.typeof(args)), ([], []))
                js.append(j)
                same.append(args)
        # per kind of plant: one call (the plants' indices, their arguments as a typed list)
        self.calls = [(name, np.array(js), robot_list(args)) for (name, _), (js, args) in groups.items()]
        compiled = [j for js, _ in groups.values() for j in js]
        self._multibody = np.array([j for j in compiled if self.plants[j].name == "multibody"], dtype=np.int64)
        self._counts = robot_list([self.plants[j].warnings for j in self._multibody]) if self._multibody.size else None
        self._datas = [self.plants[j].data for j in self._multibody]  # their MjData (the time before a period)
        self._rutted = [j for j in compiled if self.plants[j].ruts is not None]
        self._state = self._states = None

    def advance(self, n: int, steer: np.ndarray, speed: np.ndarray, mode: int, which: np.ndarray, period: Period,
                state) -> np.ndarray:
        """n physics steps of every plant j with ``which[j]``, commanded by (``steer[j]`` [rad],
        ``speed[j]`` [m/s], ``mode``), each followed by ``period.after`` with ``state``
        (pass the same tuple while its arrays stay the same: its typed list is built once);
        returns the steps each did (0 for the others)."""
        done = np.zeros(len(self.plants), dtype=np.int64)
        t0 = [data.time for data in self._datas]
        if self.calls and state is not self._state:
            self._state, self._states = state, robot_list([state])  # the same state, the same typed list
        with launch(self.threads):
            for _, members, robots in self.calls:
                active = which[members]
                if active.any():
                    out = np.zeros(len(members), dtype=np.int64)
                    quietly(period.kernel, robots, members, n, steer, speed, mode, active, out, self._states)
                    done[members] = out
        for j in self.alone:
            if which[j]:
                plant = self.plants[j]
                done[j] = plant.advance(n, steer[j], speed[j], mode)
                period.after(j, plant.observe(), plant.status, state)
        if self._counts is not None:
            flags = np.zeros(self._multibody.size, dtype=np.bool_)
            warned(self._counts, self._multibody, which, flags)
            for m in np.flatnonzero(flags):
                j = self._multibody[m]
                done[j] = self.plants[j].check_warnings(n, t0[m], int(done[j]))
        for j in self._rutted:
            if which[j] and done[j]:
                self.plants[j].hfield_dirty = True
        return done
