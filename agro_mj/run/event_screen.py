"""Which of many episodes may have reached a terminal event (`agro_mj.run.events`) at their
newest rows: a necessary condition of each terminal rule, evaluated on the last rows of all
episodes at once with the rules' own row tests, so that `agro_mj.run.events.detect` runs only
for the episodes flagged and the first event found is detect's, exactly.

Every rule looks back, never ahead: whether it holds at a row follows from that row and the
rows before it. So an episode checked after every new row, whose checks found nothing so far,
can have a new event only at a row not checked before, or one whose command changed since
(an episode's newest row holds the command of the period before it until the next command
replaces it, `agro_mj.gym.episode_events`): at its last two rows. There each rule needs

- ``rolled_over``: the row tipped (`tipped_rows`), or two wheels unloaded (`unloaded_rows`)
  with the chassis box on the ground (`chassis_clearance` below 0);
- ``bogged_down``: a wheel deeper than its radius (`deep_wheels`), the kernel's report, or the
  chassis box within `CHASSIS_REST` of the ground with the wheels sunk (`sunk_rows`,
  `chassis_clearance`);
- ``sliding``: the row braked (`braked_rows`; an episode that only drives never slides);
- ``left_terrain``: a wheel centre beyond the heightfield (`beyond_rows`);
- ``stuck``: every row of the `STUCK_TIME` window before it driving (`driving_rows`) and the
  travel forward over the window (`forward_travel`) below `STUCK_SPEED` times its length.

Sums and trigonometry computed over other rows than detect's may differ in the last bits:
each measured test has a `MARGIN` of slack (a wider screen, never a missed event).

The tests of one episode's newest rows are compiled (`screen_episode`, which the vectorised
environment runs on the robot's thread after its physics), with the rules' own constants
(`screen_constants`); only the chassis box's clearance, which reads the terrain's heightfield,
runs in NumPy (`resting`), for the rows `screen_episode` marks: sunk rows, and rows with two
wheels unloaded (every episode's first row among them: no wheel load is known before the
first step), where the one test within `CHASSIS_REST` of the ground covers both rules. The
tests are the rules' row tests of `agro_mj.run.events` (`tipped_rows`, `unloaded_rows`,
`deep_wheels`, `braked_rows`, `sunk_rows`, `wheel_centres_xy` with `beyond_rows`,
`driving_rows`) written for one row (`tests/gym/test_event_screen.py` checks them against those
on random rows).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from agro_mj.constants import WHEELS
from agro_mj.physics.drivetrain import MODE_BRAKE, MODE_DRIVE
from agro_mj.run.events import (CHASSIS_REST, STUCK_MIN_COMMAND, STUCK_SPEED, STUCK_TIME, Rows, chassis_clearance,
                                has_edge)

MARGIN = 1e-6
"""Slack [m] of the screen's measured tests (clearance, extent, travel) over rounding."""
LAST_COLUMNS = ("x", "y", "z", "roll", "pitch", "yaw", "mode", *(f"{signal}_{w}" for signal in ("fz", "sinkage")
                                                                  for w in WHEELS))
"""The columns the screen reads of the two newest rows (detect's names)."""
WINDOW_COLUMNS = ("t", "mode", "speed_cmd", "travel")
"""The columns the ``stuck`` screen reads over its window: detect's, and ``travel``, the forward
travel [m] from each row to the next (`agro_mj.run.travel.forward_travel`; 0 from the newest
row, and from a repeated first row to itself)."""
_X, _Y, _ROLL, _PITCH, _YAW, _MODE = (LAST_COLUMNS.index(c) for c in ("x", "y", "roll", "pitch", "yaw", "mode"))
_FZ, _SINK = LAST_COLUMNS.index("fz_fl"), LAST_COLUMNS.index("sinkage_fl")
_T, _W_MODE, _W_SPEED_CMD, _TRAVEL = range(len(WINDOW_COLUMNS))
N_CONSTANTS = 15
"""The length of `screen_constants`."""


def screen_constants(vehicle, terrain) -> np.ndarray:
    """An episode's constants for `screen_episode`: the tip-over (roll, pitch) [rad]
    (`agro_mj.run.events.tip_over_limits`), the wheel radius [m], the wheel centres' x then y
    [m] from the centre of mass in the body frame (`agro_mj.run.events.wheel_centres_xy`'s
    arms, fl fr rl rr) and ``terrain``'s `edge_extent` (x0, x1, y0, y1) [m]."""
    arm = np.asarray(vehicle.corner_positions)[:, :2] - np.asarray(vehicle.chassis_com)[:2]
    return np.array([*vehicle.tip_over_attitude, vehicle.wheel_radius, *arm[:, 0], *arm[:, 1], *edge_extent(terrain)])


