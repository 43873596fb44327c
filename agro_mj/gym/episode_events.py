"""The terminal events of an environment episode: the rows of the episode logged as a run
logs them, and `agro_mj.run.events` run over them after every step, so that ``rolled_over``,
``bogged_down``, ``sliding``, ``left_terrain`` and ``stuck`` mean in an episode what they
mean in a run (the same rules, the same names).

`EpisodeEvents` keeps one episode (the single environment); `EpisodesEvents` the episodes of
a vectorised environment in one array, logged for all at once, where `agro_mj.run.event_screen`
picks the few episodes whose newest rows may hold an event and ``detect`` runs for those only.
An episode's newest row holds the command of the period before it until `command` replaces
it with the next one.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from agro_mj.constants import WHEELS
from agro_mj.plants.layout import PLANT_COLUMNS, PS_BOGGED
from agro_mj.run import events
from agro_mj.run.event_screen import LAST_COLUMNS, WINDOW_COLUMNS, edge_extent, screen
from agro_mj.run.result import Event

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


class EpisodesEvents:
    """The rows of N episodes, (N, rows, `NAMES`), and the first terminal event of each
    (`first`), screened (module docstring). ``rate``: rows per second [Hz] (the window of the
    ``stuck`` screen); ``rows``: rows kept per episode before the array grows. The stuck
    screen's `WINDOW_COLUMNS` are kept apart, (columns, N, rows), each episode's a contiguous
    run per column, the forward travel to the next row computed once, when that row is logged."""

    def __init__(self, n: int, rate: float, rows: int):
        self._rows = np.empty((n, max(int(rows), 2), len(NAMES)))
        self._track = np.zeros((len(WINDOW_COLUMNS), n, self._rows.shape[1]))
        self._pose = np.zeros((3, n))  # (x, y, yaw) of each episode's newest row
        self._n = np.zeros(n, dtype=np.int64)
        self._span = math.ceil(events.STUCK_TIME * rate) + 3  # rows of the stuck screen's window
        self.runs: list = [None] * n
        self._extents = np.zeros((n, 4))
        self._kernel: list = [None] * n
        self._ended = np.zeros(n, dtype=bool)  # a terminal event found: detect on every later check

    def restart(self, i: int, episode: EpisodeEvents) -> None:
        """Episode i starts again as ``episode`` (a single environment's, just reset) has."""
        rows = episode.rows
        while len(rows) > self._rows.shape[1]:
            self._grow()
        self._rows[i, :len(rows)] = rows
        self._track[:-1, i, :len(rows)] = rows[:, _TRACKED].T
        self._track[-1, i, :len(rows)] = 0.0
        self._track[-1, i, :len(rows) - 1] = events.forward_travel(*rows[:, _POSE].T)
        self._pose[:, i] = rows[-1, _POSE]
        self._n[i] = len(rows)
        if self.runs[i] is not episode.run:
            self.runs[i] = episode.run
            self._extents[i] = edge_extent(episode.run.terrain)
        self._kernel[i] = episode.kernel_bogged
        self._ended[i] = False

    def command(self, idx: np.ndarray, speed_cmd: np.ndarray, steer_cmd: np.ndarray, mode) -> None:
        """The commands the policy gave episodes ``idx`` at their last rows (`EpisodeEvents.command`)."""
        pos = self._n[idx] - 1
        self._rows[idx, pos, -3], self._rows[idx, pos, -2], self._rows[idx, pos, -1] = speed_cmd, steer_cmd, mode
        self._track[_MODE, idx, pos], self._track[_SPEED_CMD, idx, pos] = mode, speed_cmd

    def plant_status(self, idx: np.ndarray, t: np.ndarray, masks: np.ndarray) -> None:
        """The plants' bogged-wheel masks after a period ending at ``t`` [s] (`EpisodeEvents.plant_status`)."""
        for k in np.flatnonzero(masks):
            i = idx[k]
            if self._kernel[i] is None:
                self._kernel[i] = (float(t[k]), bogged_wheels(int(masks[k])))

    def log(self, idx: np.ndarray, t: np.ndarray, rows: np.ndarray, speed_cmd: np.ndarray, steer_cmd: np.ndarray,
            mode) -> None:
        """Add each episode in ``idx`` (each with a row already, from `restart`) its row observed
        at ``t`` [s] with the command held after it (``mode``: one for all, or one each)."""
        if (self._n[idx] == self._rows.shape[1]).any():
            self._grow()
        modes = np.full(len(idx), mode, dtype=float) if np.ndim(mode) == 0 else np.asarray(mode, dtype=float)
        pose = np.empty((3, len(idx), 2))  # (x, y, yaw) of each episode's newest row and the new one
        pose[:, :, 0] = self._pose[:, idx]
        pos = self._n[idx]
        _log_rows(self._rows, self._track, self._n, idx, t, rows, speed_cmd, steer_cmd, modes, _TRACKED, _POSE,
                  pose[:, :, 1])
        self._track[-1, idx, pos - 1] = events.forward_travel(*pose)[:, 0]
        self._pose[:, idx] = pose[:, :, 1]

    def first(self, idx: np.ndarray) -> list:
        """The first terminal event (or None) of each episode in ``idx``, as `EpisodeEvents.first`."""
        if not len(idx):
            return []
        n = self._n[idx]
        last = np.empty((len(idx), 2, len(_LAST)))
        track = np.empty((len(WINDOW_COLUMNS), len(idx), self._span))  # (columns, episodes, rows)
        _gather(self._rows, self._track, self._n, idx, _LAST, last, track)
        last = events.Rows(last, LAST_COLUMNS)
        window = events.Rows(track.transpose(1, 2, 0), WINDOW_COLUMNS)  # each column one contiguous block
        episodes = idx.tolist()
        kernel = np.array([self._kernel[i] is not None for i in episodes], dtype=bool)
        runs = [self.runs[i] for i in episodes]
        flags = screen(last, window, n <= self._span, runs[0].vehicle, [r.terrain for r in runs],
                       self._extents[idx], kernel) | self._ended[idx]
        found: list = [None] * len(idx)
        for k in np.flatnonzero(flags):
            i = idx[k]
            found[k] = first_terminal(self._rows[i, :n[k]], self.runs[i], self._kernel[i])
            self._ended[i] |= found[k] is not None
        return found

    def _grow(self) -> None:
        self._rows = np.concatenate([self._rows, np.empty_like(self._rows)], axis=1)
        self._track = np.concatenate([self._track, np.zeros_like(self._track)], axis=2)


@njit(cache=True)
def _log_rows(rows, track, n, idx, t, plant_rows, speed_cmd, steer_cmd, modes, tracked, pose_columns, new_pose):
    """`EpisodesEvents.log`'s copies: episode ``idx[k]``'s new row (``t[k]`` [s], ``plant_rows[k]``,
    its commands) after its newest in ``rows``, its `_TRACKED` columns into ``track`` (the
    travel from it 0), its (x, y, yaw) into ``new_pose[:, k]``; its row count ``n`` + 1."""
    width = plant_rows.shape[1]
    for k in range(idx.size):
        i = idx[k]
        p = n[i]
        row = rows[i, p]
        row[0] = t[k]
        row[1:1 + width] = plant_rows[k]
        row[-3], row[-2], row[-1] = speed_cmd[k], steer_cmd[k], modes[k]
        for c in range(tracked.size):
            track[c, i, p] = row[tracked[c]]
        track[-1, i, p] = 0.0
        for c in range(3):
            new_pose[c, k] = row[pose_columns[c]]
        n[i] = p + 1


@njit(cache=True)
def _gather(rows, track, n, idx, last_columns, last, window):
    """`EpisodesEvents.first`'s screen input: episode ``idx[k]``'s two newest rows (``last[k]``,
    `LAST_COLUMNS`) and the window of its newest rows (``window[:, k]``, `WINDOW_COLUMNS`): a
    window longer than the episode repeats its first row, with no travel from it to itself."""
    span = window.shape[2]
    for k in range(idx.size):
        i = idx[k]
        m = n[i]
        for r in range(2):
            row = max(m - 2 + r, 0)
            for c in range(last_columns.size):
                last[k, r, c] = rows[i, row, last_columns[c]]
        for r in range(span):
            row = max(m - span + r, 0)
            for c in range(track.shape[0]):
                window[c, k, r] = track[c, i, row]
            if r + 1 < span and max(m - span + r + 1, 0) == row:
                window[-1, k, r] = 0.0
