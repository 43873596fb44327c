"""The run API and CLI of the multibody plant: pinned columns, faults, events, bad input (issue 4)."""

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

import agro_mj
from agro_mj.physics import contact
from agro_mj.cli import main
from agro_mj.driver import Command
from agro_mj.run.result import COLUMNS
from agro_mj.scenarios import SCENARIOS, ScenarioParameterError, UnknownScenarioError
from agro_mj.terrain.presets import UnknownTerrainError
from agro_mj.terrain.soil import Soil, UnknownSoilError


def test_result_has_the_pinned_columns_in_order():
    r = agro_mj.simulate("dlc", duration=0.2)
    assert tuple(r.table.columns[: len(COLUMNS)]) == COLUMNS
    assert len(r.table) == 21  # 100 Hz rows, both ends
    assert r.qpos.shape == (21, 21)  # 7 free + 4 slides + 2 kingpins + 4 camber hinges + 4 spins
    assert np.isfinite(r.table[list(COLUMNS)].to_numpy()).all()


def test_every_scenario_runs_briefly():
    for name in SCENARIOS:
        r = agro_mj.simulate(name, duration=0.1)
        assert r.ok and len(r.table) == 11, name


def test_dlc_default_speed_gives_about_3_m_s2():
    """Issue 4: the default dlc's peak lateral acceleration is about 3 m/s^2 on hard ground
    (2.72 m/s^2 with the slips taken at the wheel centre; 3.65 with them at the contact
    centre and turn slip, issue 18: the closed loop swings wider without the roll damping the
    wheel-centre slips added, docs/comparison.md)."""
    r = agro_mj.simulate("dlc")
    assert 2.4 < np.abs(r["ay"]).max() < 3.75
    assert r.table.vx.iloc[-1] == pytest.approx(3.0, abs=0.1)


class _NanAfter:
    def __init__(self, t):
        self.t = t

    def __call__(self, obs):
        return Command(speed=math.nan if obs.t >= self.t else 1.0, steer=0.0)


def test_nan_command_stops_with_time_and_step_and_keeps_rows():
    with pytest.raises(agro_mj.SimulationError, match=r"non-finite command .* t=0\.3000 s, step 300") as info:
        agro_mj.simulate("straight", duration=1.0, driver=_NanAfter(0.3))
    partial = info.value.result
    assert partial.error is not None
    assert partial.table.t.iloc[-1] == pytest.approx(0.3)
    assert len(partial.table) == 31


def test_nan_state_names_time_step_and_wheel():
    from agro_mj.physics.drivetrain import MODE_DRIVE
    from agro_mj.plants.multibody import MultibodyPlant
    from agro_mj.vehicle import load
    from agro_mj.terrain.presets import load_terrain
    from agro_mj.terrain.soil import get_soil
    from agro_mj.terrain.soilmap import SoilMap

    plant = MultibodyPlant(load(), load_terrain("flat"), SoilMap.uniform(get_soil("hard")))
    plant.reset(speed=1.0)
    plant.cstate[2, contact.ST_U] = math.nan
    done = plant.advance(10, 0.0, 1.0, MODE_DRIVE)
    assert done == 0
    assert "wheel rl" in plant.fault and "t=" in plant.fault


def test_wheel_in_the_air_is_normal():
    """A wheel off the ground carries no force and raises no fault (Fz = 0 is normal)."""
    from agro_mj.physics.drivetrain import MODE_COAST
    from agro_mj.plants.multibody import MultibodyPlant
    from agro_mj.vehicle import load
    from agro_mj.terrain.presets import load_terrain
    from agro_mj.terrain.soil import get_soil
    from agro_mj.terrain.soilmap import SoilMap

    plant = MultibodyPlant(load(), load_terrain("flat"), SoilMap.uniform(get_soil("hard")))
    plant.reset()
    plant.data.qpos[2] += 0.2  # lift the robot: all wheels in the air
    assert plant.advance(50, 0.0, 0.0, MODE_COAST) == 50
    assert plant.fault is None


