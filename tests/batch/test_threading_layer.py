"""Which threading layer runs the batched calls (`agro_mj.batch.threading_layer`), and the
settings of one call (`agro_mj.batch.kernels.launch`).

Each layer check runs in a fresh process: numba picks its layer once, at a process's first
parallel call.
"""

import os
import subprocess
import sys

import numba
import pytest

from agro_mj.batch.kernels import launch
from agro_mj.batch.threading_layer import installed_tbb_library

_PROBE = """
import agro_mj.batch
from agro_mj.batch import simulate_many
import numba
simulate_many([dict(scenario="rest", duration=0.05), dict(scenario="rest", duration=0.05)], threads=2)
print(numba.threading_layer())
"""


def _layer(**env) -> str:
    environ = {k: v for k, v in os.environ.items() if k != "NUMBA_THREADING_LAYER"} | env
    done = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True, env=environ, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    return done.stdout.split()[-1]


def test_batched_calls_run_on_tbb_where_it_is_installed():
    """TBB where the ``tbb`` package is installed (a dependency on x86-64 Linux and Windows),
    numba's fork-safe ``workqueue`` otherwise: never GNU OpenMP, which aborts forked sweep
    workers (tests/sweep/test_batch_sweep.py forks a pool after batched calls)."""
    expected = "tbb" if installed_tbb_library() is not None else "workqueue"
    assert _layer() == expected


def test_a_layer_the_user_names_is_kept():
    assert _layer(NUMBA_THREADING_LAYER="workqueue") == "workqueue"


def test_launch_sets_one_call_and_restores_the_process_settings():
    threads, chunk = numba.get_num_threads(), numba.get_parallel_chunksize()
    with pytest.raises(RuntimeError):
        with launch(1):
            assert numba.get_num_threads() == 1 and numba.get_parallel_chunksize() == 1
            raise RuntimeError("a kernel failed")
    assert numba.get_num_threads() == threads and numba.get_parallel_chunksize() == chunk
