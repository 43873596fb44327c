"""Settled starts shared by plants that settle alike (`agro_mj.plants.settled_starts`).

Reference: the same plant settled by itself (`TyreSoilPlant.reset` without shared starts):
a restored start must equal it bit for bit, in every array the compiled loops read and in
MjData (the multibody plant) or the analytic plant's own state, and so must the steps that
follow, on a fresh plant and on one that ran before (its later resets restore too); a plant
that differs in anything its settle depends on must miss the shared starts and settle itself.
"""

import copy
import dataclasses
import inspect

import mujoco
import numpy as np
import pytest

from agro_mj.physics.drivetrain import MODE_DRIVE
from agro_mj.plants.base import TyreSoilPlant
from agro_mj.plants.settled_starts import SettledStarts
from agro_mj.run.description import describe, plant_class
from loop_arrays import loop_arrays

START = (0.3, -0.2, 0.1)


def new_plant(starts=None, **kwargs):
    run = describe("straight", duration=0.1, **{"soil": "sandy_loam", "model": "multibody", **kwargs})
    plant = plant_class(run.model)(run.vehicle, run.terrain, run.soil_map, dt=run.dt, **run.plant_kwargs())
    plant.settled_starts = starts
    return plant



def mjdata_state(plant) -> np.ndarray:
    """MuJoCo's full physics state of the plant, the solver's warm start included."""
    m, d = plant.model, plant.data
    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    state = np.empty(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, state, spec)
    return state


def assert_same_bits(a, b):
    arrays_a, arrays_b = list(loop_arrays(tuple(a.loop_args()))), list(loop_arrays(tuple(b.loop_args())))
    assert len(arrays_a) == len(arrays_b)
    for x, y in zip(arrays_a, arrays_b):
        assert x.dtype == y.dtype and x.shape == y.shape
        assert x.tobytes() == y.tobytes()
    if a.name == "multibody":
        assert mjdata_state(a).tobytes() == mjdata_state(b).tobytes()
        assert a.model.eq_data.tobytes() == b.model.eq_data.tobytes()
    else:
        for x, y in zip(a._mechanics_arrays(), b._mechanics_arrays(), strict=True):
            assert x.tobytes() == y.tobytes()
    assert (a.settle_time, a.start_equilibrium, a.settle_fault) == (b.settle_time, b.start_equilibrium, b.settle_fault)


@pytest.mark.parametrize("model", ["multibody", "analytic"])
def test_a_restored_start_equals_the_plants_own_settle_bit_for_bit_and_so_do_its_steps(model):
    fresh = new_plant(model=model)
    fresh.reset(*START, 1.5)
    assert fresh.settle_time > 0.0  # the reference really settled (on sandy loam: sinkage, shear)
    starts = SettledStarts()
    first = new_plant(starts, model=model)
    first.reset(*START, 3.0)  # another speed: set after the settle, not part of the key
    restored = new_plant(starts, model=model)
    views = [a.ctypes.data for a in loop_arrays(tuple(restored.loop_args()))]
    restored.reset(*START, 1.5)
    assert (starts.misses, starts.hits, len(starts)) == (1, 1, 1)
    assert [a.ctypes.data for a in loop_arrays(tuple(restored.loop_args()))] == views  # the loop's views stay valid
    assert_same_bits(restored, fresh)
    for plant in (fresh, restored):
        for _ in range(5):
            assert plant.advance(10, 0.1, 1.5, MODE_DRIVE) == 10
    assert_same_bits(restored, fresh)
    assert restored.observe().tobytes() == fresh.observe().tobytes()


@pytest.mark.parametrize("change", [
    {"soil": "hard"}, {"dt": 5e-4}, {"tyre_pressure": 3.0e5}, {"wind_x": 1.0}, {"soil_model": "uniform"},
    {"plant_options": {"camber": False}}, {"plant_options": {"speed_control": "wheel"}},
    {"resistances": False}, {"slip_point": "centre"},
])
def test_a_plant_that_differs_in_what_its_settle_depends_on_misses(change):
    starts = SettledStarts()
    new_plant(starts).reset(*START)
    other = new_plant(starts, **change)
    other.reset(*START)
    assert (starts.misses, starts.hits, len(starts)) == (2, 0, 2)
    same = new_plant(starts, **change)
    same.reset(*START)
    assert starts.hits == 1


