"""MuJoCo for numba-compiled code: ``libmujoco``'s step functions called by symbol name on the
model and data pointers (so compiled loops can be cached on disk), its process-global timer
callback off while they run, and the model's sensor-disable flag as an array they can write."""

from __future__ import annotations

import ctypes
import os
from contextlib import contextmanager

import llvmlite.binding as llvm
import mujoco
import numpy as np
from numba import njit, types


def _libmujoco() -> str:
    """The path of libmujoco, whose symbols numba-compiled code calls (resolved by name, so
    the compiled loop can be cached on disk)."""
    folder = os.path.dirname(mujoco.__file__)
    names = sorted(n for n in os.listdir(folder) if n.startswith("libmujoco.so"))
    if not names:
        raise RuntimeError(f"libmujoco shared library not found in {folder}")
    return os.path.join(folder, names[-1])


_LIBMUJOCO = _libmujoco()
llvm.load_library_permanently(_LIBMUJOCO)
# mjModel* and mjData* passed as integers (MjModel._address): same ABI as pointers
mj_step1 = types.ExternalFunction("mj_step1", types.void(types.intp, types.intp))
mj_step2 = types.ExternalFunction("mj_step2", types.void(types.intp, types.intp))
SENSORS_OFF = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
_TIMER = ctypes.c_void_p.in_dll(ctypes.CDLL(_LIBMUJOCO), "mjcb_time")


@contextmanager
def mujoco_timer_off():
    """MuJoCo's profiling timer callback (``mjcb_time``, process-global) off while the compiled
    loops run: it reads the clock some 20 times per step (about 1 µs of a 6 µs step here) for
    ``MjData.timer``, which no result uses. Restored afterwards, so ``MjData.timer`` works for
    any other MuJoCo code."""
    saved = _TIMER.value
    _TIMER.value = None
    try:
        yield
    finally:
        _TIMER.value = saved


def disable_flags(model: mujoco.MjModel) -> np.ndarray:
    """An int32 view (1,) of ``model.opt.disableflags`` for the compiled loop, which turns
    MuJoCo's sensors off for the steps whose sensor values nothing reads (the observation
    reads the accelerometer after a control period's last step; the dynamics never read
    sensors). Found by probing the option struct's memory (from its ``gravity`` field on) and
    checked by writing through it; a scratch array (sensors always on) when that fails."""
    start = model.opt.gravity.ctypes.data
    words = np.ctypeslib.as_array((ctypes.c_int32 * 256).from_address(start))
    saved = model.opt.disableflags
    hits = None
    for probe in (0x2A5A5A5A, 0x13572468, 0x0F0F0F0F):
        model.opt.disableflags = probe
        found = set(np.flatnonzero(words == probe).tolist())
        hits = found if hits is None else hits & found
    model.opt.disableflags = saved
    if len(hits) == 1:
        view = np.ctypeslib.as_array((ctypes.c_int32 * 1).from_address(start + 4 * hits.pop()))
        view[0] = saved ^ SENSORS_OFF
        works = model.opt.disableflags == saved ^ SENSORS_OFF
        view[0] = saved
        if works:
            return view
    return np.array([saved], dtype=np.int32)


mj_step = types.ExternalFunction("mj_step", types.void(types.intp, types.intp))


@njit(cache=True)
def _bare(pm, pd, n):
    for _ in range(n):
        mj_step(pm, pd)


def bare_steps(model: mujoco.MjModel, data: mujoco.MjData, n: int, timer: bool = False) -> None:
    """n plain ``mj_step`` calls from compiled code (the benchmark's reference step), with
    MuJoCo's timer callback off as the plant's loop runs it (``timer``: on, MuJoCo's default)."""
    if timer:
        _bare(model._address, data._address, n)
        return
    with mujoco_timer_off():
        _bare(model._address, data._address, n)
