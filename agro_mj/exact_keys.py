"""Exact, hashable keys of parameter values, for the caches that hand one result to equal
inputs (the settled starts of `agro_mj.plants.settled_starts`, the tip-over of
`agro_mj.vehicle.statics`): equal keys only where every number has the same type and bits."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

import numpy as np


def frozen(value):
    """``value`` as a hashable key: numbers by type and bits (-0.0 is not 0.0), sequences and
    arrays as tuples of their items, mappings as sorted item tuples, dataclasses by type and
    fields; `TypeError` for anything else unhashable."""
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float):
        return "float", value.hex()
    if isinstance(value, (bool, int)):
        return type(value).__name__, value
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return (type(value).__qualname__,
                tuple((f.name, frozen(getattr(value, f.name))) for f in dataclasses.fields(value)))
    if isinstance(value, Mapping):
        return ("dict", tuple(sorted((k, frozen(v)) for k, v in value.items())))
    if isinstance(value, (list, tuple, np.ndarray)):
        return (type(value).__name__, tuple(frozen(v) for v in value))
    hash(value)
    return value
