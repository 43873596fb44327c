"""The compiled run loop (issue 13): the same rows as the Python row loop, in a handful of calls;
models, terrains and vehicles built once per process; the built-in drivers' kernels."""

import math

import mujoco
import numpy as np
import pytest

import agro_mj
from agro_mj import driver as D
from agro_mj.plants import mujoco_model
from agro_mj.run import loop
from agro_mj.run.description import describe
from agro_mj.run.simulation import SimulationError, make_plant


class PythonDriver:
    """A custom driver: the slower Python path, here wrapping a built-in one."""

    def __init__(self, inner):
        self.inner = inner

    def __call__(self, obs):
        return self.inner(obs)


def _both_paths(run):
    compiled = agro_mj.simulate(run)
    python = agro_mj.simulate(run, driver=PythonDriver(run.new_driver()))
    assert compiled.meta["compiled_loop"] and not python.meta["compiled_loop"]
    return compiled, python


def _assert_same(a, b):
    assert list(a.table.columns) == list(b.table.columns) and len(a.table) == len(b.table)
    np.testing.assert_allclose(a.table.to_numpy(float), b.table.to_numpy(float), rtol=0, atol=1e-9)
    np.testing.assert_allclose(a.qpos, b.qpos, rtol=0, atol=1e-9)
    np.testing.assert_allclose(a.qvel, b.qvel, rtol=0, atol=1e-9)
    assert np.abs(a.qvel).max() > 0
    np.testing.assert_array_equal(a.status, b.status)
    np.testing.assert_array_equal(a.mujoco_warnings, b.mujoco_warnings)
    assert [(e.kind, e.detail) for e in a.events] == [(e.kind, e.detail) for e in b.events]
    np.testing.assert_allclose([e.t for e in a.events], [e.t for e in b.events], atol=1e-9)


@pytest.mark.parametrize("kwargs", [
    dict(scenario="dlc", model="multibody", duration=1.5),  # pure pursuit + speed loop
    dict(scenario="dlc", model="analytic", soil="sandy_loam", duration=1.5),
    dict(scenario="step_steer", model="multibody", duration=1.5),  # schedule
    dict(scenario="coast_down", model="analytic", duration=1.0),  # schedule, coasting
    dict(scenario="slope_hold", model="multibody", duration=0.5),  # schedule, brakes
    dict(scenario="circle", model="analytic", duration=1.0),  # a speed ramp
    dict(scenario="straight", model="multibody", duration=0.5, passes=2),  # ruts synced into MuJoCo
])
def test_compiled_and_python_paths_give_the_same_rows(kwargs):
    _assert_same(*_both_paths(describe(**kwargs)))


def test_replay_driver_on_both_paths():
    ref = agro_mj.simulate("dlc", duration=1.0)
    t = ref.table
    replay = D.Replay(t["t"].to_numpy(), t["speed_cmd"].to_numpy(), t["steer_cmd"].to_numpy(), t["mode"].to_numpy())
    run = describe("dlc", model="analytic", duration=1.0)
    compiled = agro_mj.simulate(run, driver=replay)
    python = agro_mj.simulate(run, driver=PythonDriver(replay))
    _assert_same(compiled, python)
    np.testing.assert_array_equal(compiled["steer_cmd"], t["steer_cmd"].to_numpy())


def test_ruts_reach_the_mujoco_heightfield_on_the_compiled_path():
    run = describe("straight", duration=1.0, passes=2)
    plant = make_plant("multibody", run.vehicle, run.terrain, run.soil_map, run.dt, **run.plant_kwargs())
    bundle = loop.compiled_driver(plant, run.new_driver())
    plant.reset(*run.start, run.speed0)
    before = plant.model.hfield_data.copy()
    n = run.rows + 1
    log, poses, rates = np.zeros((n, loop.N_LOG)), np.zeros((n, plant.model.nq)), np.zeros((n, plant.model.nv))
    status, warnings = np.zeros((n, 4), dtype=np.int64), np.zeros((n, 7), dtype=np.int64)
    loop.run_rows(plant, bundle, 0, n, run.rows, run.output_rate, run.substeps, 0.0, 0.0, 0, 0, log, poses, rates,
                  status, warnings)
    hid = plant.hfield_id
    m = plant.model
    data = m.hfield_data[m.hfield_adr[hid]:m.hfield_adr[hid] + plant.hf.heights.size].reshape(plant.hf.shape)
    geom = int(np.flatnonzero(m.geom_dataid == hid)[0])
    expected = np.clip((plant.hf.heights - m.geom_pos[geom, 2]) / m.hfield_size[hid, 2], 0.0, 1.0)
    rutted = plant.ruts.depth > 0
    assert rutted.sum() > 10  # the wheels left ruts ...
    assert np.all(data[rutted] != before.reshape(plant.hf.shape)[rutted])  # ... and MuJoCo's ground has them
    np.testing.assert_array_equal(data, expected.astype(np.float32))


