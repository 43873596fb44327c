"""Settled starts shared by plants that settle alike (`SettledStarts`).

A plant's `agro_mj.plants.base.TyreSoilPlant.reset` solves the robot's static pose and lets it
settle in its own physics before t = 0: tens of milliseconds of work that, for a given plant
and start pose, always ends in the same state. The runs of a batch that differ only in what
happens after t = 0 (the speed, the driver, the duration) share it: the first plant to settle
leaves a copy of its whole state here, and every other plant with the same `start_key`
restores that copy instead of settling again, bit for bit what its own settle would give. So
does the same plant's later reset (a run's next pass, an environment's next episode): a settle
starts from nothing the plant kept. The copies are `agro_mj.plants.fresh_state.copy_state`'s.

The key holds everything the settled state depends on: the plant's class and physics step,
the vehicle and the heightfield (by identity, the convention of the compiled-model cache
`agro_mj.plants.mujoco_model`: a heightfield is taken as unchanged once a plant was built on
it), the tyre and the compiled model it was built from (by identity: both caches read an
edited file afresh, so an edit is another key), the soil map by value, every constructor
option, and the start (x, y, yaw). A plant with ruts (its ground changes while it settles) or
edited after construction (the run's ``plant_edit``) has no key and always settles itself.
`SettledStarts` keeps the latest ``capacity`` starts (`agro_mj.batch.simulate_many` keeps one
for the process, so the chunks of a sweep on one worker settle once).
"""

from __future__ import annotations

import dataclasses
from collections import OrderedDict

import numpy as np

from agro_mj.exact_keys import frozen


class Same:
    """An object compared and hashed by identity inside a key (holding it keeps its id unique)."""

    __slots__ = ("obj",)

    def __init__(self, obj):
        self.obj = obj

    def __eq__(self, other) -> bool:
        return isinstance(other, Same) and other.obj is self.obj

    def __hash__(self) -> int:
        return id(self.obj)


def soil_map_key(soil_map) -> tuple:
    """A soil map by value: its soils' fields, grid, spacing, origin and mode."""
    field = np.ascontiguousarray(soil_map.field)
    soils = [(type(s), tuple(getattr(s, f.name) for f in dataclasses.fields(s))) for s in soil_map.soils]
    return (frozen(soils), field.shape, field.dtype.str,
            field.tobytes(), frozen((soil_map.spacing, soil_map.origin)), soil_map.mode)


def plant_inputs(plant_class, vehicle, heightfield, soil_map, dt: float, sources: tuple,
                 options: dict) -> tuple | None:
    """The construction part of a plant's `start_key`: class, vehicle, heightfield, soil map,
    physics step [s], the shared objects it was built from (``sources``: its tyre, its compiled
    model; by identity) and the constructor options (``options``: name -> value, last); None
    when an option cannot be part of a key (then the plant always settles itself)."""
    try:
        return (plant_class, Same(vehicle), Same(heightfield), soil_map_key(soil_map), frozen(float(dt)),
                tuple(Same(s) for s in sources), frozen(options))
    except TypeError:
        return None


def start_key(inputs: tuple, x: float, y: float, yaw: float) -> tuple:
    """The key of a plant's settled start at (x, y) [m], heading ``yaw`` [rad]."""
    return inputs, frozen((float(x), float(y), float(yaw)))


class SettledStarts:
    """Settled starts by `start_key`, the latest ``capacity`` of them (the oldest used is dropped
    first); ``hits`` and ``misses`` count the look-ups (a test's and a profile's view)."""

    def __init__(self, capacity: int = 64):
        self._states: OrderedDict = OrderedDict()
        self.capacity = capacity
        self.hits = self.misses = 0

    def get(self, key):
        """The state saved under ``key``, or None."""
        state = self._states.get(key)
        if state is None:
            self.misses += 1
        else:
            self.hits += 1
            self._states.move_to_end(key)
        return state

    def put(self, key, state) -> None:
        """Keep ``state`` (the plant's own copy: `TyreSoilPlant` never hands out its arrays) under ``key``."""
        self._states[key] = state
        self._states.move_to_end(key)
        while len(self._states) > self.capacity:
            self._states.popitem(last=False)

    def __len__(self) -> int:
        return len(self._states)
