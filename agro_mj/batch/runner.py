"""`simulate_many`: many runs, their rows advanced together in compiled parallel calls.

Runs are described first (all of them: bad input is refused before any physics, naming the
run), then each gets its own plant and buffers (`agro_mj.run.stepper.RunStepper`). The runs
whose driver and plant have compiled kernels (the built-in drivers on the multibody plant or
the analytic plant's fixed-step integrator) go in batches: every round starts a pass of each
run that has one left, and runs the whole pass of all of them in one call of
`agro_mj.batch.kernels` (robots whose compiled arguments have the same numba types share a
call: same plant, same kind of driver, ruts on or off). A robot that stops early (an event
ends nothing inside the loop; a fault, a non-finite command or its duration does) drops out
of its call and frees its thread. The other runs (a Python driver, an ODE integrator) run
one after another in this process. Every run's rows go through the same stages as
`agro_mj.simulate`, so its `Result` is the same to the last bit. Runs whose plants would
settle alike before t = 0 (same plant, ground and start, e.g. a sweep over speeds) settle
once: the others restore that state (`agro_mj.plants.settled_starts`), the same bits; the
starts are kept for the process (`SETTLED_STARTS`), so a sweep's later chunks on a worker
restore them too. The plants are kept too (`PLANTS`, `agro_mj.batch.plant_pool`): a run gets
an idle plant of its kind back in its freshly built state instead of building one.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numba
import numpy as np

from agro_mj.batch.kernels import Robot, launch, quietly, robot_list, rows_batch
from agro_mj.batch.plant_pool import PlantPool
from agro_mj.checks import InputError, number
from agro_mj.plants.settled_starts import SettledStarts
from agro_mj.run.description import RunDescription, describe
from agro_mj.run.loop import after_rows
from agro_mj.run.result import Result
from agro_mj.run.simulation import SimulationError, checked
from agro_mj.run.stepper import RunStepper

SETTLED_STARTS = SettledStarts()
"""The settled starts of this process's batched runs (the latest 64; `agro_mj.simulate` alone
always settles its own plant)."""

PLANTS = PlantPool()
"""The built plants of this process's batched runs, idle between runs (the latest 64)."""

RUN_ONLY_KEYS = ("driver",)
"""Keys of a run's ``simulate`` keyword dict that are not part of its description."""


def max_threads() -> int:
    """The most threads a batched call may use (numba's thread pool size)."""
    return int(numba.config.NUMBA_NUM_THREADS)


def check_threads(threads, name: str = "threads") -> int:
    """``threads`` as an int in 1 .. `max_threads` (None: all of them); `InputError` naming
    ``name`` otherwise."""
    if threads is None:
        return max_threads()
    return int(number(name, threads, 1, max_threads(), integer=True, why="numba's thread pool, NUMBA_NUM_THREADS"))


def simulate_many(runs: Sequence, threads: int | None = None, raise_errors: bool = False) -> list[Result]:
    """Simulate every run of ``runs`` (each a `RunDescription` or a dict of `agro_mj.simulate`
    keywords, ``scenario`` among them, ``driver`` allowed) and return their `Result` objects
    in order, each identical to ``simulate`` of that run alone (module docstring).

    ``threads``: numba threads of the batched calls (1 .. `max_threads`; None: all). A run that
    a fault stops comes back as its partial result with ``error`` set (``raise_errors``: raise
    the first such run's `agro_mj.SimulationError` after all runs finished). Bad input (a run
    that is neither, a description `describe` refuses, bad ``threads``) raises
    `agro_mj.checks.InputError` naming ``runs[i]`` or ``threads`` before anything runs."""
    threads = check_threads(threads)
    if isinstance(runs, (str, bytes, Mapping)) or not isinstance(runs, Sequence):
        raise InputError("runs", runs, "not a sequence of runs",
                         "a list of RunDescription objects or of simulate() keyword dicts")
    jobs = [_described(j, run) for j, run in enumerate(runs)]
    # runs alike settle once, on plants built once
    steppers = [RunStepper(run, driver, starts=SETTLED_STARTS, plant=PLANTS.take(run)) for run, driver in jobs]
    batched = [s for s in steppers if s.bundle is not None]  # a built-in driver on compiled kernels
    alone = [s for s in steppers if s not in batched]
    advance_together(batched, threads)
    for s in alone:
        while s.passes_left:
            s.start_pass()
            while s.pass_open:
                s.step_rows()
    results = []
    first_error = None
    for s in steppers:
        try:
            results.append(checked(s))
            PLANTS.give_back(s.plant)  # a plant that faulted is not reused
        except SimulationError as exc:
            results.append(exc.result)
            first_error = first_error or exc
    if raise_errors and first_error is not None:
        raise first_error
    return results


