"""Every array a plant's compiled loops read: a helper of the tests that compare plants bit
for bit (settled starts, pooled plants)."""

import numpy as np


def loop_arrays(value):
    """Every array inside the nested tuples of a plant's loop arguments (``tuple(plant.loop_args())``)."""
    if isinstance(value, np.ndarray):
        yield value
    elif isinstance(value, tuple):
        for v in value:
            yield from loop_arrays(v)
