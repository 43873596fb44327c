"""The terminal events of an environment episode: the rows of the episode logged as a run
logs them, and `agro_mj.run.events` run over them after every step, so that ``rolled_over``,
``bogged_down``, ``sliding``, ``left_terrain`` and ``stuck`` mean in an episode what they
mean in a run (the same rules, the same names).

`EpisodeEvents` keeps one episode (the single environment); `EpisodesEvents` the episodes of
a vectorised environment in one array, where `agro_mj.run.event_screen` picks the few episodes
whose newest rows may hold an event, each whenever its newest row changes, and ``detect`` runs
for those only.
An episode's newest row holds the command of the period before it until `command` replaces
it with the next one.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from agro_mj.constants import WHEELS
from agro_mj.plants.layout import PLANT_COLUMNS, PS_BOGGED
from agro_mj.run import events
from agro_mj.run.event_screen import (LAST_COLUMNS, N_CONSTANTS, WINDOW_COLUMNS, resting, screen_constants,
                                      screen_episode)
from agro_mj.run.result import Event
from agro_mj.run.travel import forward_step, forward_travel

NAMES = ("t", *PLANT_COLUMNS, "speed_cmd", "steer_cmd", "mode")
"""The columns of the episode's rows: time [s], a plant's observation row, the commands."""


class EpisodeEvents:
    """The rows of one episode and the first terminal event in them (`first`)."""

    def __init__(self, run, rows: int):
        self.run = run
        self._rows = np.empty((max(int(rows), 2), len(NAMES)))
        self._n = 0
        self._kernel_bogged = None

    def log(self, t: float, row: np.ndarray, speed_cmd: float, steer_cmd: float, mode: int) -> None:
        """Add the row observed at ``t`` [s] with the command held after it."""
        if self._n == len(self._rows):
            self._rows = np.concatenate([self._rows, np.empty_like(self._rows)])
        r = self._rows[self._n]
        r[0] = t
        r[1:1 + len(row)] = row
        r[-3:] = speed_cmd, steer_cmd, mode
        self._n += 1

    def command(self, speed_cmd: float, steer_cmd: float, mode: int) -> None:
        """The command the policy gave at the last row (replaces the one held)."""
        self._rows[self._n - 1, -3:] = speed_cmd, steer_cmd, mode

    def plant_status(self, t: float, status: np.ndarray) -> None:
        """The plant's status after a period ending at ``t`` [s]: its first report of wheels
        whose soil cannot carry them is kept for the bogging rule."""
        mask = int(status[PS_BOGGED])
        if mask and self._kernel_bogged is None:
            self._kernel_bogged = (t, bogged_wheels(mask))

    @property
    def rows(self) -> np.ndarray:
        """The rows logged so far (a view)."""
        return self._rows[:self._n]

    @property
    def kernel_bogged(self) -> tuple | None:
        """(t [s], wheel names) of the plant's first bogged report, or None."""
        return self._kernel_bogged

    def first(self) -> Event | None:
        """The first terminal event of the episode so far, or None."""
        return first_terminal(self.rows, self.run, self._kernel_bogged)


def bogged_wheels(mask: int) -> list[str]:
    """The wheel names of a bogged-wheel bit mask (``PS_BOGGED``)."""
    return [w for b, w in enumerate(WHEELS) if mask >> b & 1]


def first_terminal(rows: np.ndarray, run, kernel_bogged) -> Event | None:
    """The first terminal event ``detect`` finds in an episode's rows (`NAMES`), or None."""
    found = events.terminal_events(events.detect(rows, run, NAMES, kernel_bogged))
    return found[0] if found else None


_COLUMN = {name: k for k, name in enumerate(NAMES)}
_TRACKED = np.array([_COLUMN[c] for c in WINDOW_COLUMNS[:-1]])
"""The columns of `NAMES` the stuck screen's window reads (all of `WINDOW_COLUMNS` but ``travel``)."""
_MODE, _SPEED_CMD = WINDOW_COLUMNS.index("mode"), WINDOW_COLUMNS.index("speed_cmd")
_LAST = np.array([_COLUMN[c] for c in LAST_COLUMNS])
_POSE = np.array([_COLUMN["x"], _COLUMN["y"], _COLUMN["yaw"]])
"""The columns of `NAMES` the forward travel reads (x, y, yaw)."""