def _described(j: int, run) -> tuple[RunDescription, object]:
    """(description, driver or None) of ``runs[j]``; `InputError` naming ``runs[j]``."""
    if isinstance(run, RunDescription):
        return run, None
    if not isinstance(run, Mapping) or "scenario" not in run:
        raise InputError(f"runs[{j}]", run, "neither a RunDescription nor a simulate() keyword dict",
                         "a RunDescription, or a dict with 'scenario' and simulate()'s keywords")
    kwargs = dict(run)
    driver = kwargs.pop("driver", None)
    if driver is not None and not callable(driver):
        raise InputError(f"runs[{j}].driver", driver, "not callable", "a callable driver(DriverInput) -> Command")
    if "progress" in kwargs:
        raise InputError(f"runs[{j}].progress", kwargs["progress"], "a batch has no per-run progress bar",
                         "leave it out")
    try:
        return describe(kwargs.pop("scenario"), **kwargs), driver
    except InputError as exc:
        raise InputError(f"runs[{j}].{exc.name}", exc.value, exc.problem, exc.allowed, exc.unit) from exc
    except TypeError as exc:
        raise InputError(f"runs[{j}]", run, str(exc), "simulate()'s keywords") from exc


def advance_together(steppers: list[RunStepper], threads: int) -> None:
    """Run every pass of every stepper, all pending passes of a round in batched calls."""
    active = [s for s in steppers if s.passes_left]
    while active:
        groups: dict = {}
        for s in active:
            s.start_pass()
            if not s.pass_open:  # the settle before t = 0 faulted: the run ends there
                continue
            robot = robot_args(s)
            groups.setdefault((s.plant.name, type_key(robot)), []).append((s, robot))
        for members in groups.values():
            _call(rows_batch, members, threads)
        active = [s for s in active if s.passes_left]


def type_key(value):
    """A key that is equal for two values of the same numba type, cheaply: arrays by dtype,
    dimensions, layout, writeability and alignment, tuples by class and item by item, Python
    numbers by type, anything else by `numba.typeof` (which costs some milliseconds for a
    robot's nested tuples of arrays)."""
    if isinstance(value, tuple):
        return type(value), tuple(type_key(v) for v in value)
    if isinstance(value, np.ndarray):
        flags = value.flags
        layout = "C" if flags.c_contiguous else "F" if flags.f_contiguous else "A"
        return value.dtype, value.ndim, layout, flags.writeable, flags.aligned
    if type(value) in (bool, float) or (type(value) is int and -(2 ** 63) <= value < 2 ** 63):
        return type(value)
    return numba.typeof(value)


def robot_args(s: RunStepper) -> Robot:
    """The stepper's compiled-loop arguments that are arrays or bundles (`agro_mj.batch.kernels.Robot`)."""
    return Robot(s.plant.loop_args(), s.bundle, s.log, s.poses, s.rates, s.status, s.warning_counts)


def _call(kernel, members: list, threads: int) -> None:
    """One batched call of ``kernel`` over ``members`` ((stepper, robot arguments) pairs); each
    stepper takes its outcome."""
    ints = np.zeros((len(members), 6), dtype=np.int64)
    floats = np.zeros((len(members), 3))
    for j, (s, _) in enumerate(members):
        k0, k1, n_rows, rate, substeps, t_offset, x_rear, p, i = s.rows_args()[:9]
        ints[j] = k0, k1, n_rows, substeps, p, i
        floats[j] = rate, t_offset, x_rear
    out = np.zeros((len(members), 4), dtype=np.int64)
    robots = robot_list([robot for _, robot in members])
    with launch(min(threads, len(members))):
        quietly(kernel, robots, ints, floats, out)
    for (s, _), (i, k_next, stop, done) in zip(members, out.tolist()):
        s.take_rows(*after_rows(s.plant, i, k_next, stop, done, s.run.substeps, s.status))
