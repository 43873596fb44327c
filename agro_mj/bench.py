"""``agro-mj bench``: step costs and real-time factors, measured in one run.

Machines here are noisy, so every figure is the best of a few repetitions, and ratios are
taken between figures measured back to back in the same process.
"""

from __future__ import annotations

import time

import mujoco
import numpy as np

from agro_mj import constants as C


def _best(fn, repeats: int) -> float:
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def bench_multibody(quick: bool = False) -> dict:
    """mj_step_us (bare MuJoCo step of the same model, compiled loop), mj_step_python_us
    (the same from a Python loop), full_step_us (our step: tyre-soil forces on four wheels,
    chassis controllers, aero), overhead_ratio = full / bare, dlc_rtf_multibody (10 s dlc
    at 1 kHz, simulated time / wall time, everything included)."""
    from agro_mj.drive import MODE_DRIVE, wheel_speed_targets
    from agro_mj.multibody import MultibodyPlant, bare_steps
    from agro_mj.simulation import simulate
    from agro_mj.vehicle import load
    from terrain.presets import load_terrain
    from terrain.soil import get_soil
    from terrain.soilmap import SoilMap

    n = 2000 if quick else 20000
    repeats = 2 if quick else 5
    v = load(C.DEFAULT_VEHICLE)
    plant = MultibodyPlant(v, load_terrain("flat"), SoilMap.uniform(get_soil("hard")))
    omega = wheel_speed_targets(v, 2.0, 0.0, plant.rolling_radius())

    def full():
        plant.reset(speed=2.0)
        plant.advance(n, 0.0, omega, MODE_DRIVE)

    model, data = plant.model, plant.data

    def bare():
        plant.reset(speed=2.0)
        bare_steps(model, data, n)

    def bare_python():
        plant.reset(speed=2.0)
        for _ in range(n):
            mujoco.mj_step(model, data)

    full(), bare()  # compile / warm caches
    t_full = _best(full, repeats) / n * 1e6
    t_bare = _best(bare, repeats) / n * 1e6
    t_py = _best(bare_python, repeats) / n * 1e6
    simulate("dlc", duration=0.5)
    duration = 2.0 if quick else 10.0
    wall = _best(lambda: simulate("dlc", duration=duration), 1 if quick else 3)
    return {
        "mj_step_us": round(t_bare, 3),
        "mj_step_python_us": round(t_py, 3),
        "full_step_us": round(t_full, 3),
        "overhead_ratio": round(t_full / t_bare, 3),
        "dlc_rtf_multibody": round(duration / wall, 1),
    }


def bench_contact(quick: bool = False) -> dict:
    """contact_4wheel_us: one tyre-soil evaluation of four wheels on sandy loam (compiled)."""
    from agro_mj.bench_kernels import contact_loop
    from agro_mj.tyre import MagicFormula
    from agro_mj.vehicle import load
    from terrain.soil import get_soil

    v = load(C.DEFAULT_VEHICLE)
    tyre = MagicFormula.from_tir(v.tyre_path)
    soil = get_soil("sandy_loam").packed
    n = 20000 if quick else 200000
    contact_loop(tyre.packed, soil, v.wheel_radius, v.wheel_width, 10)
    t = _best(lambda: contact_loop(tyre.packed, soil, v.wheel_radius, v.wheel_width, n), 3)
    return {"contact_4wheel_us": round(t / n * 1e6, 3)}


BENCHMARKS = [bench_multibody, bench_contact]


def run_benchmarks(quick: bool = False, progress: bool = True) -> dict:
    """Run every registered benchmark; returns one flat dict of figures."""
    figures: dict = {}
    for fn in BENCHMARKS:
        if progress:
            print(f"... {fn.__name__}", flush=True)
        figures.update(fn(quick=quick))
    figures["machine"] = {"cpus": __import__("os").cpu_count(), "mujoco": mujoco.__version__, "numpy": np.__version__}
    return figures
