"""Which of numba's threading layers runs the batched calls (`agro_mj.batch.kernels`).

A sweep forks its pool workers from a process that may have run batched calls, and GNU
OpenMP (numba's ``omp`` layer on Linux) aborts a forked child that starts a parallel region;
so unless ``NUMBA_THREADING_LAYER`` names one, agro-mj asks numba for a fork-safe layer
(``forksafe``: TBB, else Intel OpenMP, else numba's own ``workqueue``).

TBB is the one to have. On the 2-core test machine one batched call of 64 analytic robots on
2 threads took 4.7-6.4 ms on TBB against 6.1-8.4 ms on ``workqueue`` (best of each, three
processes of each layer taken in turn; ``workqueue``'s calling thread hands every call to its
pool and sleeps, and its pool threads wake for it, so even 1 thread pays a hand-off), and
scaled 1.7-1.9x from 1 thread to 2 against 1.3-1.6x. The ``tbb`` package (oneTBB) is a
dependency on the machines it has wheels for; its wheel puts ``libtbb.so.12`` in the
environment's ``lib`` folder, where numba's TBB layer does not look unless the library is
already loaded, so `prefer_tbb` loads it from there first. Where TBB is missing numba falls
back to ``workqueue``: everything works, slower. (PyPI's ``tbb`` wheels carry Intel's Simplified
Software License: free to use and redistribute unmodified.)
"""

from __future__ import annotations

import ctypes
import importlib.metadata
import os
import sys

import numba

_TBB_LIBRARY = {"linux": "libtbb.so.12", "darwin": "libtbb.12.dylib", "win32": "tbb12.dll"}
"""The TBB runtime's file name by platform, as numba opens it."""


def installed_tbb_library() -> str | None:
    """The path of the TBB runtime installed with the ``tbb`` package, or None."""
    name = _TBB_LIBRARY.get(sys.platform)
    try:
        files = importlib.metadata.files("tbb") or []
    except importlib.metadata.PackageNotFoundError:
        return None
    for file in files:
        if file.name == name:
            path = str(file.locate())
            if os.path.exists(path):
                return os.path.realpath(path)
    return None


def prefer_tbb() -> None:
    """Ask numba for a fork-safe layer (module docstring) unless ``NUMBA_THREADING_LAYER`` is
    set, with the installed TBB runtime loaded so that numba finds it. Call before the first
    parallel call of the process."""
    if numba.config.THREADING_LAYER != "default" or "NUMBA_THREADING_LAYER" in os.environ:
        return
    numba.config.THREADING_LAYER = "forksafe"
    path = installed_tbb_library()
    if path is not None:
        try:
            ctypes.CDLL(path, mode=ctypes.RTLD_GLOBAL)
        except OSError:  # a broken install: numba falls back to workqueue
            pass
