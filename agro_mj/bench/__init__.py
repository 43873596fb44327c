"""``agro-mj bench``: step costs, real-time factors, build and rendering costs, in one run.

Machines here are shared and noisy, so every benchmark interleaves its cases
(`agro_mj.bench.timing`: A B A B ..., figures the best of the rounds, ratios the median of
the per-round ratios) and the output carries the load average before and after.

Figures (all keys are pinned; see each benchmark's docstring for its definition):

- `agro_mj.bench.steps.bench_steps`: ``mj_step_us``, ``mj_step_timer_us``,
  ``mj_step_python_us``, ``full_step_us``, ``overhead_ratio``, ``full_step_soil_us``,
  ``overhead_ratio_soil``;
- `agro_mj.bench.runs.bench_runs`: ``bare_loop_rtf``, ``dlc_rtf_multibody``,
  ``run_efficiency``, ``dlc_rtf_analytic``, ``analytic_over_multibody``,
  ``dlc_rtf_mujoco_contact`` (the peer: the same MJCF with MuJoCo's own wheel contact),
  ``dlc_rtf_multibody_iso_c``;
- `agro_mj.bench.runs.bench_build`: ``build_ms``, ``build_first_ms``,
  ``build_textured_ms``, ``terrain_ms``, ``terrain_first_ms``;
- `agro_mj.bench.kernels_bench.bench_kernels`: ``contact_4wheel_us``, ``terrain_query_ns``;
- `agro_mj.bench.analytic.bench_analytic`: ``analytic_step_us``, ``analytic_step_soil_us``,
  ``dlc_rtf_analytic_rk45``, ``dlc_rtf_analytic_lsoda``;
- `agro_mj.bench.sweep.bench_sweep`: ``sweep_runs_per_min_1``, ``sweep_runs_per_min_2``,
  ``sweep_speedup_2``;
- `agro_mj.bench.throughput`: ``physics_floor_ratio`` (`bench_physics_floor`),
  ``sweep_efficiency_1``, ``sweep_efficiency_2`` (`bench_batch_sweep`, batched sweeps);
- `agro_mj.gym.bench`: ``gym_steps_per_s`` ... (`bench_gym`); `agro_mj.bench.vector_env`:
  ``vector_env_steps_per_s``, ``vector_env_steps_per_s_multibody``, ``vector_env_scaling_2``,
  ``prange_scaling_2``, ``vector_env_reset_overhead``, ``vector_env_physics_scaling_2`` ...
  (`bench_vector_env`);
- registered by other packages with `register`:
  ``play_s_per_sim_s``, ``first_play_over_warm``, ``installed_first_play_over_warm`` ... (`viz`,
  when imported: the ``agro-mj`` command line loads it).
"""

from __future__ import annotations

import os
from collections.abc import Callable

import mujoco
import numpy as np

from agro_mj.bench.timing import load_average

BENCHMARKS: list[Callable[..., dict]] = []
"""The benchmarks `run_benchmarks` runs, in order: functions ``fn(quick=False) -> dict``."""


def register(fn: Callable[..., dict]) -> Callable[..., dict]:
    """Add a benchmark ``fn(quick: bool) -> dict of figures`` (once; usable as a decorator)."""
    if fn not in BENCHMARKS:
        BENCHMARKS.append(fn)
    return fn


def run_benchmarks(quick: bool = False, progress: bool = True, only: str | None = None) -> dict:
    """Run every registered benchmark (``only``: those whose name contains it); returns one
    flat dict of figures plus ``machine`` (CPUs, versions, load average before and after)."""
    figures: dict = {}
    before = load_average()
    for fn in BENCHMARKS:
        if only and only not in fn.__name__:
            continue
        if progress:
            print(f"... {fn.__name__}", flush=True)
        figures.update(fn(quick=quick))
    figures["machine"] = {"cpus": os.cpu_count(), "mujoco": mujoco.__version__, "numpy": np.__version__,
                          "load_average_before": before, "load_average_after": load_average()}
    return figures


def _register_builtin() -> None:
    from agro_mj.bench.analytic import bench_analytic
    from agro_mj.bench.kernels_bench import bench_kernels
    from agro_mj.bench.runs import bench_build, bench_runs
    from agro_mj.bench.steps import bench_steps
    from agro_mj.bench.sweep import bench_sweep
    from agro_mj.bench.throughput import bench_batch_sweep, bench_physics_floor
    from agro_mj.bench.vector_env import bench_vector_env
    from agro_mj.gym.bench import bench_gym  # gymnasium is imported when they run

    for fn in (bench_steps, bench_runs, bench_build, bench_kernels, bench_analytic, bench_sweep, bench_gym,
               bench_physics_floor, bench_batch_sweep, bench_vector_env):
        register(fn)


_register_builtin()