def test_a_run_is_a_handful_of_compiled_calls(monkeypatch):
    calls = []
    original = loop.plant_rows

    def counting(*args):
        calls.append(args[0])
        return original(*args)

    monkeypatch.setattr(loop, "plant_rows", counting)
    agro_mj.simulate("straight", duration=2.0, passes=2)
    assert len(calls) == 2  # one call per pass
    calls.clear()
    agro_mj.simulate("dlc", duration=2.0, progress=True)
    assert len(calls) == 3  # with a progress bar: one per simulated second (rows 0-99, 100-199, 200)


def test_non_finite_command_stops_both_paths_alike():
    sched = D.Schedule(np.array([0.0, 0.25, 0.2501, 1e9]), np.full(4, 2.0), np.array([0.0, 0.0, math.nan, math.nan]))
    errors = []
    for driver in (sched, PythonDriver(sched)):
        with pytest.raises(SimulationError, match="non-finite command") as info:
            agro_mj.simulate("step_steer", duration=1.0, driver=driver)
        errors.append(info.value)
    assert str(errors[0]) == str(errors[1])
    _assert_same(errors[0].result, errors[1].result)
    assert len(errors[0].result.table) == 27  # rows 0 .. 26 (t = 0.26 s, the first NaN command)


def test_status_log_records_bogged_wheels():
    from agro_mj.plants.layout import N_STATUS, PS_BOGGED
    from agro_mj.terrain.soil import Soil

    mud = Soil("mud", n=1.0, kc=1.0, kphi=2.0e4, c=100.0, phi=math.radians(5), K=0.03, k_unload=1e6)
    r = agro_mj.simulate("rest", soil=mud, duration=1.5)
    assert r.status.shape == (len(r.table), N_STATUS)
    rows = np.flatnonzero(r.status[:, PS_BOGGED])
    assert rows.size and r.status[rows[0], PS_BOGGED] == 0b1111  # all four wheels
    bogged = [e for e in r.events if e.kind == "bogged_down"]
    assert bogged[0].t == pytest.approx(r.t[rows[0] + 1], abs=1e-12)  # at the end of that row's period
    assert r.status[-1].tolist() == [0] * N_STATUS  # the last row has no steps after it


def _nan_damping(plant):
    """A plant edit that makes MuJoCo's state NaN from the first step (a bad damping)."""
    plant.model.dof_damping[6] = math.nan


def test_a_mujoco_warning_stops_both_paths_alike():
    """MuJoCo resets its data on a NaN state and records a warning (a NaN position: with the
    camber hinges' equalities the constraint solver carries the NaN acceleration into the
    integrated qpos): the compiled loop stops at that row as the Python loop does (the plant's
    check names it), and the counts are in the row's warning log."""
    import mujoco

    run = describe("dlc", duration=0.5, plant_edit=_nan_damping)
    errors = []
    for driver in (None, PythonDriver(run.new_driver())):
        with pytest.raises(SimulationError, match="MuJoCo warning BADQPOS") as info:
            agro_mj.simulate(run, driver=driver)
        errors.append(info.value)
    assert errors[0].result.meta["compiled_loop"] and not errors[1].result.meta["compiled_loop"]
    assert str(errors[0]) == str(errors[1])
    _assert_same(errors[0].result, errors[1].result)
    assert errors[0].result.mujoco_warnings[-1, int(mujoco.mjtWarning.mjWARN_BADQPOS)] >= 1
    calm = agro_mj.simulate("slope_hold", duration=0.1)
    assert not calm.mujoco_warnings.any() and calm.mujoco_warnings.shape == (len(calm.table), 7)
    assert not agro_mj.simulate("rest", model="analytic", duration=0.1).mujoco_warnings.any()


# --------------------------------------------------------------------------- drivers


def test_interp_kernel_is_numpy_interp():
    rng = np.random.default_rng(3)
    xp = np.sort(rng.uniform(-5, 5, 12))
    fp = rng.normal(size=12)
    table = np.ascontiguousarray(np.column_stack([xp, fp]))
    for x in np.concatenate([rng.uniform(-7, 7, 500), xp]):
        assert D._interp(table, 0, 1, x) == np.interp(x, xp, fp)


def test_speed_profile_and_pure_pursuit_with_a_callable_profile_agree():
    run = describe("dlc", duration=1.0)
    follower = run.new_driver()
    as_lambda = D.PurePursuit(follower.path, follower.wheelbase, lambda t: run.speed, follower.max_steer,
                              follower.lookahead_min, follower.lookahead_gain, D.SpeedController(v_max=4.8))
    assert D.SpeedProfile.constant(2.5)(7.0) == 2.5
    assert D.SpeedProfile(np.array([0.0, 4.0]), np.array([1.0, 3.0]))(1.0) == pytest.approx(1.5, abs=1e-15)
    a = agro_mj.simulate(run)
    b = agro_mj.simulate(run, driver=as_lambda)  # not packable: the Python path
    assert not b.meta["compiled_loop"]
    _assert_same(a, b)


