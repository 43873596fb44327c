"""Sweeps: grid parsing, expansion, summary files, failures, resume (also after SIGKILL),
a real Dask LocalCluster and the CLI. Runs are tiny (straight 0.3-0.5 s, rest)."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pandas as pd
import pytest

from agro_mj.constants import WHEELS
from agro_mj.sweep import load_run, sweep
from agro_mj.sweep.grid import GridError, expand, parse_grid, run_id
from agro_mj.sweep.metrics import METRICS, run_metrics
from resumed_runs import assert_resumed, mtimes

COLUMNS = ["run_id", "scenario", "model", *METRICS, "success", "reason", "series", "wall_s"]


# --------------------------------------------------------------------------- grid


def test_parse_grid_lists_ranges_and_types():
    grid = parse_grid(["soil=dry_sand,sandy_loam", "speed=1,2.5,3", "seed=0..9"])
    assert grid == {"soil": ["dry_sand", "sandy_loam"], "speed": [1, 2.5, 3], "seed": list(range(10))}
    assert [type(v) for v in grid["speed"]] == [int, float, int]
    assert parse_grid("seed=-2..0,5 dt=1e-3 ruts=true") == {"seed": [-2, -1, 0, 5], "dt": [1e-3], "ruts": ["true"]}
    assert math.isnan(parse_grid(["speed=nan"])["speed"][0])
    assert parse_grid(["terrain=../maps/a.png"]) == {"terrain": ["../maps/a.png"]}  # a path, not a range
    assert parse_grid([]) == {}


@pytest.mark.parametrize("tokens, match", [
    (["speed"], "'speed': expected key=value"),
    (["=1"], "'=1'"),
    (["2x=1"], "'2x' is not a parameter name"),
    (["speed="], "'speed=': empty value"),
    (["speed=1,,2"], "'speed=1,,2': empty value"),
    (["seed=9..0"], "range '9..0' is empty"),
    (["seed=0.5..2"], "integer ends"),
    (["seed=1.."], "integer ends"),
    (["seed=..3"], "integer ends"),
    (["speed=1,1.0"], "listed twice"),
    (["speed=1", "speed=2"], "'speed' is given twice"),
])
def test_parse_grid_errors_name_the_token(tokens, match):
    with pytest.raises(GridError, match=match):
        parse_grid(tokens)


def test_expand_is_a_stable_cartesian_product():
    grid = {"soil": ["dry_sand", "sandy_loam"], "speed": [1, 2, 3]}
    runs = expand(grid, "straight", model="multibody")
    assert [(r["soil"], r["speed"]) for r in runs] == [(s, v) for s in grid["soil"] for v in grid["speed"]]
    ids = [r["run_id"] for r in runs]
    assert len(set(ids)) == 6 and all(len(i) == 12 for i in ids)
    assert ids == [r["run_id"] for r in expand(grid, "straight", model="multibody")]  # stable
    assert ids != [r["run_id"] for r in expand(grid, "straight", model="analytic")]  # fixed options count
    assert ids != [r["run_id"] for r in expand(grid, "dlc", model="multibody")]  # and the scenario
    # the id depends on the inputs, not on their order or on int/float spelling
    assert run_id("straight", {"speed": 1, "soil": "hard"}) == run_id("straight", {"soil": "hard", "speed": 1.0})
    assert expand({}, "rest")[0].keys() == {"run_id"}
    with pytest.raises(GridError, match="both in the grid and as fixed"):
        expand(grid, "straight", speed=2)


def test_metrics_on_a_synthetic_table():
    """Steady 2 m/s, 10 N drive force per wheel, 30 W shaft power per wheel, 1 s."""
    n = 101
    t = np.linspace(0.0, 1.0, n)
    table = {"t": t, "x": 2.0 * t, "y": np.zeros(n), "vx": np.full(n, 2.0), "roll": np.full(n, math.radians(2.0)),
             "pass_index": np.zeros(n, int)}
    for i, w in enumerate(WHEELS):
        table |= {f"torque_{w}": np.full(n, 3.0), f"omega_{w}": np.full(n, 10.0), f"fx_{w}": np.full(n, 10.0),
                  f"kappa_{w}": np.full(n, 0.1 * (i + 1)), f"sinkage_{w}": np.full(n, 0.01 * (i + 1))}
    m = run_metrics(pd.DataFrame(table))
    assert m["max_roll"] == pytest.approx(math.radians(2.0))  # SI: radians
    assert m["max_sinkage"] == pytest.approx(0.04)
    assert m["mean_slip"] == pytest.approx(0.25)
    assert m["traction_efficiency"] == pytest.approx(80.0 / 120.0)  # 4 * 10 N * 2 m/s over 4 * 30 W
    assert m["distance_travelled"] == pytest.approx(2.0)
    assert m["energy_per_m"] == pytest.approx(120.0 * 1.0 / 2.0)
    assert m["time_to_complete"] == pytest.approx(1.0)
    assert run_metrics(pd.DataFrame(table), driven=(False, False, True, True))["mean_slip"] == pytest.approx(0.35)
    short = run_metrics(pd.DataFrame(table), distance=1.5)
    assert short["time_to_complete"] == pytest.approx(0.75) and short["incomplete"] is None
    far = run_metrics(pd.DataFrame(table), distance=5.0)
    assert math.isnan(far["time_to_complete"]) and "covered 2.00 m of the 5 m target" in far["incomplete"]


# --------------------------------------------------------------------------- sweeps


def test_sweep_writes_summary_records_failures_and_resumes(tmp_path):
    out = tmp_path / "out"
    grid = parse_grid(["soil=sandy_loam,snow", "speed=1,2"])
    df = sweep("straight", grid, out, workers=2, progress=False, duration=2.2)
    assert len(df) == 4 and df.attrs["ran"] == 4
    assert [c for c in COLUMNS if c not in df.columns] == [] and {"soil", "speed", "duration"} <= set(df.columns)
    assert list(df.soil) == ["sandy_loam", "sandy_loam", "snow", "snow"]  # grid order
    for name in ("summary.parquet", "summary.csv", "sweep.json"):
        assert (out / name).is_file()
    pd.testing.assert_frame_equal(pd.read_parquet(out / "summary.parquet"), df, check_dtype=False)
    assert len(pd.read_csv(out / "summary.csv")) == 4
    ok = df[df.success]
    assert list(ok.speed) == [1, 2] and ok.reason.isna().all()
    row = ok.iloc[0]
    assert row.max_sinkage > 0 and 0 < row.traction_efficiency < 1 and row.energy_per_m > 0 and row.mean_slip > 0
    assert row.time_to_complete == pytest.approx(2.2) and row.wall_s > 0
    series = pd.read_parquet(out / row.series)
    assert series.t.iloc[-1] == pytest.approx(2.2) and "sinkage_rl" in series
    # snow cannot carry the wheels' load at any sinkage up to their radius (issue 11's bogging
    # rule): a terminal event fails the run from its first step, and its series is kept
    failed = df[~df.success]
    assert list(failed.soil) == ["snow", "snow"]
    assert all(r.startswith("bogged_down at t=0.01 s: wheels fl fr rl rr") for r in failed.reason), list(failed.reason)
    assert all((out / s).is_file() for s in df.series)

    before = mtimes(out / "runs")
    again = sweep("straight", grid, out, workers=2, progress=False, duration=2.2)
    assert_resumed(again, out / "runs", before, ran=0, skipped=4)
    assert mtimes(out / "runs") == before
    pd.testing.assert_frame_equal(again, df)

    # a grown grid runs only the new combinations; retry_failed reruns the failed ones
    grown = sweep("straight", {"soil": ["sandy_loam", "snow"], "speed": [1, 2, 3]}, out, workers=0,
                  progress=False, duration=2.2)
    assert len(grown) == 6 and grown.attrs["ran"] == 2
    retried = sweep("straight", grid, out, workers=0, progress=False, duration=2.2, retry_failed=True)
    assert retried.attrs["ran"] == 2
    changed = {k for k, v in mtimes(out / "runs").items() if before.get(k) != v}
    assert {f"{r}.json" for r in df.run_id[~df.success]} <= changed


def test_grid_keys_are_checked_and_seed_reaches_the_terrain(tmp_path):
    with pytest.raises(GridError, match="no parameter 'foo'"):
        sweep("straight", ["foo=1,2"], tmp_path / "a", workers=0, progress=False)
    with pytest.raises(GridError, match="terrain 'flat' is not random"):
        sweep("straight", ["seed=1,2"], tmp_path / "b", workers=0, progress=False)
    df = sweep("rest", ["seed=1,2"], tmp_path / "c", workers=0, progress=False, terrain="iso_c", duration=0.3)
    assert df.success.all() and list(df.seed) == [1, 2]
    z = [pd.read_parquet(tmp_path / "c" / s).z.to_numpy() for s in df.series]
    assert not np.allclose(z[0], z[1])  # a different ground under the parked robot
    # each run's json holds its resolved description: the seed reached the terrain
    runs = [json.loads((tmp_path / "c" / "runs" / f"{r}.json").read_text())["run"] for r in df.run_id]
    assert [(r["terrain"], r["terrain_seed"], r["duration"]) for r in runs] == [("iso_c", 1, 0.3), ("iso_c", 2, 0.3)]


def test_bogged_down_and_incomplete_runs_fail(tmp_path):
    df = sweep("dlc", ["soil=hard,snow"], tmp_path, workers=0, progress=False, duration=0.5)
    hard, snow = df.iloc[0], df.iloc[1]
    assert not hard.success and hard.reason.startswith("did not reach the end of the course")
    assert math.isnan(hard.time_to_complete)
    assert not snow.success and snow.reason.startswith("bogged_down at t=")
    doc = json.loads((tmp_path / "runs" / f"{snow.run_id}.json").read_text())
    assert doc["events"][0]["kind"] == "bogged_down"


KILL_SCRIPT = textwrap.dedent("""
    from agro_mj.sweep import load_run, sweep
    sweep("straight", {{"speed": [0.5 + 0.1 * i for i in range({n})]}}, {out!r}, workers=1, progress=False,
          duration=3.0)
