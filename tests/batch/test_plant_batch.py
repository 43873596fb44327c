"""`agro_mj.batch.plants.PlantBatch`: one control period of many plants in one compiled call.

Reference: each plant's own ``advance`` (the serial path: its command set in Python, its
kernel called alone, its MuJoCo warning check and rut flag), on a twin of every plant.
"""

import math

import numpy as np
from numba import njit, prange

from agro_mj.batch.plants import Period, PlantBatch, advance_robot
from agro_mj.physics.drivetrain import MODE_DRIVE
from agro_mj.run.description import describe
from agro_mj.run.simulation import make_plant


def _plants():
    """Four multibody plants: hard ground, a NaN damping (a MuJoCo warning on the first step),
    ruts in sandy loam, and one more on hard ground (left out of the period)."""
    hard = describe("dlc", model="multibody")
    rutted = describe("straight", model="multibody", soil="sandy_loam", ruts=True)
    plants = []
    for run in (hard, hard, rutted, hard):
        plant = make_plant("multibody", run.vehicle, run.terrain, run.soil_map, run.dt, **run.plant_kwargs())
        plant.reset(*run.start, run.speed0)
        plants.append(plant)
    plants[1].model.dof_damping[6] = math.nan
    return plants


@njit(cache=True)
def _keep(j, row, status, state):
    """The follow-up of plant j's period: a copy of its row and status, and the call counted."""
    rows, statuses, calls = state
    rows[j, :] = row
    statuses[j, :] = status
    calls[j] += 1


@njit(cache=True, parallel=True, nogil=True)
def _kept_period(robots, members, n, steer, speed, mode, active, done, states):
    for m in prange(done.shape[0]):
        if active[m]:
            robot, j = robots[np.int64(m)], members[m]
            done[m] = advance_robot(robot, n, steer[j], speed[j], mode)
            _keep(j, robot[1], robot[2], states[0])


def test_a_batched_period_equals_each_plants_own_advance():
    batched, alone = _plants(), _plants()
    steer, speed = np.array([0.1, 0.0, -0.05, 0.2]), np.array([2.0, 1.0, 1.5, 3.0])
    which = np.array([True, True, True, False])
    kept = (np.full((4, alone[0].observe().size), -1.0), np.full((4, alone[0].status.size), -1.0),
            np.zeros(4, dtype=np.int64))
    period = Period(_kept_period, _keep)
    done = PlantBatch(batched, threads=1).advance(20, steer, speed, MODE_DRIVE, which, period, kept)
    np.testing.assert_array_equal(kept[2], which)  # a follow-up for each plant advanced, none for the other
    for j, (b, a) in enumerate(zip(batched, alone)):
        if not which[j]:
            assert done[j] == 0 and not b.hfield_dirty and b.data.time == a.data.time
            continue
        assert done[j] == a.advance(20, steer[j], speed[j], MODE_DRIVE)
        row = a.observe()  # what the follow-up saw: the row observed after the plant's steps
        np.testing.assert_array_equal(np.nan_to_num(kept[0][j], nan=9.0), np.nan_to_num(row, nan=9.0))
        np.testing.assert_array_equal(np.nan_to_num(b.loop_args().obs, nan=9.0), np.nan_to_num(row, nan=9.0))
        np.testing.assert_array_equal(b.cmd, a.cmd)
        np.testing.assert_array_equal(b.status, a.status)
        np.testing.assert_array_equal(b.warnings, a.warnings)
        assert b.fault == a.fault and b.hfield_dirty == a.hfield_dirty
        np.testing.assert_array_equal(np.nan_to_num(b.data.qpos, nan=9.0), np.nan_to_num(a.data.qpos, nan=9.0))
    assert done[0] == 20 and done[1] < 20 and "MuJoCo warning" in batched[1].fault
    assert batched[2].hfield_dirty and not batched[0].hfield_dirty
