"""Parameter sweeps: every combination of a grid, one summary row per run, resumable.

``sweep("straight", parse_grid(["soil=dry_sand,sandy_loam", "speed=1,2,3"]), "results/")``
runs the six combinations on a local process pool (or a Dask cluster), writes each run's
time series to ``results/runs/<run_id>.parquet`` with its summary row beside it
(``results/runs/<run_id>.json``, written last and atomically: it marks the run finished),
and rebuilds ``results/summary.parquet`` / ``summary.csv`` from those rows. Running the same
sweep again skips the finished runs, so a killed sweep resumes where it stopped. With
``batch=N`` the runs go to the workers in chunks of N, each chunk advanced in batched compiled
calls and written as one Parquet file (`agro_mj.sweep.chunks`); `load_run` gives any run's
rows back, `load_run_ground` its ruts (``runs/<run_id>.ground.npz``, in both layouts).

Metric definitions: `run_metrics` and ``docs/sweeps.md``. The modules: `grid` (tokens,
product, run ids), `runs` (one run on the worker side), `metrics`, `files` (rows, summary,
resume), `chunks` (batches of runs) and `executors` (process pool, Dask).
"""


from __future__ import annotations

import itertools
from concurrent.futures import Executor

import pandas as pd
from tqdm import tqdm

from agro_mj.checks import number
from agro_mj.constants import MAX_BATCH
from agro_mj.output_guards import check_distinct, vehicle_files
from agro_mj.outputs import check_folder, remove_stale_temporaries
from agro_mj.run.terrain_files import file_inputs
from agro_mj.sweep.chunks import RunNotFound, load_run, load_run_ground
from agro_mj.sweep.dask_connect import DASK_TIMEOUT, connect_dask
from agro_mj.sweep.executors import execute
from agro_mj.sweep.files import CHECKED_ROWS, load_finished, value_kind, write_row, write_spec, write_summary
from agro_mj.sweep.grid import (MAX_RUNS, GridError, check_size, expand, grid_size, iter_runs, parse_grid, parse_value,
                                run_id)
from agro_mj.sweep.metrics import METRICS, MIN_DISTANCE, V_MOVING, run_metrics
from agro_mj.sweep.runs import FAILURE_EVENTS, SIMULATE_KEYS, _warm_worker, check_inputs, check_keys, run_one

__all__ = [
    "DASK_TIMEOUT",
    "FAILURE_EVENTS",
    "MAX_BATCH",
    "MAX_RUNS",
    "METRICS",
    "MIN_DISTANCE",
    "SIMULATE_KEYS",
    "V_MOVING",
    "GridError",
    "RunNotFound",
    "_warm_worker",
    "check_inputs",
    "check_keys",
    "expand",
    "grid_size",
    "iter_runs",
    "load_finished",
    "load_run",
    "load_run_ground",
    "parse_grid",
    "parse_value",
    "run_id",
    "run_metrics",
    "run_one",
    "sweep",
    "write_row",
    "write_summary",
]