@pytest.mark.parametrize("model", ["multibody", "analytic"])
def test_a_used_plant_settles_as_a_fresh_one_and_its_later_resets_restore(model):
    """A reset after a run (commands, another start) settles to the bits of a fresh plant's
    first reset, so a later reset may restore the shared start: it equals both."""
    fresh = new_plant(model=model)
    fresh.reset(*START, 1.5)
    for starts in (None, SettledStarts()):
        used = new_plant(starts, model=model)
        used.reset(*START, 1.5)
        assert used.advance(300, 0.2, 2.0, MODE_DRIVE) == 300
        used.reset(0.1, 0.4, -0.3, 0.5)
        assert used.advance(200, -0.1, 1.0, MODE_DRIVE) == 200
        used.reset(*START, 1.5)
        if starts is not None:
            assert (starts.misses, starts.hits) == (2, 1)
        assert_same_bits(used, fresh)
        for plant in (fresh, used):
            assert plant.advance(50, 0.1, 1.5, MODE_DRIVE) == 50
        assert_same_bits(used, fresh)
        fresh.reset(*START, 1.5)


def test_another_start_pose_or_another_vehicle_object_misses():
    starts = SettledStarts()
    new_plant(starts).reset(*START)
    for start in ((0.3, -0.2, -0.1), (0.3, 0.0, 0.1), (-0.0, 0.0, 0.0), (0.0, 0.0, 0.0)):
        new_plant(starts).reset(*start)
    assert (starts.misses, starts.hits) == (5, 0)  # -0.0 is not 0.0: its rotations differ in sign bits
    run = describe("straight", duration=0.1, soil="sandy_loam")
    copy = dataclasses.replace(run.vehicle)  # equal values, another object: the key trusts only the same one
    plant = plant_class(run.model)(copy, run.terrain, run.soil_map, dt=run.dt, **run.plant_kwargs())
    plant.settled_starts = starts
    plant.reset(*START)
    assert (starts.misses, starts.hits) == (6, 0)


def test_ruts_and_edited_plants_always_settle_themselves():
    run = describe("straight", duration=0.1, soil="sandy_loam")
    kwargs = {**run.plant_kwargs(), "ruts": True}
    rutted = plant_class(run.model)(run.vehicle, run.terrain, run.soil_map, dt=run.dt, **kwargs)
    assert rutted.start_inputs is None  # its ground changes as it settles
    from agro_mj.run.stepper import RunStepper

    edited = RunStepper(dataclasses.replace(run, plant_edit=lambda plant: None), starts=SettledStarts())
    assert edited.plant.settled_starts is None
    assert RunStepper(run, starts=SettledStarts()).plant.settled_starts is not None


def test_the_key_holds_every_constructor_option():
    """A new option of the plants' constructor must be part of the key (or the test fails)."""
    own = {"self", "vehicle", "terrain", "soil_map", "dt", "mechanics"}
    options = set(inspect.signature(TyreSoilPlant.__init__).parameters) - own
    kind, items = new_plant(plant_options={"camber": False}).start_inputs[-1]
    assert kind == "dict"
    assert {k for k, _ in items} == options | {"camber"}  # the multibody plant's own option given too


def test_another_tyre_or_compiled_model_object_misses(monkeypatch):
    """An edited .tir or MJCF is read afresh by its cache (another object): its plants must not
    restore a start settled on the old one."""
    from agro_mj.plants import multibody
    from agro_mj.tyre import MagicFormula

    starts = SettledStarts()
    new_plant(starts).reset(*START)
    real = MagicFormula.shared
    monkeypatch.setattr(MagicFormula, "shared", lambda path: MagicFormula.from_tir(path))  # a fresh read
    new_plant(starts).reset(*START)
    monkeypatch.setattr(MagicFormula, "shared", real)
    real_model = multibody.shared_model
    monkeypatch.setattr(multibody, "shared_model", lambda *a: copy.copy(real_model(*a)))  # a fresh compile
    new_plant(starts).reset(*START)
    assert (starts.misses, starts.hits) == (3, 0)


def test_the_oldest_start_is_dropped_beyond_the_capacity():
    starts = SettledStarts(capacity=2)
    for x in (0.0, 0.1, 0.2):
        new_plant(starts).reset(x, 0.0, 0.0)
    new_plant(starts).reset(0.2, 0.0, 0.0)
    new_plant(starts).reset(0.0, 0.0, 0.0)  # dropped: settles again
    assert (starts.misses, starts.hits, len(starts)) == (4, 1, 2)