class EpisodeArrays(NamedTuple):
    """The arrays of `EpisodesEvents`, indexed by episode i (the compiled functions' ``episodes``)."""

    rows: np.ndarray
    """(N, rows, `NAMES`): each episode's rows."""
    track: np.ndarray
    """(`WINDOW_COLUMNS`, N, rows): the stuck screen's columns of each row, the travel to the next."""
    pose: np.ndarray
    """(3, N): (x [m], y [m], yaw [rad]) of each episode's newest row."""
    n: np.ndarray
    """(N,): the rows of each episode."""
    last: np.ndarray
    """(N, 2, `LAST_COLUMNS`): each episode's two newest rows."""
    window: np.ndarray
    """(N, `WINDOW_COLUMNS`, rows): the stuck screen's window of each episode."""
    constants: np.ndarray
    """(N, `N_CONSTANTS`): each episode's `screen_constants`."""
    flags: np.ndarray
    """(N,): whether its newest rows may hold an event (`screen_episode`, or a bogged report)."""
    ground_rows: np.ndarray
    """(N, 2): whether each of its two newest rows needs the chassis box's clearance (`screen_episode`)."""
    bogged_t: np.ndarray
    """(N,): the time [s] of the plant's first bogged report (NaN: none) ..."""
    bogged_mask: np.ndarray
    """(N,): ... and its bogged-wheel mask."""


