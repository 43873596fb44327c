"""Which of many episodes may have reached a terminal event (`agro_mj.run.events`) at their
newest rows: a necessary condition of each terminal rule, evaluated on the last rows of all
episodes at once with the rules' own row tests, so that `agro_mj.run.events.detect` runs only
for the episodes flagged and the first event found is detect's, exactly.

Every rule looks back, never ahead: whether it holds at a row follows from that row and the
rows before it. So an episode checked after every new row, whose checks found nothing so far,
can have a new event only at a row not checked before, or one whose command changed since
(an episode's newest row holds the command of the period before it until the next command
replaces it, `agro_mj.gym.episode_events`): at its last two rows. There each rule needs

- ``rolled_over``: the row tipped (`tipped_rows`) or two wheels unloaded (`unloaded_rows`:
  the chassis on the ground needs them);
- ``bogged_down``: a wheel deeper than its radius (`deep_wheels`), the kernel's report, or the
  chassis box within `CHASSIS_REST` of the ground with the wheels sunk (`sunk_rows`,
  `chassis_clearance`);
- ``sliding``: the row braked (`braked_rows`; an episode that only drives never slides);
- ``left_terrain``: a wheel centre beyond the heightfield (`beyond_rows`);
- ``stuck``: every row of the `STUCK_TIME` window before it driving (`driving_rows`) and the
  travel forward over the window (`forward_travel`) below `STUCK_SPEED` times its length.

Sums and trigonometry computed over other rows than detect's may differ in the last bits:
each measured test has a `MARGIN` of slack (a wider screen, never a missed event).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from agro_mj.constants import WHEELS
from agro_mj.run.events import (CHASSIS_REST, STUCK_SPEED, STUCK_TIME, Rows, beyond_rows, braked_rows,
                                chassis_clearance, deep_wheels, driving_rows, has_edge, sunk_rows,
                                tipped_rows, unloaded_rows, wheel_centres_xy)

MARGIN = 1e-6
"""Slack [m] of the screen's measured tests (clearance, extent, travel) over rounding."""
LAST_COLUMNS = ("x", "y", "z", "roll", "pitch", "yaw", "mode", *(f"{signal}_{w}" for signal in ("fz", "sinkage")
                                                                  for w in WHEELS))
"""The columns the screen reads of the two newest rows (detect's names)."""
WINDOW_COLUMNS = ("t", "mode", "speed_cmd", "travel")
"""The columns the ``stuck`` screen reads over its window: detect's, and ``travel``, the forward
travel [m] from each row to the next (`agro_mj.run.events.forward_travel`; 0 from the newest
row, and from a repeated first row to itself)."""


def screen(last: Rows, window: Rows, complete: np.ndarray, vehicle, terrains: list, extents: np.ndarray,
           kernel_bogged: np.ndarray) -> np.ndarray:
    """Per episode, whether one of its two newest rows may hold a terminal event (module
    docstring). ``last``: the episodes' last two rows, (episodes, 2, columns) with detect's
    names, at least `LAST_COLUMNS`; ``window``: their last rows over at least `STUCK_TIME`
    (`WINDOW_COLUMNS`, the newest last; an episode shorter than the window repeats its first
    row before it);
    ``complete``: whether the window starts at the episode's first row; ``terrains`` each
    episode's `agro_mj.terrain.presets.Terrain` and ``extents`` (episodes, 4) their
    `edge_extent`; ``kernel_bogged``: whether the plant reported a wheel that its soil cannot
    carry. One vehicle for all episodes."""
    flags = kernel_bogged.copy()
    flags |= (tipped_rows(last, vehicle) | unloaded_rows(last) | deep_wheels(last, vehicle).any(axis=-1)
              | braked_rows(last)).any(axis=1)
    flags |= _resting(last, vehicle, terrains) | _beyond(last, vehicle, extents)
    flags |= _stuck(window, complete)
    return flags


def _groups(terrains: list):
    """(terrain, episode indices) of each distinct terrain."""
    seen: dict = {}
    for i, terrain in enumerate(terrains):
        seen.setdefault(id(terrain), (terrain, []))[1].append(i)
    return [(terrain, np.array(idx)) for terrain, idx in seen.values()]


def _resting(last: Rows, vehicle, terrains: list) -> np.ndarray:
    """The chassis box within `CHASSIS_REST` (+ `MARGIN`) of the ground, the wheels sunk."""
    sunk = sunk_rows(last)
    out = np.zeros(sunk.shape[0], dtype=bool)
    if not sunk.any():
        return out
    for terrain, idx in _groups(terrains):
        ep, row = np.nonzero(sunk[idx])
        if ep.size:
            rows = Rows(last.data[idx[ep], row], list(last.index))
            near = chassis_clearance(rows, vehicle, terrain.heightfield) < CHASSIS_REST + MARGIN
            out[idx[ep[near]]] = True
    return out


def edge_extent(terrain) -> tuple[float, float, float, float]:
    """The extent (x0, x1, y0, y1) [m] a robot leaves ``terrain`` beyond, shrunk by `MARGIN`;
    infinite for a terrain without an edge (`agro_mj.run.events.has_edge`)."""
    if not has_edge(terrain):
        return -np.inf, np.inf, -np.inf, np.inf
    x0, x1, y0, y1 = terrain.heightfield.extent
    return x0 + MARGIN, x1 - MARGIN, y0 + MARGIN, y1 - MARGIN


def _beyond(last: Rows, vehicle, extents: np.ndarray) -> np.ndarray:
    """A wheel centre beyond an `edge_extent` (none where every terrain is without an edge)."""
    if not np.isfinite(extents).any():
        return np.zeros(len(extents), dtype=bool)
    wx, wy = wheel_centres_xy(last, vehicle)
    return beyond_rows(wx, wy, tuple(extents[:, k, None] for k in range(4))).any(axis=1)


def _stuck(window: Rows, complete: np.ndarray) -> np.ndarray:
    """Driving over the `STUCK_TIME` before one of the two newest rows with a travel forward
    below `STUCK_SPEED` x its length (+ `MARGIN`); a window that does not reach back
    `STUCK_TIME` flags its episode unless it starts at the episode's first row."""
    out = np.zeros(len(complete), dtype=bool)
    _stuck_windows(window["t"], window["travel"], driving_rows(window), complete, STUCK_TIME, STUCK_SPEED, MARGIN,
                   out)
    return out


@njit(cache=True)
def _stuck_windows(t, travel, driving, complete, stuck_time, stuck_speed, margin, out):
    """`_stuck` of each episode e (row r of its window: time ``t[e, r]`` [s], forward travel to
    the next row ``travel[e, r]`` [m], ``driving[e, r]``): the distance covered summed from
    the window's first row in order, for each of the two newest rows q the last row up to it
    not driving and the last row at least ``stuck_time`` before it, j."""
    episodes, n = t.shape
    covered = np.empty(n)
    for e in range(episodes):
        covered[0] = 0.0
        for r in range(1, n):
            covered[r] = covered[r - 1] + travel[e, r - 1]
        for q in range(n - 2, n):
            last_stop = -1
            for r in range(q + 1):
                if not driving[e, r]:
                    last_stop = r
            before = t[e, q] - stuck_time
            j = -1
            for r in range(n):
                if t[e, r] <= before:
                    j += 1
            if j >= 0:
                slow = covered[q] - covered[j] < stuck_speed * (t[e, q] - t[e, j]) + margin
                out[e] |= last_stop < j and slow
            else:
                out[e] |= not complete[e]
