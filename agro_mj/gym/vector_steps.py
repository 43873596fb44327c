"""The vectorised environment's compiled calls (`agro_mj.gym.vector`): every environment's plant
row and observation in one parallel call per kind of plant (`PlantRows`), and every environment's
reward and training end in one call (`step_outcomes`), by the single environment's own
functions (`agro_mj.gym.tracking.observation`, `agro_mj.gym.outcome`)."""

from __future__ import annotations

import numba
import numpy as np
from numba import njit, prange

from agro_mj.batch.kernels import launch, robot_list
from agro_mj.driver import speed_at
from agro_mj.gym.outcome import step_reward, training_end
from agro_mj.gym.tracking import observation
from agro_mj.plants.layout import PS_BOGGED


@njit(cache=True, parallel=True, nogil=True)
def observe_plants(robots, members, active, points, arc, profile, t, bound, hints, rows, obs, s, masks):
    """Plant ``members[m]`` of one kind (``robots[m]``: its observation row, as the period's
    `agro_mj.batch.plants.PlantBatch.advance` left it, and its status), if ``active``: its row
    into ``rows``, its observation at time ``t`` [s] (``profile`` the speed profile's table)
    into ``obs``, the arc length into ``s`` (``hints`` updated) and its bogged-wheel mask into
    ``masks``; plants on numba's threads (each writes only its own entries)."""
    for m in prange(members.size):
        j = members[m]
        if active[j]:
            row, status = robots[np.int64(m)]
            rows[j, :] = row
            s[j], hints[j] = observation(row, points, arc, hints[j], speed_at(profile, t[j]), bound, obs[j])
            masks[j] = status[PS_BOGGED]


@njit(cache=True)
def step_outcomes(active, obs, ds, t, profile, control_hz, a0, last_a0, weights, s, s_end, speed_cmd, stalled,
                  limits, rewards, codes, stalled_after):
    """Each active environment's `step_reward` (arc length gained ``ds`` [m], actions ``a0``
    after ``last_a0``) into ``rewards`` and `training_end` into ``codes`` and ``stalled_after``;
    ``limits``: (tilt limit [rad], stall time [s], off-course distance [m])."""
    period = 1.0 / control_hz
    for j in range(active.size):
        if active[j]:
            rewards[j] = step_reward(obs[j], ds[j], speed_at(profile, t[j]), control_hz, a0[j], last_a0[j], weights)
            codes[j], stalled_after[j] = training_end(obs[j], s[j], s_end, speed_cmd[j], stalled[j], period,
                                                      limits[0], limits[1], limits[2])


class PlantRows:
    """The observation calls of a fixed list of plants, after their period's
    `agro_mj.batch.plants.PlantBatch.advance` (which wrote the compiled plants' rows): one
    `observe_plants` per kind of compiled plant on ``threads`` numba threads, Python for the
    plants without compiled kernels (the analytic plant's ODE integrators). Build a new one when
    a plant is replaced."""

    def __init__(self, plants: list, threads: int):
        self.plants, self.threads = list(plants), threads
        groups: dict = {}
        self.alone: list[int] = []
        for j, plant in enumerate(self.plants):
            args = plant.loop_args()
            if args is None:
                self.alone.append(j)
                continue
            robot = (args.obs, plant.status)
            js, same = groups.setdefault(numba.typeof(robot), ([], []))
            js.append(j)
            same.append(robot)
        self.calls = [(np.array(js), robot_list(robots)) for js, robots in groups.values()]

    def observe(self, active, path, profile, t, bound, hints, rows, obs, s, masks) -> None:
        """`observe_plants` of every active plant (its arrays indexed by plant)."""
        with launch(self.threads):
            for members, robots in self.calls:
                observe_plants(robots, members, active, path.points, path.s, profile, t, bound, hints, rows, obs, s,
                               masks)
        for j in self.alone:
            if active[j]:
                plant = self.plants[j]
                rows[j] = plant.observe()
                s[j], hints[j] = observation(rows[j], path.points, path.s, hints[j], speed_at(profile, t[j]), bound,
                                             obs[j])
                masks[j] = plant.status[PS_BOGGED]
