"""One control period of many plants in one compiled parallel call (`advance_plants`): the
vectorised Gymnasium environment's physics.

Each plant's command is set as `agro_mj.plants.base.TyreSoilPlant.advance` sets it, the
physics steps of all plants whose kernels have the same numba types run in one call of
`agro_mj.batch.kernels` (`steps_batch`), and each plant then gets what ``advance`` does
after its steps (a multibody plant's MuJoCo warning check, the ruts' dirty flag). Plants
without a compiled integrator (the analytic plant's ODE integrators) advance one by one.
"""

from __future__ import annotations

import numba
import numpy as np

from agro_mj.batch.kernels import quietly, robot_list, steps_batch
from agro_mj.batch.runner import LAUNCH
from agro_mj.plants.layout import CMD_MODE, CMD_SPEED, CMD_STEER
from agro_mj.plants.libmujoco import mujoco_timer_off


def step_args(plant) -> tuple | None:
    """A plant's kernel bundle for `steps_batch` (`agro_mj.plants.loop_contract.LoopArgs.kernel`),
    or None (no compiled integrator)."""
    args = plant.loop_args()
    return None if args is None else args.kernel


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

    def advance(self, n: int, steer: np.ndarray, speed: np.ndarray, mode: int, which: np.ndarray) -> np.ndarray:
        """n physics steps of every plant j with ``which[j]``, commanded by (``steer[j]`` [rad],
        ``speed[j]`` [m/s], ``mode``); returns the steps each did (0 for the others)."""
        done = np.zeros(len(self.plants), dtype=np.int64)
        t0 = {}
        for j, plant in enumerate(self.plants):
            if which[j]:
                plant.cmd[CMD_STEER], plant.cmd[CMD_MODE], plant.cmd[CMD_SPEED] = steer[j], mode, speed[j]
                if plant.name == "multibody":
                    t0[j] = plant.data.time
        with LAUNCH:
            saved = numba.get_num_threads()
            numba.set_num_threads(self.threads)
            try:
                with mujoco_timer_off():
                    for _, members, robots in self.calls:
                        active = which[members]
                        if active.any():
                            out = np.zeros(len(members), dtype=np.int64)
                            quietly(steps_batch, robots, n, active, out)
                            done[members] = out
            finally:
                numba.set_num_threads(saved)
        for j in self.alone:
            if which[j]:
                done[j] = self.plants[j].advance(n, steer[j], speed[j], mode)
        for j, plant in enumerate(self.plants):
            if which[j] and j not in self.alone:
                if plant.name == "multibody":
                    done[j] = plant.check_warnings(n, t0[j], int(done[j]))
                if plant.ruts is not None and done[j]:
                    plant.hfield_dirty = True
        return done