class EpisodesEvents:
    """The rows of N episodes, (N, rows, `NAMES`), and the first terminal event of each
    (`first`), screened (module docstring). ``rate``: rows per second [Hz] (the window of the
    ``stuck`` screen); ``rows``: rows kept per episode before the array grows. The stuck
    screen's `WINDOW_COLUMNS` are kept apart, (columns, N, rows), each episode's a contiguous
    run per column, the forward travel to the next row computed once, when that row is logged;
    the screen's input of each episode (its two newest rows, its window) is gathered and
    screened (`agro_mj.run.event_screen.screen_episode`) whenever its newest row changes. The
    compiled functions `command_episode`, `hold_command`, `log_episode`, `report_bogged` and
    `gather_episode` write one episode of `arrays` (the vectorised environment calls them on
    the robot's thread, after its physics)."""

    def __init__(self, n: int, rate: float, rows: int):
        capacity = max(int(rows), 2)
        span = math.ceil(events.STUCK_TIME * rate) + 3  # rows of the stuck screen's window
        self._a = EpisodeArrays(
            rows=np.empty((n, capacity, len(NAMES))), track=np.zeros((len(WINDOW_COLUMNS), n, capacity)),
            pose=np.zeros((3, n)), n=np.zeros(n, dtype=np.int64), last=np.zeros((n, 2, len(_LAST))),
            window=np.zeros((n, len(WINDOW_COLUMNS), span)), constants=np.zeros((n, N_CONSTANTS)),
            flags=np.zeros(n, dtype=bool), ground_rows=np.zeros((n, 2), dtype=bool), bogged_t=np.full(n, np.nan),
            bogged_mask=np.zeros(n, dtype=np.int64))
        self.runs: list = [None] * n
        self._ended = np.zeros(n, dtype=bool)  # a terminal event found: detect on every later check

    def arrays(self) -> EpisodeArrays:
        """The arrays the compiled functions write: the same tuple until `reserve` grows them."""
        return self._a

    @property
    def ended(self) -> np.ndarray:
        """(N,): whether each episode has a terminal event found (`found` runs ``detect`` for it on every check)."""
        return self._ended

    def reserve(self, idx: np.ndarray) -> None:
        """Room for one more row of each episode in ``idx``."""
        if (self._a.n[idx] == self._a.rows.shape[1]).any():
            self._grow()

    def restart(self, i: int, episode: EpisodeEvents) -> None:
        """Episode i starts again as ``episode`` (a single environment's, just reset) has."""
        rows = episode.rows
        while len(rows) > self._a.rows.shape[1]:
            self._grow()
        a = self._a
        a.rows[i, :len(rows)] = rows
        a.track[:-1, i, :len(rows)] = rows[:, _TRACKED].T
        a.track[-1, i, :len(rows)] = 0.0
        a.track[-1, i, :len(rows) - 1] = forward_travel(*rows[:, _POSE].T)
        a.pose[:, i] = rows[-1, _POSE]
        a.n[i] = len(rows)
        if self.runs[i] is not episode.run:
            self.runs[i] = episode.run
            a.constants[i] = screen_constants(episode.run.vehicle, episode.run.terrain)
        reported = episode.kernel_bogged
        a.bogged_t[i] = np.nan if reported is None else reported[0]
        a.bogged_mask[i] = 0 if reported is None else sum(1 << WHEELS.index(w) for w in reported[1])
        self._ended[i] = False
        gather_episode(i, a)

    def command(self, idx: np.ndarray, speed_cmd: np.ndarray, steer_cmd: np.ndarray, mode) -> None:
        """The commands the policy gave episodes ``idx`` at their last rows (`EpisodeEvents.command`;
        ``mode``: one for all, or one each)."""
        modes = np.broadcast_to(np.asarray(mode, dtype=float), idx.shape)
        for k, i in enumerate(idx.tolist()):
            command_episode(i, speed_cmd[k], steer_cmd[k], modes[k], self.arrays())

    def plant_status(self, idx: np.ndarray, t: np.ndarray, masks: np.ndarray) -> None:
        """The plants' bogged-wheel masks after a period ending at ``t`` [s] (`EpisodeEvents.plant_status`)."""
        for k in np.flatnonzero(masks).tolist():
            report_bogged(idx[k], t[k], masks[k], self.arrays())

    def log(self, idx: np.ndarray, t: np.ndarray, rows: np.ndarray, speed_cmd: np.ndarray, steer_cmd: np.ndarray,
            mode) -> None:
        """Add each episode in ``idx`` (each with a row already, from `restart`) its row observed
        at ``t`` [s] with the command held after it (``mode``: one for all, or one each)."""
        self.reserve(idx)
        modes = np.broadcast_to(np.asarray(mode, dtype=float), idx.shape)
        for k, i in enumerate(idx.tolist()):
            log_episode(i, t[k], rows[k], speed_cmd[k], steer_cmd[k], modes[k], self.arrays())

    def first(self, idx: np.ndarray) -> list:
        """The first terminal event (or None) of each episode in ``idx``, as `EpisodeEvents.first`."""
        found = self.found(idx)
        return [found.get(i) for i in idx.tolist()]

    def found(self, idx: np.ndarray) -> dict:
        """{episode: its first terminal event} of the episodes in ``idx`` that have one (`first`)."""
        a = self._a
        flags = a.flags[idx] | self._ended[idx]
        ground_rows = a.ground_rows[idx]
        if ground_rows.any():
            ground_rows &= ~flags[:, None]  # the chassis on the ground: where nothing flagged the episode yet
            runs = [self.runs[i] for i in idx.tolist()]
            last = events.Rows(a.last[idx], LAST_COLUMNS)
            flags |= resting(last, ground_rows, runs[0].vehicle, [r.terrain for r in runs])
        found = {}
        for i in idx[flags].tolist():
            event = first_terminal(a.rows[i, :a.n[i]], self.runs[i], self._kernel_bogged(i))
            if event is not None:
                found[i] = event
                self._ended[i] = True
        return found

    def _kernel_bogged(self, i: int) -> tuple | None:
        """Episode i's `EpisodeEvents.kernel_bogged`."""
        t = self._a.bogged_t[i]
        return None if np.isnan(t) else (float(t), bogged_wheels(int(self._a.bogged_mask[i])))

    def _grow(self) -> None:
        rows, track = self._a.rows, self._a.track
        self._a = self._a._replace(rows=np.concatenate([rows, np.empty_like(rows)], axis=1),
                                   track=np.concatenate([track, np.zeros_like(track)], axis=2))


