"""What every plant hands the compiled run loop (`agro_mj.run.loop`): one `LoopArgs` shape,
and the two calls the loop makes on a plant's own kernel arguments, `plant_observe` and
`plant_advance`.

A plant with compiled kernels (``loop_args()``) returns a `LoopArgs` whose ``kernel`` is a
named tuple of its own type, and registers its compiled implementation of the two calls for
that type (`numba.extending.overload`, in the plant's module): numba picks each plant's
kernel by the type, so one loop body serves every plant and its compiled code is cached.
Called from Python, the two calls raise: they exist only inside compiled code.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import types
from numba.extending import overload

from agro_mj.plants.hfield_sync import HfieldSync, sync_hfield_block


class LoopArgs(NamedTuple):
    """A plant's arrays as the compiled run loop reads and writes them (updated in place)."""

    kernel: tuple
    """The plant's own kernel arguments (a named tuple of its type), read only by its kernels."""
    cmd: np.ndarray
    """The command the loop sets before each row's steps (``CMD_*`` of `agro_mj.plants.layout`)."""
    obs: np.ndarray
    """The observation row `plant_observe` writes (`agro_mj.plants.layout.PLANT_COLUMNS`)."""
    qpos: np.ndarray
    """The MJCF joint positions logged with each row (written by `plant_observe`)."""
    qvel: np.ndarray
    """The MJCF joint velocities logged with each row (written by `plant_observe`)."""
    status: np.ndarray
    """The plant's status after a row's steps (``PS_*`` of `agro_mj.plants.layout`)."""
    warnings: np.ndarray
    """MuJoCo's warning counts after a row's steps (zeros for a plant without MuJoCo)."""
    sync: HfieldSync | None
    """The rut sync's bundle (`agro_mj.plants.hfield_sync.HfieldSync`; `no_sync`'s when no
    ruts are copied into a MuJoCo heightfield), or None for a plant without MuJoCo."""


def plant_observe(kernel) -> None:
    """Write the plant's observation, qpos and qvel into its `LoopArgs` arrays (compiled code only)."""
    raise TypeError("plant_observe is compiled per plant: call it from numba-compiled code")


def plant_advance(n, kernel) -> int:
    """n physics steps of the plant at its current command; the steps done (fewer after a
    fault, which its status names). Compiled code only."""
    raise TypeError("plant_advance is compiled per plant: call it from numba-compiled code")


def ground_synced(sync, margin) -> bool:
    """The ruts copied into MuJoCo's heightfield within ``margin`` [m] of the wheels (True),
    or False when they left its elevation range; True without a heightfield (``sync`` None,
    or `agro_mj.plants.hfield_sync.no_sync`'s).
    Compiled code only."""
    raise TypeError("ground_synced is compiled: call it from numba-compiled code")


def kernel_of(kernel, kind: type) -> bool:
    """Whether the numba type ``kernel`` is the named tuple ``kind`` (for a plant's overloads)."""
    return isinstance(kernel, types.BaseNamedTuple) and kernel.instance_class is kind


@overload(ground_synced, jit_options={"cache": True})
def _ground_synced(sync, margin):
    if isinstance(sync, types.NoneType):
        return lambda sync, margin: True
    return lambda sync, margin: sync_hfield_block(sync, margin)
