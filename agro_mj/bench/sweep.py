"""Sweep throughput on a local process pool, and the warmed pools the sweep benchmarks share."""

from __future__ import annotations

import itertools
import tempfile
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from pathlib import Path

from agro_mj.bench.timing import best, interleaved, ratio


@contextmanager
def warmed_pools(prefix: str, **warm_options):
    """(a temporary folder, {workers: pool}) of local process pools of 1 and 2 workers, every
    worker started and warmed (imports, numba caches, one 0.1 s run) and this process too (its
    first parquet writes) by a 2-run ``straight`` sweep with ``warm_options``, before any clock
    starts."""
    from agro_mj.sweep import _warm_worker, sweep

    with tempfile.TemporaryDirectory(prefix=prefix) as tmp, \
            ProcessPoolExecutor(max_workers=1, initializer=_warm_worker) as pool1, \
            ProcessPoolExecutor(max_workers=2, initializer=_warm_worker) as pool2:
        pools = {1: pool1, 2: pool2}
        for workers, pool in pools.items():
            list(pool.map(time.sleep, [0.5] * workers))  # every worker started and warmed
            sweep("straight", {"speed": [1.0, 2.0]}, Path(tmp) / f"warm{workers}", executor=pool, progress=False,
                  duration=0.1, **warm_options)
        yield Path(tmp), pools


def pool_sweeps(folder: Path, pools: dict, grid: dict, **options) -> dict[str, Callable[[], None]]:
    """One ``straight`` sweep of ``grid`` (runs of 1 s, ``options``) on each pool, keyed by its
    worker count, each call into a new folder under ``folder`` (for `agro_mj.bench.timing.interleaved`)."""
    from agro_mj.sweep import sweep

    folders = itertools.count()

    def one(workers):
        sweep("straight", grid, folder / f"w{workers}-{next(folders)}", executor=pools[workers], workers=workers,
              progress=False, duration=1.0, **options)

    return {str(w): (lambda w=w: one(w)) for w in pools}


def bench_sweep(quick: bool = False) -> dict:
    """sweep_runs_per_min_1 / _2: throughput of `agro_mj.sweep.sweep` (runs per minute) on a
    local process pool of 1 and 2 workers, interleaved (one sweep on each pool per round): 16
    (quick: 8) ``straight`` runs of 1 s on the multibody plant (speeds 0.5 .. 2.75 m/s on
    sandy loam), each writing its parquet and json, plus the summary. Pool start-up is
    excluded (`warmed_pools`). Best of 3 (quick: 1) rounds.
    sweep_speedup_2 = runs_per_min_2 / runs_per_min_1 (median of the per-round ratios; at
    most the free cores)."""
    n, rounds = (8, 1) if quick else (16, 3)
    grid = {"speed": [round(0.5 + 0.15 * i, 2) for i in range(n)]}
    with warmed_pools("agro-mj-bench-sweep-") as (tmp, pools):
        times = interleaved(pool_sweeps(tmp, pools, grid), rounds, warm_up=False)
    out = {f"sweep_runs_per_min_{w}": round(n / best(times, str(w)) * 60.0, 1) for w in pools}
    out["sweep_speedup_2"] = round(ratio(times, "1", "2"), 2)
    return out
