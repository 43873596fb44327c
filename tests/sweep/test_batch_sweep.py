"""Batched sweeps (``batch=N``, ``--batch N``): chunks of runs in one compiled call, one Parquet
file per chunk, each run recoverable (`load_run`), resume per run (a worker dying mid-chunk:
tests/sweep/test_sweep.py).

Reference: the same grid swept without batches (each run alone through `run_one`): the same
summary rows and, run by run, the same rows (`load_run` of both layouts)."""

from __future__ import annotations

import json
import os

import pandas as pd
import pyarrow.parquet as pq
import pytest

from agro_mj.sweep import RunNotFound, load_run, sweep
from resumed_runs import assert_resumed, mtimes

GRID = {"model": ["multibody", "analytic"], "soil": ["sandy_loam", "snow"], "speed": [1, 2]}
"""8 runs: both plants, and snow's terminal event (bogged_down from the first step) failing half."""


def _same_rows(a: pd.DataFrame, b: pd.DataFrame) -> None:
    cols = [c for c in a.columns if c not in ("wall_s", "series")]
    pd.testing.assert_frame_equal(a[cols], b[cols])


def test_a_batched_sweep_equals_the_sweep_of_runs_alone_and_resumes_per_run(tmp_path):
    alone = sweep("straight", GRID, tmp_path / "alone", workers=0, progress=False, duration=0.3)
    out = tmp_path / "batched"
    df = sweep("straight", GRID, out, workers=0, progress=False, duration=0.3, batch=3, threads=2)
    _same_rows(df, alone)
    assert df.success.tolist() == [True, True, False, False] * 2
    assert all(r.startswith("bogged_down at t=") for r in df.reason[~df.success])
    chunks = sorted((out / "runs").glob("chunk-*.parquet"))
    assert len(chunks) == 3 and set(df.series) == {f"runs/{c.name}" for c in chunks}
    assert df.series[0] == df.series[2] != df.series[3]  # chunks of 3 in grid order
    meta = pq.read_schema(out / df.series[0]).metadata
    assert json.loads(meta[b"agro_mj.kind"]) == "sweep_chunk"
    assert json.loads(meta[b"agro_mj.description"])["runs"] == df.run_id[:3].tolist()
    for rid, series in zip(alone.run_id, alone.series):
        rows = load_run(out, rid)
        pd.testing.assert_frame_equal(rows, load_run(tmp_path / "alone", rid))
        pd.testing.assert_frame_equal(rows, pd.read_parquet(tmp_path / "alone" / series))

    # resume per run: a lost row reruns that run alone (a new chunk); a lost chunk its runs
    before = mtimes(out / "runs")
    (out / "runs" / f"{df.run_id[4]}.json").unlink()
    (out / df.series[7]).unlink()  # the last chunk: runs 6 and 7
    again = sweep("straight", GRID, out, workers=0, progress=False, duration=0.3, batch=3)
    assert_resumed(again, out / "runs", before, ran=3, skipped=5, rerun={f"{df.run_id[j]}.json" for j in (4, 6, 7)})
    _same_rows(again, alone)
    for rid in alone.run_id:
        pd.testing.assert_frame_equal(load_run(out, rid), load_run(tmp_path / "alone", rid))
    with pytest.raises(RunNotFound, match="no finished run 'nope'"):
        load_run(out, "nope")


def test_cli_batch_option(tmp_path):
    from click.testing import CliRunner

    from agro_mj.cli import main

    out = tmp_path / "cli"
    args = f"sweep straight --grid speed=1,2,3 --out {out} --duration 0.2 --workers 0 --quiet --batch 2 --json"
    res = CliRunner().invoke(main, args.split())
    assert res.exit_code == 0, res.output
    assert json.loads(res.output)["runs"] == 3 and len(list((out / "runs").glob("chunk-*.parquet"))) == 2
    for bad, name in (("--batch 0", "--batch"), ("--batch 2.5", "--batch"), ("--threads 0", "--threads")):
        res = CliRunner().invoke(main, [*args.split(), *bad.split()])
        assert res.exit_code == 2 and name in res.output, res.output


def test_a_pool_forked_after_batched_calls_runs_its_chunks(tmp_path):
    """The sweep's pool forks from this process, which has run batched calls: the workers'
    own batched calls run (GNU OpenMP would abort them; `agro_mj.batch` picks a fork-safe
    threading layer), and give the rows of the runs alone."""
    import numba

    from agro_mj.batch import simulate_many

    simulate_many([dict(scenario="straight", duration=0.1), dict(scenario="rest", duration=0.1)], threads=2)
    assert numba.threading_layer() != "omp" or "NUMBA_THREADING_LAYER" in os.environ
    df = sweep("rest", {"speed": [1, 2, 3]}, tmp_path / "pool", workers=2, progress=False, duration=0.2, batch=2,
               threads=2)
    alone = sweep("rest", {"speed": [1, 2, 3]}, tmp_path / "alone", workers=0, progress=False, duration=0.2)
    assert df.success.all()
    _same_rows(df, alone)