def test_speed_profile_refuses_bad_tables():
    with pytest.raises(ValueError, match="increase"):
        D.SpeedProfile(np.array([1.0, 0.0]), np.array([1.0, 1.0]))
    with pytest.raises(ValueError, match="finite"):
        D.SpeedProfile(np.array([0.0]), np.array([math.nan]))


# --------------------------------------------------------------------------- built once


def test_physics_model_compiled_once_and_copied():
    run = describe("dlc", terrain="furrows")
    before = mujoco_model.COMPILES["count"]
    a = make_plant("multibody", run.vehicle, run.terrain, run.soil_map, 1e-3)
    b = make_plant("multibody", run.vehicle, run.terrain, run.soil_map, 2e-3)
    assert mujoco_model.COMPILES["count"] <= before + 1
    assert a.model is not b.model and a.model.opt.timestep == 1e-3 and b.model.opt.timestep == 2e-3
    c = make_plant("multibody", run.vehicle, run.terrain, run.soil_map, 1e-3)
    assert mujoco_model.COMPILES["count"] <= before + 1
    np.testing.assert_array_equal(a.model.hfield_data, c.model.hfield_data)


def test_physics_model_has_no_visuals_and_the_same_mechanics():
    run = describe("dlc")
    physics = mujoco_model.shared_model(run.vehicle, run.terrain)
    render = mujoco_model.build_model(run.vehicle, run.terrain)
    assert physics.ntex == 0 and physics.nmesh == 0
    assert render.ntex > 0 and render.nmesh > 0
    for field in ("body_mass", "body_inertia", "body_ipos", "jnt_range", "dof_damping", "actuator_gainprm"):
        np.testing.assert_array_equal(getattr(physics, field), getattr(render, field))


def test_terrains_and_vehicles_are_built_once():
    from agro_mj.vehicle import load
    from agro_mj.terrain.presets import load_terrain

    assert load_terrain("iso_c") is load_terrain("iso_c")
    assert load_terrain("iso_c", seed=3) is not load_terrain("iso_c", seed=4)
    assert load_terrain("slope_10", deg=5.0) is load_terrain("slope_10", deg=5.0)
    assert load("hunter_se_paper") is load("hunter_se_paper")


def test_disable_flags_view_is_the_model_option():
    from agro_mj.plants.libmujoco import disable_flags

    model = mujoco.MjModel.from_xml_string("<mujoco><worldbody><body><freejoint/><geom size='.1'/></body>"
                                           "</worldbody></mujoco>")
    view = disable_flags(model)
    view[0] = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
    assert model.opt.disableflags == int(mujoco.mjtDisableBit.mjDSBL_SENSOR)


def test_mujoco_timer_is_restored():
    from agro_mj.plants.libmujoco import _TIMER, mujoco_timer_off

    saved = _TIMER.value
    with mujoco_timer_off():
        assert _TIMER.value is None
    assert _TIMER.value == saved


@pytest.mark.parametrize("model, options", [("multibody", {}), ("analytic", {}), ("analytic", {"integrator": "rk45"})])
def test_every_compiled_plant_hands_the_loop_one_named_shape(model, options):
    from agro_mj.plants.loop_contract import LoopArgs, plant_advance

    run = describe("straight", model=model, duration=0.1, passes=2 if model == "multibody" else 1)
    plant = make_plant(model, run.vehicle, run.terrain, run.soil_map, run.dt, **run.plant_kwargs(), **options)
    args = plant.loop_args()
    if options:  # the ODE integrators run in Python: no compiled kernels to hand over
        assert args is None and loop.compiled_driver(plant, run.new_driver()) is None
        return
    assert type(args) is LoopArgs and args._fields == LoopArgs._fields
    # the loop's arrays are the plant's own, so what the loop writes the plant reads
    assert args.cmd is plant.cmd and args.status is plant.status and args.warnings is plant.warnings
    assert args.obs is plant.observe()
    plant.reset(*run.start, run.speed0)
    np.testing.assert_array_equal(args.qpos, plant.qpos())
    assert (args.sync is not None) == (model == "multibody")  # ruts on: the multibody ground follows them
    with pytest.raises(TypeError, match="compiled"):
        plant_advance(1, args.kernel)


def test_a_multibody_plant_hands_the_loop_one_type_whether_its_ruts_are_synced_or_not():
    """numba compiles the loop (and a batch's) once per argument type: ruts on soft soil (the
    heightfield follows them), ruts off, hard flat ground (no heightfield) give one type; only
    the first has heights to copy."""
    from numba import typeof

    types, heights = [], []
    for scenario, options in (("straight", {"ruts": True}), ("straight", {"ruts": False}), ("dlc", {})):
        run = describe(scenario, model="multibody", duration=0.1, **options)
        plant = make_plant("multibody", run.vehicle, run.terrain, run.soil_map, run.dt, **run.plant_kwargs())
        args = plant.loop_args()
        types.append(typeof(args))
        heights.append(args.sync.heights.size)
    assert types[0] == types[1] == types[2]
    assert heights[0] > 0 and heights[1] == heights[2] == 0
