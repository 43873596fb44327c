"""Plants reused between batched runs (`agro_mj.batch.plant_pool`, `agro_mj.plants.fresh_state`).

References: a newly built plant of the same run, compared attribute by attribute, recursively
(every array by its bits: the bundles the compiled loops read, the sensor tap, all of MjData
and of the plant's model copy; every Python value), and each run simulated alone by
`agro_mj.simulate` on its own new plant: a run on a reused plant must give the same bits.
"""

import dataclasses

import mujoco
import numpy as np
import pytest

import agro_mj
from agro_mj.batch import runner, simulate_many
from agro_mj.batch.plant_pool import PlantPool
from agro_mj.plants.settled_starts import SettledStarts
from agro_mj.run.description import describe
from agro_mj.run.stepper import RunStepper
from loop_arrays import loop_arrays

SHARED = (agro_mj.vehicle.Vehicle,)


def mj_arrays(obj) -> dict:
    """Every array of an MjData or MjModel, by name."""
    out = {}
    for name in dir(obj):
        if name.startswith("_"):
            continue
        try:
            value = getattr(obj, name)
        except Exception:  # an attribute MuJoCo does not expose here
            continue
        if isinstance(value, np.ndarray):
            out[name] = value
    return out


def differences(a, b, where: str = "plant", seen=None) -> list[str]:
    """Where ``a`` and ``b`` differ: arrays by dtype, shape and bits; MjData and MjModel by all
    their arrays; tuples, lists and dicts item by item; our objects by their attributes; the
    rest by ==."""
    seen = set() if seen is None else seen
    if (id(a), id(b)) in seen:
        return []
    seen.add((id(a), id(b)))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        same = (isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and a.dtype == b.dtype
                and a.shape == b.shape and np.ascontiguousarray(a).tobytes() == np.ascontiguousarray(b).tobytes())
        return [] if same else [where]
    if isinstance(a, (mujoco.MjData, mujoco.MjModel)):
        xa, xb = mj_arrays(a), mj_arrays(b)
        if set(xa) != set(xb):
            return [where + ": array names"]
        return [d for k in xa for d in differences(xa[k], xb[k], f"{where}.{k}", seen)]
    if type(a) is not type(b):
        return [f"{where}: {type(a).__name__} vs {type(b).__name__}"]
    if isinstance(a, (tuple, list)):
        if len(a) != len(b):
            return [where + ": length"]
        return [d for j, (x, y) in enumerate(zip(a, b)) for d in differences(x, y, f"{where}[{j}]", seen)]
    if isinstance(a, dict):
        extra = [f"{where}: keys {sorted(set(a) ^ set(b), key=str)}"] if set(a) != set(b) else []
        return extra + [d for k in a if k in b for d in differences(a[k], b[k], f"{where}[{k!r}]", seen)]
    if type(a).__module__.startswith("agro_mj") and hasattr(a, "__dict__") and not isinstance(a, SHARED):
        return differences(vars(a), vars(b), where, seen)
    return [] if a is b or a == b else [where]


def used(pool, run):
    """A plant of ``pool`` that ran ``run``, then went back."""
    stepper = RunStepper(run, starts=SettledStarts(), plant=pool.take(run))
    while stepper.passes_left:
        stepper.start_pass()
        while stepper.pass_open:
            stepper.step_rows()
    assert stepper.result().error is None
    pool.give_back(stepper.plant)
    return stepper.plant


@pytest.mark.parametrize("model", ["multibody", "analytic"])
def test_a_reused_plant_equals_a_newly_built_one_in_every_attribute_and_array(model):
    run = describe("drawbar", duration=0.4, soil="sandy_loam", sensors=True, drawbar_N=300.0, drawbar_start=0.1,
                   model=model)
    pool = PlantPool()
    plant = used(pool, run)
    new = PlantPool().take(run)
    changed = differences(plant, new)  # the run really changed it: its mechanics, the tap, the contact state
    mechanics = "plant['data'].qpos" if model == "multibody" else "plant['X']"
    assert {mechanics, "plant['sensor_tap']['rows']", "plant['contact'][0]"} <= set(changed)
    reused = pool.take(run)
    assert reused is plant and (pool.built, pool.reused) == (1, 1)
    views = [a.ctypes.data for a in loop_arrays(tuple(reused.loop_args()))]
    assert "start_inputs" in vars(reused)  # its settled-start key, kept: the same inputs give the same key
    assert new.start_inputs == reused.start_inputs  # computed for the new plant too
    if model == "multibody":
        for p in (reused, new):  # the compiled loop's pointers: each plant's own model and MjData
            assert p._mj[:2] == (p.model._address, p.data._address)
        assert differences(reused, new) == ["plant['_mj'][0]", "plant['_mj'][1]"]
    else:
        assert differences(reused, new) == []
    assert [a.ctypes.data for a in loop_arrays(tuple(reused.loop_args()))] == views  # the loop's views stay valid
    assert reused.soil_map is run.soil_map