def sweep(scenario: str, grid: dict | list | str, out, model: str = "multibody", dask=None,
          workers: int | None = None, progress: bool = True, distance: float | None = None,
          retry_failed: bool = False, executor: Executor | None = None, max_runs: int | None = None,
          batch: int | None = None, threads: int | None = None, **fixed) -> pd.DataFrame:
    """Run ``scenario`` for every combination of ``grid`` and return the summary table.

    ``grid``: ``{key: [values]}`` or grid tokens (`parse_grid`). Keys in `SIMULATE_KEYS` go to
    `agro_mj.simulate` (``model`` too, overriding the ``model`` argument); ``seed`` goes to the
    scenario when it has such a parameter, else to the terrain generator (the run's terrain
    is ``load_terrain(name, seed=seed)``, the description's ``terrain_seed``; a terrain with
    no random layer is refused); every other key is a scenario parameter. ``fixed``: options
    common to every run (same keys).

    Before anything runs or is written: the grid is counted (more than ``max_runs``, default
    `MAX_RUNS`, is refused), every grid and fixed value is checked (`check_inputs`), ``out``
    must be a folder that can be written whose summary files are none of the inputs, and a Dask
    scheduler must answer (`agro_mj.sweep.dask_connect`).

    Execution: ``workers`` processes of a local pool (default: the CPU count; 0 runs in this
    process; they end with this process, however it ends); ``dask="local"`` starts a
    `distributed.LocalCluster` of ``workers or 2`` single-threaded processes and closes it
    after; ``dask="tcp://host:8786"`` (or a `distributed.Client`) uses an existing cluster,
    whose workers must see ``out``; ``executor`` uses a `concurrent.futures.Executor` you own
    (not shut down). Runs are handed out as workers free up, never all at once.

    ``batch`` (1 .. `MAX_BATCH`): hand the runs out in chunks of that many, each chunk run by
    `agro_mj.batch.simulate_many` on ``threads`` numba threads (default: 1 per worker in a
    pool or on Dask, all of numba's in this process) and its series written as one
    ``out/runs/chunk-<digest>.parquet``; every run keeps its own json row (resume and failures
    per run, `agro_mj.sweep.chunks`), and `load_run` reads any run's rows back.

    Writes ``out/runs/<run_id>.parquet`` + ``.json`` per run, ``out/summary.parquet`` and
    ``out/summary.csv`` (one row per run of this grid, in grid order, rebuilt in chunks) and
    ``out/sweep.json``. Finished runs (their json and series verified: `load_finished`) are
    skipped, failed ones too unless ``retry_failed``. ``distance`` [m]: target distance for
    ``time_to_complete``; a run that falls short fails. A run with a terminal event
    (`agro_mj.run.events`) fails with the event as its reason.
    """
    if isinstance(grid, (list, tuple, str)):
        grid = parse_grid(grid, max_runs)
    grid = dict(grid)
    for key, values in grid.items():
        if isinstance(values, (str, bytes)) or not hasattr(values, "__len__") or len(values) == 0:
            raise GridError(f"grid key {key!r} = {values!r}: give a non-empty list of values (or grid tokens "
                            f"'{key}=V1,V2')")
    grid = {k: list(v) for k, v in grid.items()}
    fixed = {k: v for k, v in fixed.items() if v is not None}
    if "model" not in grid:
        fixed = {"model": model, **fixed}
    for bad in ("progress", "driver"):
        if bad in grid or bad in fixed:
            raise GridError(f"{bad!r} cannot be swept or fixed in a sweep")
    check_keys(scenario, list(grid) + list(fixed))
    check_size(grid_size(grid), max_runs)
    check_inputs(scenario, grid, fixed)
    if distance is not None:
        distance = number("distance", distance, 0.0, None, unit="m", low_open=True)
    if workers is not None:
        workers = number("workers", workers, 0, None, integer=True)
    if batch is not None:
        batch = number("batch", batch, 1, MAX_BATCH, integer=True, why="runs per chunk")
    from agro_mj.batch import check_threads, max_threads

    if threads is not None:
        threads = check_threads(threads)
    else:
        threads = max_threads() if workers == 0 and dask is None and executor is None else 1
    out = check_folder(out, "out")
    sources = {k: [*grid.get(k, []), fixed.get(k)] for k in ("terrain", "soil")}
    sources["vehicle"] = [f for v in [*grid.get("vehicle", []), fixed.get("vehicle")] for f in vehicle_files(v)]
    for key in ("terrain_soil_map", "terrain_soil_classes"):  # the files a terrain file's options name
        for value in [*grid.get(key, []), fixed.get(key)]:
            for option, paths in file_inputs({key: value}, "").items():
                sources.setdefault(option, []).extend(paths)
    check_distinct({"out": [out / "summary.parquet", out / "summary.csv", out / "sweep.json"]}, sources)
    connection = connect_dask(dask, workers) if dask is not None and executor is None else None
    target = {"distance": distance} if distance is not None else {}
    runs_dir = out / "runs"
    runs_dir.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(runs_dir)
    spec = write_spec(out, scenario, grid, fixed, distance)

    count = grid_size(grid)
    tally = {"skipped": 0, "failed": 0}
    checked: dict = {}  # rows checked as their runs finish, for the summary (while the workers run on)

    def keep(rid: str, row) -> None:
        if rid in checked or len(checked) < CHECKED_ROWS:
            checked[rid] = row
    bar = tqdm(total=count, desc=f"sweep {scenario}", unit="run", disable=not progress, dynamic_ncols=True)

    def runs():
        for run in iter_runs(grid, scenario, **fixed, **target):
            rid = run["run_id"]
            row = load_finished(runs_dir, rid)
            if row is not None and (row.get("success") or not retry_failed):
                keep(rid, row)
                tally["skipped"] += 1
                tally["failed"] += not row.get("success")
                bar.update(1)
                continue
            inputs = {**fixed, **{k: v for k, v in run.items() if k != "run_id"}}
            yield {"scenario": scenario, "run_id": rid, "inputs": inputs, "out": str(out), "distance": distance}

    def tasks():
        if batch is None:
            yield from runs()
            return
        pending = runs()
        while chunk := list(itertools.islice(pending, batch)):
            yield {"chunk": chunk, "out": str(out), "threads": threads}

    try:
        for row in execute(tasks(), connection, workers, executor):
            if not (runs_dir / f"{row['run_id']}.json").exists():  # a worker without access to out/
                write_row(runs_dir, row)
            keep(row["run_id"], load_finished(runs_dir, row["run_id"]))
            tally["failed"] += not row.get("success")
            bar.update(1)
            if tally["failed"]:
                bar.set_postfix(failed=tally["failed"])
    finally:
        bar.close()
    kinds = {k: value_kind(v) for k, v in grid.items()} | {k: value_kind([v]) for k, v in fixed.items()}
    df = write_summary(out, iter_runs(grid, scenario, **fixed, **target), kinds, spec, checked)
    df.attrs.update(runs=count, skipped=tally["skipped"], ran=count - tally["skipped"])
    return df
