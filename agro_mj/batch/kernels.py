"""Many robots in one compiled call: numba ``prange`` over robots, each running its own rows.

Every robot brings its own plant (for the multibody plant its own ``MjModel`` copy and
``MjData``: the compiled loop writes the model's sensor-disable flag between steps, so robots
never share a model), its own driver bundle and its own log buffers; a thread only ever
touches one robot's memory, so robots run on numba's threads without locks. The kernels are
``nogil``: MuJoCo's warning handler may take the GIL from a worker thread.

Per robot ``j``: ``ints[j]`` = (k0, k1, n_rows, substeps, pass, log row), ``floats[j]`` =
(output rate [Hz], time offset [s], rear-axle offset [m]); ``robots[j]`` = its `Robot` (the
arrays and bundles `agro_mj.run.loop.run_rows` hands the row loop); ``out[j]`` receives its
(next log row, next row, stop code, steps done). ``prange``'s index is unsigned: a typed list
is indexed with it cast to a signed integer (``np.int64(j)``; the index is below the list's
length, so the cast is exact). Robots are handed out one at a time (`parallel_chunksize` 1),
so a robot that stops early frees its thread for the next.

The robots travel as a numba typed list, which a call unboxes at once (a Python list would be
typed item by item on every call, some 50 µs a robot). The list is built in compiled code
(`robot_list`, one robot a call), so that its implementation for the robots' type is compiled
once and cached on disk with the kernels, not in every process. (Handing the builder a tuple
of many robots, indexed in a loop, made numba copy the whole robot in every branch of the
index: a minute of compiling for the analytic plant, many for the multibody one.)
"""

from __future__ import annotations

import threading
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from typing import NamedTuple

import numba
import numpy as np
from numba import njit, prange, typed
from numba.core.errors import NumbaPendingDeprecationWarning

from agro_mj.driver import PackedDriver
from agro_mj.plants.libmujoco import mujoco_timer_off
from agro_mj.plants.loop_contract import LoopArgs
from agro_mj.run.loop import plant_rows


class Robot(NamedTuple):
    """One robot of a batch: its plant and driver bundles and its log buffers (`agro_mj.run.loop.run_rows`)."""

    plant: LoopArgs
    driver: PackedDriver
    log: np.ndarray
    """The result table's rows (`agro_mj.run.loop`'s ``LOG_*`` columns)."""
    poses: np.ndarray
    """The MJCF qpos of each row."""
    rates: np.ndarray
    """The MJCF qvel of each row."""
    status: np.ndarray
    """The plant's status ``PS_*`` after each row's steps."""
    warnings: np.ndarray
    """MuJoCo's warning counts after each row's steps."""


@njit(cache=True, parallel=True, nogil=True)
def rows_batch(robots, ints, floats, out):
    """Each robot's rows on its plant (module docstring), by the one loop body of the compiled
    plants (`agro_mj.run.loop.plant_rows`)."""
    for j in prange(ints.shape[0]):
        r = robots[np.int64(j)]
        n = ints[j]
        f = floats[j]
        i, k, stop, done = plant_rows(n[0], n[1], n[2], f[0], n[3], f[1], f[2], n[4], n[5], r.plant, r.driver, r.log,
                                      r.poses, r.rates, r.status, r.warnings)
        out[j, 0], out[j, 1], out[j, 2], out[j, 3] = i, k, stop, done


@njit(cache=True)
def _new_list(robot):
    out = typed.List()
    out.append(robot)
    return out


@njit(cache=True)
def _append(out, robot):
    out.append(robot)


def robot_list(items: list):
    """A typed list of ``items`` (robots of one numba type), built in compiled code one robot a
    call (a few µs each to unbox)."""
    out = _new_list(items[0])
    for robot in items[1:]:
        _append(out, robot)
    return out


LAUNCH = threading.Lock()
"""Held for every batched call: numba's ``workqueue`` layer (the fork-safe fallback,
`agro_mj.batch.threading_layer`) aborts the process when two Python threads launch parallel
kernels at once, and the thread count and chunk size are the process's; so calls from threads
(an executor's, a learner's) take turns, each with all its numba threads."""


@contextmanager
def launch(threads: int) -> Iterator[None]:
    """The settings of one batched call: its turn (`LAUNCH`), ``threads`` numba threads,
    robots handed out one at a time (``parallel_chunksize`` 1: a thread that finishes its
    robot, or runs on a faster core, takes the next, so a call lasts its work over the
    threads, not its slowest thread's even share) and MuJoCo's timer off; the process's
    settings are restored after it."""
    with LAUNCH:
        saved_threads = numba.get_num_threads()
        numba.set_num_threads(threads)
        saved_chunk = numba.set_parallel_chunksize(1)
        try:
            with mujoco_timer_off():
                yield
        finally:
            numba.set_parallel_chunksize(saved_chunk)
            numba.set_num_threads(saved_threads)


def quietly(kernel, *args) -> None:
    """Call a kernel; numba's note that tuples of arrays inside were once lists is not ours."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NumbaPendingDeprecationWarning)
        kernel(*args)
