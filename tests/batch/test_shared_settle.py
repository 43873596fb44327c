"""A batch's runs that differ only after t = 0 settle once (`agro_mj.plants.settled_starts`).

Reference: each run simulated alone by `agro_mj.simulate`, which settles its own plant: the
batch's results must be the same to the last bit."""

import numpy as np
import pytest

import agro_mj
from agro_mj.batch import runner, simulate_many
from agro_mj.plants.base import TyreSoilPlant
from agro_mj.plants.settled_starts import SettledStarts
from agro_mj.run.description import describe


@pytest.mark.parametrize("model", ["multibody", "analytic"])
def test_a_speed_sweep_settles_once_per_ground_and_equals_each_run_alone_bit_for_bit(monkeypatch, model):
    runs = [describe("straight", soil=soil, speed=speed, duration=0.3, model=model) for soil in ("hard", "sandy_loam")
            for speed in (0.8, 1.6, 2.4)]
    alone = [agro_mj.simulate(run) for run in runs]
    settles = []
    real = TyreSoilPlant.settle
    monkeypatch.setattr(TyreSoilPlant, "settle", lambda plant: settles.append(plant) or real(plant))
    monkeypatch.setattr(runner, "SETTLED_STARTS", SettledStarts())  # none kept from earlier tests
    many = simulate_many(runs, threads=2)
    assert len(settles) == 2  # one per soil, not one per run
    again = simulate_many(runs[::-1], threads=1)  # a later batch (a sweep's next chunk) restores them
    assert len(settles) == 2
    for a, b in [*zip(many, alone), *zip(again[::-1], alone)]:
        assert list(a.table.columns) == list(b.table.columns)
        assert a.table.to_numpy(float).tobytes() == b.table.to_numpy(float).tobytes()
        assert a.qpos.tobytes() == b.qpos.tobytes() and a.qvel.tobytes() == b.qvel.tobytes()
        np.testing.assert_array_equal(a.status, b.status)
        assert [(e.kind, e.t, e.detail) for e in a.events] == [(e.kind, e.t, e.detail) for e in b.events]
