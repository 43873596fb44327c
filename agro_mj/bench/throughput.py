"""Throughput of many short runs (batched sweeps) and how close a step is to its physics."""

from __future__ import annotations

import itertools
import tempfile
import time
from pathlib import Path

from agro_mj.bench.steps import CHUNK, RollingState
from agro_mj.bench.sweep import pool_sweeps, warmed_pools
from agro_mj.bench.timing import best, interleaved, ratio

SWEEP_RUNS = 64
"""Runs of the batched sweep benchmark (1 s each)."""


def bench_physics_floor(quick: bool = False) -> dict:
    """``physics_floor_ratio`` = full_step_us / (mj_step_us + 4 (mf_forces_ns + slip_state_ns) /
    1000): the multibody plant's whole step on hard ground (`agro_mj.bench.steps`) over what
    its physics costs at least, MuJoCo's bare step plus four wheels' Magic Formula with turn
    slip and transient slips (`agro_mj.bench.kernels_bench`), all four timed in one
    interleaved run; best of each. Target: at most 1.15."""
    from agro_mj.bench.kernels import mf_forces_loop, slip_state_loop
    from agro_mj import constants as C
    from agro_mj.tyre import MagicFormula
    from agro_mj.vehicle import load

    chunks, n, rounds = (10, 20_000, 3) if quick else (50, 200_000, 7)
    hard = RollingState("hard")
    tyre = MagicFormula.shared(load(C.DEFAULT_VEHICLE).tyre_path).with_turn_slip(True).packed
    times = interleaved({
        "full": lambda: hard.full(chunks),
        "bare": lambda: hard.bare(chunks),
        "mf": lambda: mf_forces_loop(tyre, n),
        "slip": lambda: slip_state_loop(tyre, n),
    }, rounds)
    steps = chunks * CHUNK
    full, bare = best(times, "full") / steps * 1e6, best(times, "bare") / steps * 1e6
    tyres = 4 * (best(times, "mf") + best(times, "slip")) / n * 1e6
    return {"physics_floor_ratio": round(full / (bare + tyres), 3)}


def bench_batch_sweep(quick: bool = False) -> dict:
    """``sweep_efficiency_1`` / ``_2``: simulated seconds per wall second of a batched sweep
    (`agro_mj.sweep.sweep`, ``batch``: 16 (quick: 4) runs a chunk, 1 numba thread per worker)
    of 64 (quick: 8) ``straight`` runs of 1 s on the multibody plant on hard ground (speeds 0.5 ..
    4.28 m/s), files and summary included, on a warmed local pool of 1 and 2 workers, over
    (workers x the 10 s (quick: 2 s) hard-ground dlc's real-time factor, ``dlc_rtf_multibody``'s run,
    timed in the same interleaved rounds; pool start-up excluded, `agro_mj.bench.sweep.warmed_pools`).
    Targets: at least 0.8 and 0.75. Also ``sweep_batch_sim_s_per_s_1`` / ``_2``, the sweeps' own
    rates. Best of 3 (quick: 1)."""
    import agro_mj
    from agro_mj.run.description import describe

    n, batch, dlc_s, rounds = (8, 4, 2.0, 1) if quick else (SWEEP_RUNS, 16, 10.0, 3)
    grid = {"speed": [round(0.5 + 0.06 * i, 2) for i in range(n)]}
    dlc = describe("dlc", duration=dlc_s)
    # the warm-up sweep runs the batched kernels too
    with warmed_pools("agro-mj-bench-batch-", soil="hard", batch=2, threads=1) as (tmp, pools):
        sweeps = pool_sweeps(tmp, pools, grid, soil="hard", batch=batch, threads=1)
        times = interleaved({"dlc": lambda: agro_mj.simulate(dlc), **sweeps}, rounds, warm_up=False)
    out = {}
    for w in pools:
        out[f"sweep_batch_sim_s_per_s_{w}"] = round(n * 1.0 / best(times, str(w)), 1)
        # (n s / t_sweep) / (w x dlc_s / t_dlc), the median of the rounds' ratios
        out[f"sweep_efficiency_{w}"] = round(ratio(times, "dlc", str(w)) * n / (w * dlc_s), 3)
    return out


def bench_dask_sweep(quick: bool = False, workers: int = 2) -> dict:
    """Not among ``agro-mj bench``'s benchmarks (it starts a cluster): the batched sweep of
    `bench_batch_sweep` (64 runs of 1 s, chunks of 16, quick: 8 runs in chunks of 4) on a
    `distributed.LocalCluster` of ``workers`` single-threaded worker processes, started and
    warmed (a 4-run batched sweep) before the clock; ``dask_sweep_sim_s_per_s`` and
    ``dask_sweep_efficiency`` (over workers x the dlc's real-time factor, timed in the same
    interleaved rounds, as ``sweep_efficiency_2``), best of 3 (quick: 1) and
    ``dask_start_s``, the cluster's start-up. Run it with ``python -c "from
    agro_mj.bench.throughput import bench_dask_sweep; print(bench_dask_sweep())"``
    (docs/scaling.md)."""
    import distributed

    import agro_mj
    from agro_mj.run.description import describe
    from agro_mj.sweep import sweep

    n, batch, dlc_s, rounds = (8, 4, 2.0, 1) if quick else (SWEEP_RUNS, 16, 10.0, 3)
    grid = {"speed": [round(0.5 + 0.06 * i, 2) for i in range(n)]}
    dlc = describe("dlc", duration=dlc_s)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="agro-mj-bench-dask-") as tmp, \
            distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                     dashboard_address=None, silence_logs=40) as cluster, \
            distributed.Client(cluster) as client:
        start = time.perf_counter() - t0
        sweep("straight", {"speed": [1.0, 2.0, 3.0, 4.0]}, Path(tmp) / "warm", dask=client, progress=False,
              duration=0.1, soil="hard", batch=1)  # the workers' imports and numba caches
        folders = itertools.count()

        def one():
            sweep("straight", grid, Path(tmp) / f"d{next(folders)}", dask=client, progress=False, duration=1.0,
                  soil="hard", batch=batch)

        times = interleaved({"dlc": lambda: agro_mj.simulate(dlc), "dask": one}, rounds, warm_up=False)
    return {"dask_sweep_sim_s_per_s": round(n / best(times, "dask"), 1),
            "dask_sweep_efficiency": round(ratio(times, "dlc", "dask") * n / (workers * dlc_s), 3),
            "dask_start_s": round(start, 2)}
