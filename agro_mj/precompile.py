"""``agro-mj compile``: compile the kernels every command runs, once, into numba's disk cache.

numba compiles a kernel the first time a process calls it and keeps the machine code on disk
(``cache=True``: in ``__pycache__`` next to the source, or under ``NUMBA_CACHE_DIR``), where
every later process finds it. A fresh install therefore pays about 45 s of compilation in its
first run (2-core machine; `agro_mj.bench` ``first_play_s``). This command pays it at
install time instead (the README's install line runs it), in parallel worker processes, so
the first ``play`` or ``run`` loads the cache like any later one
(``installed_first_play_over_warm`` in the bench).

It runs every scenario for a few physics steps on both plants, and the variants that reach
the other compiled signatures: soft soil with ruts (the rut sync), a soil map, the analytic
plant's ODE integrators, the linearisation of ``agro-mj modes`` and a few steps of the
Gymnasium environment. Which kernels it reaches is checked by a test (a process after it
compiles nothing). The cache is numba's own: a changed source file or a new numba version
invalidates it, and the next run (or ``agro-mj compile``) compiles again.
"""

from __future__ import annotations

import os
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import get_context

WARM_UP_DURATION = 0.02
"""Simulated seconds of each warm-up run [s]: two output rows, enough to call every kernel."""


def warm_up_runs() -> list[list[dict]]:
    """The warm-up runs as keyword arguments of `agro_mj.run.description.describe` (and one
    linearisation, ``{"linearize": kwargs}`` of `agro_mj.control.linearization.linearize`, and
    ``{"gym": kwargs}``, a few steps of `agro_mj.gym.path_follow.PathFollowEnv`), in two
    groups that share few kernels (multibody, analytic), so two workers rarely compile the
    same kernel at once."""
    from agro_mj import scenarios

    groups = []
    for model, extra in (("multibody", ()), ("analytic", ({"plant_options": {"integrator": "rk45"}},
                                                          {"plant_options": {"integrator": "lsoda"}}))):
        runs = [{"scenario": name, "model": model} for name in scenarios.SCENARIOS]
        runs += [{"scenario": "straight", "model": model, "soil": "sandy_loam", "ruts": True},
                 {"scenario": "straight", "model": model, "terrain": "wet_patch"}]
        runs += [{"scenario": "dlc", "model": model, **e} for e in extra]
        groups.append(runs)
    groups[1].append({"linearize": {"speed": 3.0}})  # agro-mj modes: the analytic plant's linearisation
    groups[1].append({"gym": {"model": "analytic"}})  # agro_mj/PathFollow-v0: reset and a few steps
    return groups


def _compile_group(runs: list[dict]) -> tuple[int, float]:
    """Run ``runs`` in this (worker) process; returns (kernels compiled, seconds)."""
    from numba.core import event

    import agro_mj
    from agro_mj import constants as C
    from agro_mj.run.description import describe

    compiled = []

    class _Count(event.Listener):
        def on_start(self, ev):
            pass

        def on_end(self, ev):
            compiled.append(ev.data["dispatcher"])

    t0 = time.perf_counter()
    with event.install_listener("numba:compile", _Count()):
        for kwargs in runs:
            kwargs = dict(kwargs)
            if "linearize" in kwargs:
                from agro_mj.control.linearization import linearize
                from agro_mj.vehicle import load

                linearize(load(C.DEFAULT_VEHICLE), **kwargs["linearize"])
                continue
            if "gym" in kwargs:
                from agro_mj.gym.path_follow import PathFollowEnv

                env = PathFollowEnv(**kwargs["gym"])
                env.reset(seed=0)
                for _ in range(3):
                    env.step(env.action_space.sample())
                continue
            agro_mj.simulate(describe(kwargs.pop("scenario"), duration=WARM_UP_DURATION, **kwargs))
    return len(compiled), time.perf_counter() - t0


def precompile(jobs: int | None = None, progress: bool = True) -> dict:
    """Compile the kernels into numba's disk cache in ``jobs`` worker processes (default
    min(2, CPUs)); returns ``{"jobs", "runs", "kernels_compiled", "seconds"}`` (kernels
    compiled: 0 when the cache was already complete)."""
    if jobs is not None and (not isinstance(jobs, int) or jobs < 1):
        raise ValueError(f"jobs = {jobs!r}: must be an integer >= 1")
    jobs = jobs or min(2, os.cpu_count() or 1)
    groups = warm_up_runs()
    if jobs == 1:
        groups = [[run for group in groups for run in group]]
    t0 = time.perf_counter()
    kernels = 0
    with ProcessPoolExecutor(max_workers=min(jobs, len(groups)), mp_context=get_context("spawn")) as pool:
        futures = [pool.submit(_compile_group, group) for group in groups]
        done = as_completed(futures)
        if progress:
            from tqdm import tqdm

            done = tqdm(done, total=len(futures), desc="compile", unit="group")
        for future in done:
            kernels += future.result()[0]
    return {"jobs": jobs, "runs": sum(len(g) for g in groups), "kernels_compiled": kernels,
            "seconds": round(time.perf_counter() - t0, 2)}