def test_bogged_down_is_an_event_not_a_crash():
    """A wheel sunk deeper than its radius (very soft mud) is reported as an event."""
    mud = Soil("mud", n=1.0, kc=1.0, kphi=2.0e4, c=100.0, phi=math.radians(5), K=0.03, k_unload=1e6)
    r = agro_mj.simulate("rest", soil=mud, duration=1.5)
    assert r.ok
    assert any(e.kind == "bogged_down" for e in r.events)
    assert r.table.sinkage_fl.max() > 0.135


def test_unknown_names_list_the_known_ones():
    with pytest.raises(UnknownScenarioError, match="dlc"):
        agro_mj.simulate("moon_landing")
    with pytest.raises(UnknownTerrainError, match="flat"):
        agro_mj.simulate("dlc", terrain="lunar_regolith")
    with pytest.raises(UnknownSoilError, match="sandy_loam"):
        agro_mj.simulate("dlc", soil="quicksand")
    with pytest.raises(ScenarioParameterError, match="slope_deg"):
        agro_mj.simulate("slope_hold", slope_degrees=3)
    with pytest.raises(ScenarioParameterError, match="not a number"):
        agro_mj.simulate("slope_hold", slope_deg="steep")


def test_ruts_second_pass_sinks_less():
    """Elastic-plastic soil (Wong): a later pass over the compacted track reloads the soil
    elastically first, so it sinks less than the first pass over virgin ground."""
    r = agro_mj.simulate("straight", soil="sandy_loam", duration=2.0, passes=2)
    sink = r.table.groupby("pass_index")[["sinkage_rl", "sinkage_rr"]].mean().mean(axis=1)
    assert sink[1] < 0.9 * sink[0]
    assert any(e.kind == "pass_end" for e in r.events)


def test_cli_run_writes_table_and_sidecar(tmp_path):
    out = tmp_path / "run.csv"
    res = CliRunner().invoke(main, ["run", "dlc", "--duration", "0.3", "--out", str(out), "--set", "run_in=2"])
    assert res.exit_code == 0, res.output
    assert "dlc on multibody" in res.output
    header = out.read_text().splitlines()[0].split(",")
    assert tuple(header[: len(COLUMNS)]) == COLUMNS
    side = json.loads(out.with_suffix(".json").read_text())
    assert side["scenario"] == "dlc" and side["error"] is None