@pytest.mark.parametrize("model", ["multibody", "analytic"])
def test_runs_on_reused_plants_equal_each_run_alone_bit_for_bit(monkeypatch, model):
    monkeypatch.setattr(runner, "PLANTS", PlantPool())
    monkeypatch.setattr(runner, "SETTLED_STARTS", SettledStarts())
    first = [describe("straight", soil=soil, speed=speed, duration=0.3, model=model) for soil in ("hard", "sandy_loam")
             for speed in (0.8, 1.6)]
    simulate_many(first, threads=2)
    assert (runner.PLANTS.built, runner.PLANTS.reused, len(runner.PLANTS)) == (4, 0, 4)
    later = [describe("dlc", soil="sandy_loam", duration=0.4, sensors=True, model=model),
             describe("straight", soil="hard", speed=2.5, duration=0.3, model=model),
             describe("straight", soil="hard", speed=1.2, duration=0.3, passes=2, model=model),
             describe("straight", soil="hard", speed=1.2, duration=0.3, wind_x=2.0, model=model)]
    many = simulate_many(later, threads=2)
    assert (runner.PLANTS.built, runner.PLANTS.reused) == (6, 2)  # ruts and the wind: other plants
    for a, run in zip(many, later):
        b = agro_mj.simulate(run)
        assert a.table.to_numpy(float).tobytes() == b.table.to_numpy(float).tobytes()
        assert a.qpos.tobytes() == b.qpos.tobytes() and a.qvel.tobytes() == b.qvel.tobytes()
        assert a.status.tobytes() == b.status.tobytes()
        assert [(e.kind, e.t, e.detail) for e in a.events] == [(e.kind, e.t, e.detail) for e in b.events]
        assert a.meta == b.meta
        assert set(a.sensors) == set(b.sensors)
        for name in a.sensors:
            assert a.sensors[name].to_numpy(float).tobytes() == b.sensors[name].to_numpy(float).tobytes()


@pytest.mark.parametrize("change", [
    {"soil": "hard"}, {"dt": 5e-4}, {"tyre_pressure": 3.0e5}, {"plant_options": {"camber": False}},
    {"resistances": False}, {"model": "analytic"}, {"ruts": True},
])
def test_a_run_that_would_build_another_plant_gets_a_new_one(change):
    pool = PlantPool()
    run = describe("straight", duration=0.1, soil="sandy_loam")
    plant = pool.take(run)
    pool.give_back(plant)
    other = describe("straight", duration=0.1, **{"soil": "sandy_loam", **change})
    assert pool.take(other) is not plant
    assert pool.take(run) is plant


def test_another_vehicle_object_an_edited_plant_or_a_faulted_run_never_share_a_plant(monkeypatch):
    pool = PlantPool()
    run = describe("straight", duration=0.1)
    plant = pool.take(run)
    pool.give_back(plant)
    pool.give_back(plant)  # twice: kept once
    assert len(pool) == 1
    assert pool.take(dataclasses.replace(run, vehicle=dataclasses.replace(run.vehicle))) is not plant
    assert pool.take(dataclasses.replace(run, plant_edit=lambda p: None)) is not plant
    assert len(pool) == 1
    monkeypatch.setattr(runner, "PLANTS", pool)
    bad = {"scenario": "straight", "duration": 0.1,
           "driver": lambda obs: agro_mj.driver.Command(float("nan"), 0.0)}
    result = simulate_many([bad])[0]
    assert result.error
    assert len(pool) == 0  # the faulted run's plant (the idle one it took) is not given back


def test_the_pool_keeps_at_most_its_capacity():
    pool = PlantPool(capacity=2)
    runs = [describe("straight", duration=0.1, soil=soil) for soil in ("hard", "sandy_loam", "dry_sand")]
    plants = [pool.take(run) for run in runs]
    for plant in plants:
        pool.give_back(plant)
    assert len(pool) == 2
    assert pool.take(runs[0]) is not plants[0]  # the oldest went first
    assert pool.take(runs[2]) is plants[2]