def edge_extent(terrain) -> tuple[float, float, float, float]:
    """The extent (x0, x1, y0, y1) [m] a robot leaves ``terrain`` beyond, shrunk by `MARGIN`;
    infinite for a terrain without an edge (`agro_mj.run.events.has_edge`)."""
    if not has_edge(terrain):
        return -np.inf, np.inf, -np.inf, np.inf
    x0, x1, y0, y1 = terrain.heightfield.extent
    return x0 + MARGIN, x1 - MARGIN, y0 + MARGIN, y1 - MARGIN


@njit(cache=True)
def screen_episode(last, window, complete, constants, ground_rows):
    """Whether one of an episode's two newest rows may hold a terminal event other than one
    of the chassis on the ground (module docstring); ``last``: those rows (2, `LAST_COLUMNS`),
    ``window``: its newest rows over at least `STUCK_TIME` (`WINDOW_COLUMNS`, rows),
    ``complete``: whether the window starts at the episode's first row, ``constants``:
    `screen_constants`. Writes into ``ground_rows`` (2,) whether each row needs the chassis
    box's clearance (`resting`): `sunk_rows`' or `unloaded_rows`' rows."""
    flag = False
    for r in range(2):
        row = last[r]
        flag |= abs(row[_ROLL]) > constants[0] or abs(row[_PITCH]) > constants[1]  # tipped
        unloaded, in_soil = 0, False
        for w in range(4):
            unloaded += row[_FZ + w] <= 0.0
            flag |= row[_SINK + w] > constants[2]  # deeper than the radius
            in_soil |= row[_SINK + w] > 0.0
        flag |= row[_MODE] == MODE_BRAKE
        ground_rows[r] = unloaded >= 2 or in_soil  # unloaded_rows, or sunk_rows
        c, s = math.cos(row[_YAW]), math.sin(row[_YAW])
        for w in range(4):
            ax, ay = constants[3 + w], constants[7 + w]
            wx, wy = row[_X] + c * ax - s * ay, row[_Y] + s * ax + c * ay
            flag |= wx < constants[11] or wx > constants[12] or wy < constants[13] or wy > constants[14]
    return flag or stuck_window(window[_T], window[_TRAVEL], window[_W_MODE], window[_W_SPEED_CMD], complete)


@njit(cache=True)
def stuck_window(t, travel, mode, speed_cmd, complete):
    """``stuck``'s screen of one episode's window (row r: time ``t[r]`` [s], forward travel to
    the next row ``travel[r]`` [m], its command): driving over the `STUCK_TIME` before one of
    the two newest rows with a travel forward below `STUCK_SPEED` x its length (+ `MARGIN`); a
    window that does not reach back `STUCK_TIME` flags its episode unless it starts at the
    episode's first row. The distance is covered summed from the window's first row in order;
    for each of the two newest rows q, the last row up to it not driving and the last row at
    least `STUCK_TIME` before it, j."""
    n = t.size
    covered = np.empty(n)
    covered[0] = 0.0
    for r in range(1, n):
        covered[r] = covered[r - 1] + travel[r - 1]
    out = False
    for q in range(n - 2, n):
        last_stop = -1
        for r in range(q + 1):
            if not (mode[r] == MODE_DRIVE and speed_cmd[r] >= STUCK_MIN_COMMAND):  # driving_rows
                last_stop = r
        before = t[q] - STUCK_TIME
        j = -1
        for r in range(n):
            if t[r] <= before:
                j += 1
        if j >= 0:
            slow = covered[q] - covered[j] < STUCK_SPEED * (t[q] - t[j]) + MARGIN
            out |= last_stop < j and slow
        else:
            out |= not complete
    return out


def resting(last: Rows, ground_rows: np.ndarray, vehicle, terrains: list) -> np.ndarray:
    """Per episode, the chassis box within `CHASSIS_REST` (+ `MARGIN`) of the ground at one of
    the two newest rows (``last``: (episodes, 2, columns)) that ``ground_rows`` (episodes, 2)
    marks (`screen_episode`): ``bogged_down``'s chassis at rest on sunk wheels, and, a wider
    test, ``rolled_over``'s chassis on the ground (clearance below 0); ``terrains``: each
    episode's terrain."""
    out = np.zeros(ground_rows.shape[0], dtype=bool)
    if not ground_rows.any():
        return out
    for terrain, idx in _groups(terrains):
        ep, row = np.nonzero(ground_rows[idx])
        if ep.size:
            rows = Rows(last.data[idx[ep], row], list(last.index))
            near = chassis_clearance(rows, vehicle, terrain.heightfield) < CHASSIS_REST + MARGIN
            out[idx[ep[near]]] = True
    return out


def _groups(terrains: list):
    """(terrain, episode indices) of each distinct terrain."""
    seen: dict = {}
    for i, terrain in enumerate(terrains):
        seen.setdefault(id(terrain), (terrain, []))[1].append(i)
    return [(terrain, np.array(idx)) for terrain, idx in seen.values()]
