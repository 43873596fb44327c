"""Settled starts shared by plants that settle alike (`SettledStarts`).

A plant's `agro_mj.plants.base.TyreSoilPlant.reset` solves the robot's static pose and lets it
settle in its own physics before t = 0: tens of milliseconds of work that, for a given plant
and start pose, always ends in the same state. The runs of a batch that differ only in what
happens after t = 0 (the speed, the driver, the duration) share it: the first plant to settle
leaves a copy of its whole state here, and every other plant with the same `start_key`
restores that copy instead of settling again, bit for bit what its own settle would give.

The key holds everything the settled state depends on: the plant's class and physics step,
the vehicle and the heightfield (by identity, the convention of the compiled-model cache
`agro_mj.plants.mujoco_model`: a heightfield is taken as unchanged once a plant was built on
it), the soil map by value, every constructor option, and the start (x, y, yaw). A plant
with ruts (its ground changes while it settles) or edited after construction (the run's
``plant_edit``) has no key and always settles itself.
"""

from __future__ import annotations

import dataclasses

import numpy as np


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


def frozen(value):
    """``value`` as a hashable key: numbers by type and bits (-0.0 is not 0.0), sequences and
    arrays as tuples of their items, mappings as sorted item tuples; `TypeError` for anything
    else unhashable."""
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float):
        return "float", value.hex()
    if isinstance(value, (bool, int)):
        return type(value).__name__, value
    if isinstance(value, dict):
        return ("dict", tuple(sorted((k, frozen(v)) for k, v in value.items())))
    if isinstance(value, (list, tuple, np.ndarray)):
        return (type(value).__name__, tuple(frozen(v) for v in value))
    hash(value)
    return value


def plant_inputs(plant_class, vehicle, heightfield, soil_map, dt: float, options: dict) -> tuple | None:
    """The construction part of a plant's `start_key`: class, vehicle, heightfield, soil map,
    physics step [s] and the constructor options (``options``: name -> value); None when an
    option cannot be part of a key (then the plant always settles itself)."""
    try:
        return plant_class, Same(vehicle), Same(heightfield), soil_map_key(soil_map), frozen(float(dt)), frozen(options)
    except TypeError:
        return None


def start_key(inputs: tuple, x: float, y: float, yaw: float) -> tuple:
    """The key of a plant's settled start at (x, y) [m], heading ``yaw`` [rad]."""
    return inputs, frozen((float(x), float(y), float(yaw)))


class SettledStarts:
    """The settled starts of one batch of runs, by `start_key`; ``hits`` and ``misses`` count
    the look-ups (a test's and a profile's view)."""

    def __init__(self):
        self._states: dict = {}
        self.hits = self.misses = 0

    def get(self, key):
        """The state saved under ``key``, or None."""
        state = self._states.get(key)
        if state is None:
            self.misses += 1
        else:
            self.hits += 1
        return state

    def put(self, key, state) -> None:
        """Keep ``state`` (the plant's own copy: `TyreSoilPlant` never hands out its arrays) under ``key``."""
        self._states[key] = state

    def __len__(self) -> int:
        return len(self._states)
