"""A built plant back to the state its constructor left (`fresh_state`, `restore_fresh`), so a
pool of plants (`agro_mj.batch.plant_pool`) can run one run after another on the same plant
and give each the bits a newly built plant would.

What a run changes in a plant: the arrays its compiled loops write (`TyreSoilPlant._state_arrays`),
its mechanics (``_mechanics_state``; the multibody plant: all of MjData, the camber hinges'
equality data in its model, the MuJoCo warning's text; the analytic plant: its state, clock,
scratch and solver counts), the sensor tap (rows, control, pass starts) and a few Python values
(resets counted, the rolling spins kept, the shared settled starts, the ruts' dirty flag, the
settle's results). A plant with ruts (its ground changes) is not restored: it has no fresh
state. `copy_state` and `restore_state` also carry the settled starts
(`agro_mj.plants.settled_starts`).
"""

from __future__ import annotations

import numpy as np

from agro_mj.plants.sensor_tap import N_TAP

SETTLE_RESULTS = ("settle_time", "start_equilibrium", "settle_fault")
"""What a plant's first reset adds to it (a fresh plant has none of them)."""


def copy_state(plant) -> tuple:
    """Copies of what ``plant``'s compiled loops and settle write: its shared state's arrays
    (`TyreSoilPlant._state_arrays`) and its mechanics (``_mechanics_state``)."""
    return [a.copy() for a in plant._state_arrays()], plant._mechanics_state()


def restore_state(plant, state) -> None:
    """``plant`` back to a `copy_state` copy (of itself or of a plant built alike), in place: its
    arrays keep their addresses, so the views its compiled loops read stay valid."""
    arrays, mechanics = state
    plant._restore_mechanics(mechanics)
    for a, saved in zip(plant._state_arrays(), arrays, strict=True):
        a[...] = saved


def fresh_state(plant):
    """A copy of ``plant``'s state as its constructor left it (call it right after building),
    or None when the plant cannot be restored (ruts: its ground changes)."""
    if plant.ruts is not None or plant._resets or hasattr(plant, "settle_time"):
        return None
    return copy_state(plant), plant.sensor_tap.reference.copy()


def restore_fresh(plant, state) -> None:
    """``plant`` back to a `fresh_state` copy of itself (`restore_state`)."""
    copied, reference = state
    restore_state(plant, copied)
    tap = plant.sensor_tap
    tap.reference = reference.copy()
    tap.rows = np.zeros((0, N_TAP))
    tap.ctl[:] = 0
    tap.pass_starts = []
    plant._resets = 0
    plant._spins = {}
    plant.settled_starts = None
    plant.hfield_dirty = False
    for name in SETTLE_RESULTS:
        plant.__dict__.pop(name, None)