@njit(cache=True)
def command_episode(i, speed_cmd, steer_cmd, mode, episodes):
    """`EpisodesEvents.command` of episode i (``episodes``: `EpisodesEvents.arrays`):
    `hold_command`, then its screen gathered again."""
    hold_command(i, speed_cmd, steer_cmd, mode, episodes)
    gather_episode(i, episodes)


@njit(cache=True)
def hold_command(i, speed_cmd, steer_cmd, mode, episodes):
    """The command (``speed_cmd`` [m/s], ``steer_cmd`` [rad], ``mode``) into episode i's newest
    row, the one it holds after that row (its screen is stale until `gather_episode`)."""
    rows, track, n = episodes.rows, episodes.track, episodes.n
    p = n[i] - 1
    rows[i, p, -3], rows[i, p, -2], rows[i, p, -1] = speed_cmd, steer_cmd, mode
    track[_MODE, i, p], track[_SPEED_CMD, i, p] = mode, speed_cmd


@njit(cache=True)
def report_bogged(i, t, mask, episodes):
    """The plant's bogged-wheel ``mask`` after a period of episode i ending at ``t`` [s]
    (`EpisodeEvents.plant_status`): the first report is kept (the episode's screen flags it
    from its next `gather_episode`, which `log_episode` calls)."""
    bogged_t, bogged_mask = episodes.bogged_t, episodes.bogged_mask
    if mask != 0 and np.isnan(bogged_t[i]):
        bogged_t[i], bogged_mask[i] = t, mask


@njit(cache=True)
def log_episode(i, t, plant_row, speed_cmd, steer_cmd, mode, episodes):
    """`EpisodesEvents.log` of episode i (``episodes``: `EpisodesEvents.arrays`, room
    `reserve`d): its new row (``t`` [s], ``plant_row``, the command held after it) after its
    newest, the `_TRACKED` columns into the track with the forward travel to it from the
    newest row (`forward_step`; 0 from the new one), its pose; its screen gathered."""
    rows, track, pose, n = episodes.rows, episodes.track, episodes.pose, episodes.n
    p = n[i]
    row = rows[i, p]
    row[0] = t
    row[1:1 + plant_row.size] = plant_row
    row[-3], row[-2], row[-1] = speed_cmd, steer_cmd, mode
    for c in range(_TRACKED.size):
        track[c, i, p] = row[_TRACKED[c]]
    track[-1, i, p] = 0.0
    x, y, yaw = row[_POSE[0]], row[_POSE[1]], row[_POSE[2]]
    track[-1, i, p - 1] = forward_step(pose[0, i], pose[1, i], pose[2, i], x, y)
    pose[0, i], pose[1, i], pose[2, i] = x, y, yaw
    n[i] = p + 1
    gather_episode(i, episodes)


@njit(cache=True)
def gather_episode(i, episodes):
    """Episode i's screen (``episodes``: `EpisodesEvents.arrays`): its two newest rows into
    the last rows (`LAST_COLUMNS`) and the window of its newest rows into the windows
    (`WINDOW_COLUMNS`; a window longer than the episode repeats its first row, with no travel
    from it to itself), screened (`screen_episode`: the screen flag, also set by a bogged
    report, `report_bogged`; the rows for the chassis box's clearance)."""
    rows, track, n, last, window = episodes.rows, episodes.track, episodes.n, episodes.last, episodes.window
    m = n[i]
    for r in range(2):
        row = max(m - 2 + r, 0)
        for c in range(_LAST.size):
            last[i, r, c] = rows[i, row, _LAST[c]]
    span = window.shape[2]
    for r in range(span):
        row = max(m - span + r, 0)
        for c in range(track.shape[0]):
            window[i, c, r] = track[c, i, row]
        if r + 1 < span and max(m - span + r + 1, 0) == row:
            window[i, -1, r] = 0.0
    screened = screen_episode(last[i], window[i], m <= span, episodes.constants[i], episodes.ground_rows[i])
    episodes.flags[i] = screened or not np.isnan(episodes.bogged_t[i])
