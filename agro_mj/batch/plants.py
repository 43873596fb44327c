"""One control period of many plants in one compiled parallel call (`advance_plants`): the
vectorised Gymnasium environment's physics.

Each plant's command is set as `agro_mj.plants.base.TyreSoilPlant.advance` sets it (all in
one compiled call, `set_commands`), the physics steps of all plants whose kernels have the
same numba types run in one call of `agro_mj.batch.kernels` (`steps_batch`, which then
writes each plant's observation row, `plant.observe()`'s, on the same thread), and each plant
then gets what ``advance`` does after its steps: a multibody plant's MuJoCo warning check
(``check_warnings``, for the plants whose warning counts `warned` finds set: it returns the
steps done unchanged for the others) and the ruts' dirty flag. Plants without a compiled
integrator (the analytic plant's ODE integrators) advance one by one.
"""

from __future__ import annotations

import numba
import numpy as np
from numba import njit

from agro_mj.batch.kernels import launch, quietly, robot_list, steps_batch
from agro_mj.plants.layout import CMD_MODE, CMD_SPEED, CMD_STEER


def step_args(plant) -> tuple | None:
    """A plant's kernel bundle for `steps_batch` (`agro_mj.plants.loop_contract.LoopArgs.kernel`),
    or None (no compiled integrator)."""
    args = plant.loop_args()
    return None if args is None else args.kernel


@njit(cache=True)
def set_commands(cmds, members, steer, speed, mode, which):
    """The command (``steer[j]`` [rad], ``speed[j]`` [m/s], ``mode``) into ``cmds[m]``, the
    command array of plant j = ``members[m]``, where ``which[j]``."""
    for m in range(members.size):
        j = members[m]
        if which[j]:
            cmd = cmds[m]
            cmd[CMD_STEER], cmd[CMD_MODE], cmd[CMD_SPEED] = steer[j], mode, speed[j]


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
        self._compiled = np.array(compiled, dtype=np.int64)
        self._cmds = robot_list([self.plants[j].cmd for j in compiled]) if compiled else None
        self._multibody = np.array([j for j in compiled if self.plants[j].name == "multibody"], dtype=np.int64)
        self._counts = robot_list([self.plants[j].warnings for j in self._multibody]) if self._multibody.size else None
        self._datas = [self.plants[j].data for j in self._multibody]  # their MjData (the time before a period)
        self._rutted = [j for j in compiled if self.plants[j].ruts is not None]

    def advance(self, n: int, steer: np.ndarray, speed: np.ndarray, mode: int, which: np.ndarray) -> np.ndarray:
        """n physics steps of every plant j with ``which[j]``, commanded by (``steer[j]`` [rad],
        ``speed[j]`` [m/s], ``mode``); returns the steps each did (0 for the others)."""
        done = np.zeros(len(self.plants), dtype=np.int64)
        if self._cmds is not None:
            set_commands(self._cmds, self._compiled, steer, speed, mode, which)
        t0 = [data.time for data in self._datas]
        with launch(self.threads):
            for _, members, robots in self.calls:
                active = which[members]
                if active.any():
                    out = np.zeros(len(members), dtype=np.int64)
                    quietly(steps_batch, robots, n, active, out)
                    done[members] = out
        for j in self.alone:
            if which[j]:
                done[j] = self.plants[j].advance(n, steer[j], speed[j], mode)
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