""")


def test_killed_sweep_resumes(tmp_path):
    out, n = tmp_path / "killed", 16
    runs_dir = out / "runs"
    log = tmp_path / "stderr.txt"
    with open(log, "wb") as err:
        proc = subprocess.Popen([sys.executable, "-c", KILL_SCRIPT.format(n=n, out=str(out))], start_new_session=True,
                                stdout=subprocess.DEVNULL, stderr=err)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and proc.poll() is None:
            if runs_dir.is_dir() and len(list(runs_dir.glob("*.json"))) >= 3:
                break
            time.sleep(0.02)
        assert proc.poll() is None, f"the sweep ended before it could be killed: {log.read_text()[-2000:]}"
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the sweep and its pool worker (same session)
        proc.wait()
    time.sleep(0.2)
    finished = mtimes(runs_dir)
    print(f"killed after {len(finished)} of {n} runs")
    assert 3 <= len(finished) < n
    assert not (out / "summary.parquet").exists()
    df = sweep("straight", {"speed": [0.5 + 0.1 * i for i in range(n)]}, out, workers=2, progress=False,
               duration=3.0)
    assert_resumed(df, runs_dir, finished, ran=n - len(finished), skipped=len(finished))  # none rerun
    assert len(df) == n and df.run_id.is_unique and df.success.all()
    assert not list(runs_dir.glob(".*.tmp*"))  # half-written files of the killed run are gone
    assert pd.read_parquet(out / "summary.parquet").run_id.tolist() == df.run_id.tolist()


def test_cli_sweep_command_line(tmp_path):
    import click
    from click.testing import CliRunner

    from agro_mj.cli import main
    from agro_mj.cli.sweep import spread_grid
    from agro_mj.cli.sweep import sweep as sweep_command

    assert spread_grid(["s", "--grid", "a=1", "b=2,3", "x", "--out", "d"]) == \
        ["s", "--grid", "a=1", "--grid", "b=2,3", "x", "--out", "d"]
    group = main
    if "sweep" not in main.commands:  # until agro_mj.cli registers it
        group = click.Group(commands=[sweep_command])
    out = tmp_path / "cli"
    args = f"sweep straight --grid soil=dry_sand,sandy_loam speed=1,2 --out {out} --duration 0.5 --workers 0 --quiet"
    res = CliRunner().invoke(group, args.split())
    assert res.exit_code == 0, res.output
    assert "4 runs (4 run now, 0 already done), 0 failed" in res.output
    df = pd.read_parquet(out / "summary.parquet")
    assert list(zip(df.soil, df.speed)) == [("dry_sand", 1), ("dry_sand", 2), ("sandy_loam", 1), ("sandy_loam", 2)]
    assert (df.duration == 0.5).all() and df.success.all()
    # the same run ids as the Python API
    assert df.run_id.tolist() == [r["run_id"] for r in expand({"soil": ["dry_sand", "sandy_loam"], "speed": [1, 2]},
                                                              "straight", model="multibody", duration=0.5)]
    res = CliRunner().invoke(group, args.split())
    assert res.exit_code == 0 and "0 run now, 4 already done" in res.output
    bad = CliRunner().invoke(group, ["sweep", "straight", "--grid", "speed=1..", "--out", str(out)])
    assert bad.exit_code == 2 and "speed=1.." in bad.output
    clash = CliRunner().invoke(group, ["sweep", "straight", "--grid", "speed=1,2", "--speed", "3", "--out", str(out)])
    assert clash.exit_code == 2 and "speed: given both" in clash.output


def test_dask_local_cluster(tmp_path):
    """A real distributed.LocalCluster of two worker processes."""
    pytest.importorskip("distributed")
    out = tmp_path / "dask"
    df = sweep("straight", {"speed": [1, 2], "soil": ["sandy_loam", "hard"]}, out, dask="local", workers=2,
               progress=False, duration=0.3)
    assert len(df) == 4 and df.success.all()
    assert all((out / s).is_file() for s in df.series)
    rows = [json.loads((out / "runs" / f"{r}.json").read_text())["row"] for r in df.run_id]
    assert [r["run_id"] for r in rows] == df.run_id.tolist()


_real_run_task = None


def _crashing_run_task(task):
    if any(r["inputs"].get("speed") == 2 for r in task.get("chunk", [task])):
        os._exit(3)  # a worker process dying mid-run or mid-chunk (as a segfault would)
    return _real_run_task(task)


@pytest.mark.skipif(sys.platform != "linux", reason="patches the worker function through fork")
@pytest.mark.parametrize("batch", [None, 2])
def test_a_worker_that_dies_fails_only_the_run_that_did(tmp_path, monkeypatch, batch):
    """Alone or in a chunk (``batch`` 2: the chunk's other run is rerun alone after the crash)."""
    import multiprocessing

    from agro_mj.sweep import executors

    if multiprocessing.get_start_method() != "fork":
        pytest.skip("needs the fork start method")
    global _real_run_task
    _real_run_task = executors.run_task
    monkeypatch.setattr(executors, "run_task", _crashing_run_task)
    df = sweep("rest", {"speed": [1, 2, 3, 4]}, tmp_path, workers=2, progress=False, duration=0.3, batch=batch)
    assert df.speed.tolist() == [1, 2, 3, 4]
    assert df.success.tolist() == [True, False, True, True]
    assert "worker process died" in df.reason[1]
    assert load_run(tmp_path, df.run_id[0]).t.iloc[-1] == pytest.approx(0.3)
