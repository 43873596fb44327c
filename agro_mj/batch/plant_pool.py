"""Built plants kept between batched runs (`PlantPool`): a sweep's worker builds a plant (a
multibody plant's model copy and MjData, either plant's bundles: milliseconds) once per robot
of a chunk, not once per run, and hands each later run the plant back in its freshly built state
(`agro_mj.plants.fresh_state`), the same bits a new plant would have.

A plant is reused only for a run that would build the same plant: the same plant class,
vehicle, terrain (by identity), tyre and compiled model (by identity: their caches read an
edited file afresh), the soil map by value, the same physics step and constructor options. A
run with ruts or a ``plant_edit`` always gets a new plant.
"""

from __future__ import annotations

import threading
from collections import OrderedDict

from agro_mj.plants.fresh_state import fresh_state, restore_fresh
from agro_mj.plants.mujoco_model import shared_model
from agro_mj.exact_keys import frozen
from agro_mj.plants.settled_starts import Same, soil_map_key
from agro_mj.run.description import RunDescription, plant_class
from agro_mj.tyre import MagicFormula

POOLED_MODELS = ("multibody", "analytic")
"""The plants a pool keeps (those with a `agro_mj.plants.fresh_state.fresh_state`)."""


class PlantPool:
    """Idle plants by the key of the runs they fit (`key`), at most ``capacity`` in all (the
    plants of the least recently used key are dropped first); thread-safe. ``built`` and
    ``reused`` count the plants handed out (a test's and a profile's view)."""

    def __init__(self, capacity: int = 64):
        self.capacity = capacity
        self._idle: OrderedDict = OrderedDict()
        self._lock = threading.Lock()
        self.built = self.reused = 0

    @staticmethod
    def key(run: RunDescription, sources: tuple | None = None) -> tuple | None:
        """What a plant built for ``run`` depends on (module docstring), or None: never pooled.
        ``sources``: the tyre and compiled model it was built from (None: those a plant built
        now would take)."""
        if run.model not in POOLED_MODELS or run.ruts or run.plant_edit is not None:
            return None
        try:
            options = frozen(run.plant_kwargs())
        except TypeError:  # an option that cannot be keyed
            return None
        if sources is None:  # the plant's `_sources`: the multibody plant's compiled model too
            sources = (MagicFormula.shared(run.vehicle.tyre_path),)
            if run.model == "multibody":
                sources += (shared_model(run.vehicle, run.terrain),)
        return (run.model, Same(run.vehicle), Same(run.terrain), soil_map_key(run.soil_map), frozen(float(run.dt)),
                options, tuple(Same(s) for s in sources))

    def take(self, run: RunDescription):
        """A plant for ``run`` in its freshly built state: an idle one of its key, else a new one."""
        key = self.key(run)
        with self._lock:
            idle = self._idle.get(key) if key is not None else None
            plant = idle.pop() if idle else None
            if idle is not None and not idle:
                del self._idle[key]
        if plant is not None:
            restore_fresh(plant, plant.pool_entry[1])
            plant.soil_map = run.soil_map  # equal by value to the one it was built with
            self.reused += 1
            return plant
        plant = plant_class(run.model)(run.vehicle, run.terrain, run.soil_map, dt=run.dt, **run.plant_kwargs())
        self.built += 1
        if key is not None:
            state = fresh_state(plant)
            if state is not None:  # kept with the plant, for `give_back`
                plant.pool_entry = (self.key(run, plant._sources()), state)
        return plant

    def give_back(self, plant) -> None:
        """``plant`` (from `take`, its run finished) is idle again; a plant this pool would not
        keep is ignored (so is one given back twice)."""
        entry = getattr(plant, "pool_entry", None)
        if entry is None:
            return
        key = entry[0]
        with self._lock:
            idle = self._idle.setdefault(key, [])
            if any(p is plant for p in idle):
                return
            idle.append(plant)
            self._idle.move_to_end(key)
            while sum(len(v) for v in self._idle.values()) > self.capacity:  # no list is empty
                oldest = next(iter(self._idle))
                self._idle[oldest].pop(0)
                if not self._idle[oldest]:
                    del self._idle[oldest]

    def __len__(self) -> int:
        """The idle plants."""
        with self._lock:
            return sum(len(v) for v in self._idle.values())
