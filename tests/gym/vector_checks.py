"""Checks shared by the vectorised environment's tests: one step of ours against one of
Gymnasium's ``SyncVectorEnv``."""

import numpy as np


def assert_same_infos(a: dict, b: dict) -> None:
    """Two vector infos: the same keys (masks included), equal arrays of equal dtype."""
    assert sorted(a) == sorted(b)
    for key in a:
        assert a[key].dtype == b[key].dtype, key
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)


def assert_same_step(ours: tuple, theirs: tuple) -> None:
    """Two ``step`` results (obs, reward, terminated, truncated, info): observations,
    rewards and end flags equal (the infos: `assert_same_infos`, where wanted)."""
    for a, b in zip(ours[:4], theirs[:4]):
        np.testing.assert_array_equal(a, b)