def test_cli_run_parquet(tmp_path):
    import pandas as pd

    out = tmp_path / "run.parquet"
    res = CliRunner().invoke(main, ["run", "coast_down", "--duration", "0.2", "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert len(pd.read_parquet(out)) == 21


def test_cli_errors_are_clear():
    runner = CliRunner()
    res = runner.invoke(main, ["run", "dlc", "--set", "nonsense"])
    assert res.exit_code != 0 and "is not key=value" in res.output
    res = runner.invoke(main, ["run", "dlc", "--soil", "quicksand"])
    assert res.exit_code != 0 and "known" in res.output and "Traceback" not in res.output
    res = runner.invoke(main, ["run", "dlc", "--out", "x.txt"])
    assert res.exit_code != 0 and ".csv or .parquet" in res.output


def test_cli_lists_and_help():
    runner = CliRunner()
    res = runner.invoke(main, ["run", "--list"])
    assert res.exit_code == 0 and "slope_deg" in res.output and "dlc" in res.output
    res = runner.invoke(main, ["--help"])
    for command in ("run", "vehicle", "terrain", "bench"):
        assert command in res.output
    for command in (["run"], ["vehicle", "show"], ["bench"], ["terrain"]):
        assert runner.invoke(main, command + ["--help"]).exit_code == 0


def test_cli_vehicle_show_prints_paper_mass_and_wheelbase():
    res = CliRunner().invoke(main, ["vehicle", "show", "hunter_se_paper"])
    assert res.exit_code == 0
    assert "100.000  kg" in res.output and "0.890  m" in res.output
    res = CliRunner().invoke(main, ["vehicle", "show", "tractor"])
    assert res.exit_code != 0 and "hunter_se" in res.output


def test_bench_estimators_on_fixed_times():
    """`best` is the smallest time; `ratio` the median of the within-round ratios, so one slow
    round (the third: the machine loaded) moves neither."""
    from agro_mj.bench.timing import best, ratio

    times = {"bare": [1.0, 1.2, 3.0], "run": [4.0, 4.8, 6.0]}
    assert best(times, "bare") == 1.0
    assert ratio(times, "bare", "run") == pytest.approx(0.25)
    assert ratio(times, "run", "bare") == pytest.approx(4.0)


def test_bench_quick_json():
    res = CliRunner().invoke(main, ["bench", "--json", "--quick"])
    assert res.exit_code == 0, res.output
    figures = json.loads(res.output[res.output.index("{"):])
    for key in ("mj_step_us", "full_step_us", "overhead_ratio", "dlc_rtf_multibody", "bare_loop_rtf", "run_efficiency",
                "dlc_rtf_analytic", "dlc_rtf_mujoco_contact", "build_ms", "terrain_ms", "terrain_query_ns",
                "play_s_per_sim_s", "sweep_runs_per_min_2", "contact_4wheel_hard_us", "mf_forces_ns",
                "mf_forces_no_turn_slip_ns", "slip_state_ns", "atan_ns", "physics_floor_ratio", "sweep_efficiency_1",
                "sweep_efficiency_2", "vector_env_steps_per_s", "vector_env_steps_per_s_multibody",
                "vector_env_scaling_2", "prange_scaling_2", "vector_env_physics_scaling_2"):
        assert figures[key] > 0, key
    # resets restore their settled starts: 10-step episodes cost about 1.1-1.3x the steps alone
    # (settling each reset, 7 ms a robot, made them 5-9x); the bound leaves a loaded machine's noise
    assert figures["vector_env_reset_overhead"] < 2.0 and figures["vector_env_reset_overhead_multibody"] < 2.0
    # A whole run steps the same model as the bare loop plus its tyres, soil and logging, so
    # neither estimator of its efficiency (median of per-round ratios; ratio of best times) can
    # exceed 1 beyond timing noise; a unit slip between the run's and the loop's simulated time
    # (s against ms, or chunks against steps) moves them by 10x or more. The two estimators are
    # not compared with each other: on a loaded machine they differ by 1.5x (CI, stop 33).
    for efficiency in (figures["run_efficiency"], figures["dlc_rtf_multibody"] / figures["bare_loop_rtf"]):
        assert 0.02 < efficiency < 1.3
    assert len(figures["machine"]["load_average_before"]) == 3


# --------------------------------------------------------------------------- run description


def test_describe_resolves_the_scenario_defaults_once():
    import dataclasses

    from agro_mj.run.description import describe

    dlc = describe("dlc", soil="sandy_loam")
    assert (dlc.speed, dlc.speed0, dlc.duration, dlc.terrain_name, dlc.soil) == (3.0, 3.0, 10.0, "flat", "sandy_loam")
    assert dlc.start == (-3.0, 0.0, 0.0) and dlc.substeps == 10 and dlc.rows == 1000
    straight = describe("straight", passes="2", duration="1.5")  # strings, as --set gives them
    assert straight.speed == straight.vehicle.drive.max_speed and straight.speed0 == 0.0
    assert (straight.passes, straight.ruts, straight.duration, straight.soil) == (2, True, 1.5, "sandy_loam")
    assert describe("slope_hold", slope_deg=5).terrain_args == {"deg": 5.0}
    with pytest.raises(dataclasses.FrozenInstanceError):
        dlc.speed = 1.0
    doc = json.loads(json.dumps(dlc.to_json()))  # serialisable as it is
    assert doc["speed"] == 3.0 and doc["duration"] == 10.0
    assert doc["soil"] == "sandy_loam" and doc["model"] == "multibody"
    assert doc["driver"] == "PurePursuit" and doc["tyre_pressure"] is None


def test_simulate_runs_a_description_as_it_is():
    from agro_mj.run.description import describe

    run = describe("dlc", duration=0.3, speed=2.0)
    a, b = agro_mj.simulate(run), agro_mj.simulate("dlc", duration=0.3, speed=2.0)
    assert a.table.equals(b.table)  # the same run: a fresh driver each time
    assert a.meta["run"] == run.to_json() and a.meta["terrain"] == "flat"
    for bad in ({"speed": 1.0}, {"plant_options": {}}, {"dt": 2e-3}, {"model": "analytic"}, {"run_in": 2}):
        with pytest.raises(ValueError, match="part of the description"):
            agro_mj.simulate(run, **bad)
    edited = []
    agro_mj.simulate(run.for_plant("analytic", plant_edit=lambda plant: edited.append(plant.name)).with_dt(5e-4))
    assert edited == ["analytic"]  # the hook sees each new plant before the run
    analytic = run.for_plant("analytic", {"integrator": "rk45"})
    assert analytic.terrain is run.terrain and dict(analytic.plant_options) == {"integrator": "rk45"}
    assert dict(analytic.for_plant("multibody").plant_options) == {}


def test_bad_run_values_are_refused_before_any_work():
    from agro_mj.run.description import describe

    with pytest.raises(ValueError, match="plant option 'integrator' is not an option of the multibody plant"):
        describe("dlc", plant_options={"integrator": "rk45"})
    with pytest.raises(ValueError, match=r"'wind' .* run value"):
        describe("dlc", model="analytic", plant_options={"wind": (1, 0, 0)})
    with pytest.raises(ValueError, match="output_rate = 30 Hz: must divide"):
        describe("dlc", output_rate=30)
    with pytest.raises(ScenarioParameterError, match=r"tyre_pressure.*PRESMIN..PRESMAX = 200000..400000 Pa"):
        agro_mj.simulate("rest", tyre_pressure=5e5)
    with pytest.raises(ScenarioParameterError, match=r"tyre_pressure.*not a number"):
        describe("rest", tyre_pressure="high")


def test_tyre_pressure_reaches_both_plants_vertical_stiffness():
    """MF 6.1 (Eq. 20): Fz = (Q_FZ1 x + Q_FZ2 x^2)(1 + PFZ1 dpi) Fz0 with x = rho/R0 at rest,
    dpi = (p - NOMPRES)/NOMPRES. Parked on hard ground the wheel loads are the same at any
    pressure, so each tyre's deflection (and the chassis height) changes by the difference of
    the two roots of that quadratic."""
    from agro_mj.tyre import MagicFormula
    from agro_mj.tyre import params as tp
    from agro_mj.vehicle import load

    P = MagicFormula.from_tir(load().tyre_path).packed
    q1, q2, fz0, r0 = P[tp.I_DRV_QFZ1], P[tp.I_Q_FZ2], P[tp.I_FNOMIN], P[tp.I_UNLOADED_RADIUS]

    def rho(fz, p):
        c = fz / (fz0 * (1.0 + P[tp.I_PFZ1] * (p - P[tp.I_NOMPRES]) / P[tp.I_NOMPRES]))
        return r0 * (-q1 + math.sqrt(q1 * q1 + 4.0 * q2 * c)) / (2.0 * q2)

    for model in ("multibody", "analytic"):
        runs = {p: agro_mj.simulate("rest", model=model, duration=1.5, tyre_pressure=p, soil="hard")
                for p in (2.0e5, 4.0e5)}
        last = {p: r.table.iloc[-1] for p, r in runs.items()}
        fz = [last[2.0e5][f"fz_{w}"] for w in ("fl", "fr", "rl", "rr")]
        expected = np.mean([rho(f, 2.0e5) - rho(f, 4.0e5) for f in fz])
        assert expected > 1e-4  # a measurable change (PFZ1 = 0.88)
        assert last[4.0e5].z - last[2.0e5].z == pytest.approx(expected, rel=0.1), model
