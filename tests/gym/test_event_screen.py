"""The vectorised environment's screened terminal events (`agro_mj.gym.episode_events.
EpisodesEvents`, `agro_mj.run.event_screen`) equal ``detect``'s over every row of the episode
(reference: `EpisodeEvents`, which runs the full ``detect`` after every row), event kind, time
and detail, at every step of episodes that end by each terminal event."""

import math

import numpy as np
import pytest

from agro_mj.constants import WHEELS
from agro_mj.gym.episode_events import EpisodeEvents, EpisodesEvents
from agro_mj.physics.drivetrain import MODE_BRAKE, MODE_DRIVE
from agro_mj.plants.layout import OBSERVATION_INDEX, PLANT_COLUMNS
from agro_mj.run import events as E
from agro_mj.run.description import describe
from vector_checks import assert_same_infos, assert_same_step

RATE = 20.0  # rows per second: the environment's control rate
SECONDS = 3.5


@pytest.fixture(scope="module")
def runs():
    return {"sand": describe("straight", model="analytic", soil="sandy_loam", duration=SECONDS),
            "bumps": describe("straight", model="analytic", terrain="bumps", duration=SECONDS)}


def _box_z(run, clearance):
    """The CoM height [m] at which the level chassis box's lowest corner is ``clearance`` above flat ground."""
    names = ["t", "x", "y", "z", "roll", "pitch", "yaw"]
    rows = E.Rows(np.zeros((1, len(names))), names)
    return clearance - E.chassis_clearance(rows, run.vehicle, run.terrain.heightfield)[0]


def _episode(run, **columns):
    """(rows (n, plant columns), speed command (n,), mode (n,)) of an episode at `RATE`: each
    column a number or a function of t; by default driving along x at 1 m/s, commanded 1 m/s,
    the wheels loaded and the chassis 5 cm above the ground."""
    t = np.arange(int(SECONDS * RATE) + 1) / RATE
    values = {"x": lambda tt: 1.0 * tt, "z": _box_z(run, 0.05), "vx": 1.0, "speed_cmd": 1.0, "mode": MODE_DRIVE,
              **{f"fz_{w}": 245.0 for w in WHEELS}}
    values.update(columns)
    rows = np.zeros((t.size, len(PLANT_COLUMNS)))
    out = {}
    for name, v in values.items():
        col = np.array([v(tt) for tt in t], dtype=float) if callable(v) else np.full(t.size, float(v))
        if name in OBSERVATION_INDEX:
            rows[:, OBSERVATION_INDEX[name]] = col
        out[name] = col
    return t, rows, out["speed_cmd"], out["mode"]


def _cases(runs):
    """(run, episode, kernel report step or None, the event kind expected) of each case."""
    sand, bumps = runs["sand"], runs["bumps"]
    r0 = sand.vehicle.wheel_radius
    roll_max = sand.vehicle.tip_over_attitude[0]
    sunk_z = _box_z(sand, -0.002)
    return [
        (sand, _episode(sand, x=0.0, vx=0.0, speed_cmd=0.5), None, "stuck"),  # commanded, not moving
        (sand, _episode(sand, x=lambda t: 0.01 * t, speed_cmd=lambda t: 0.0 if t < 0.8 else 0.4), None, "stuck"),
        (sand, _episode(sand, **{f"sinkage_{w}": (lambda t: r0 * t / 2.0) for w in WHEELS}), None, "bogged_down"),
        (sand, _episode(sand, z=lambda t: sunk_z if t > 0.6 else _box_z(sand, 0.05),
                        **{f"sinkage_{w}": 0.05 for w in WHEELS}), None, "bogged_down"),  # the box on the soil
        (sand, _episode(sand), 31, "bogged_down"),  # the kernel's report
        (sand, _episode(sand, roll=lambda t: roll_max * t / 2.0), None, "rolled_over"),  # tipped
        (sand, _episode(sand, z=lambda t: sunk_z if t > 1.0 else _box_z(sand, 0.05),
                        fz_fl=lambda t: 0.0 if t > 1.0 else 245.0, fz_rl=lambda t: 0.0 if t > 1.0 else 245.0),
         None, "rolled_over"),  # on the chassis, two wheels in the air
        (bumps, _episode(bumps, x=lambda t: bumps.terrain.heightfield.extent[1] - 1.5 + 1.0 * t), None,
         "left_terrain"),
        (sand, _episode(sand, mode=lambda t: MODE_BRAKE if t > 0.5 else MODE_DRIVE,
                        x=lambda t: 0.0 if t < 1.8 else 0.02 * t), None, "sliding"),  # not in an environment
        (sand, _episode(sand), None, None),  # driving on
        (bumps, _episode(bumps, x=lambda t: 2.0 + 1.0 * t), None, None),
    ]


def test_screened_events_equal_detect_at_every_step(runs, monkeypatch):
    """All cases in one batch, stepped as the vectorised environment logs them (the newest
    row's command replaced by the next one); after every row each episode's screened first
    event is the reference's (kind, time, detail), also after it ended; the episodes without
    an event never ran ``detect`` (the screen screens)."""
    from agro_mj.gym import episode_events

    detected = []
    full = episode_events.first_terminal

    def counted(rows, run, kernel_bogged):
        detected.append(len(rows))
        return full(rows, run, kernel_bogged)

    cases = _cases(runs)
    n = len(cases)
    batch = EpisodesEvents(n, RATE, 8)  # small: the rows array grows while logging
    singles = []
    for i, (run, (_, rows, cmd, mode), _, _) in enumerate(cases):
        single = EpisodeEvents(run, 8)
        single.log(0.0, rows[0], cmd[0], 0.0, int(mode[0]))
        batch.restart(i, single)
        singles.append(single)
    idx = np.arange(n)
    first_seen = [None] * n
    screened_calls = np.zeros(n, dtype=int)
    steps = len(cases[0][1][0])
    for k in range(1, steps):
        t = np.array([c[1][0][k] for c in cases])
        cmd = np.array([c[1][2][k - 1] for c in cases])  # the command of the period before row k ...
        held = np.array([c[1][2][k] for c in cases])  # ... and the one after it, which replaces it at the next step
        for i, (_, (_, rows, _, mode), kernel_step, _) in enumerate(cases):
            mask = 0b0101 if kernel_step is not None and k >= kernel_step else 0
            singles[i].plant_status(t[i], np.array([0, 0, 0, mask]))
            singles[i].log(t[i], rows[k], cmd[i], 0.0, int(mode[k]))
        modes = np.array([c[1][3][k] for c in cases])
        masks = np.array([0b0101 if c[2] is not None and k >= c[2] else 0 for c in cases])
        batch.plant_status(idx, t, masks)
        batch.log(idx, t, np.array([c[1][1][k] for c in cases]), cmd, np.zeros(n), modes)
        for i in idx:
            detected.clear()
            monkeypatch.setattr(episode_events, "first_terminal", counted)
            batch.first(np.array([i]))
            monkeypatch.setattr(episode_events, "first_terminal", full)
            screened_calls[i] += len(detected)
        screened = batch.first(idx)
        for i in idx:
            expected = singles[i].first()
            assert screened[i] == expected, (k, cases[i][3])
            if expected is not None and first_seen[i] is None:
                first_seen[i] = expected
        for i in idx:
            singles[i].command(held[i], 0.0, int(modes[i]))
        batch.command(idx, held, np.zeros(n), modes)
    assert [e.kind if e else None for e in first_seen] == [c[3] for c in cases]
    assert screened_calls[-2:].sum() == 0 and screened_calls.sum() < n * steps / 2
    stuck = first_seen[0]
    assert stuck.t == pytest.approx(E.STUCK_TIME) and math.isclose(first_seen[4].t, 31 / RATE)


def _left(k):
    """Steer left for 15 steps, then straight on: off the heightfield's side, heading under 90 deg."""
    return [0.5 if k < 15 else 0.0, 0.6]


@pytest.mark.parametrize("kwargs, action, reason", [
    (dict(off_course=100.0), lambda k: [1.0, 1.0], "rolled_over"),  # full lock, top speed
    (dict(soil="snow"), lambda k: [0.0, 0.0], "bogged_down"),
    (dict(terrain="slope_10", soil="dry_sand", off_course=100.0), lambda k: [0.0, -0.9], "stuck"),  # uphill, slowly
    (dict(terrain="bumps", off_course=100.0), _left, "left_terrain"),
])
def test_vector_episodes_end_by_each_terminal_event_as_the_single_environments(kwargs, action, reason):
    """Two environments (different starts) on the vector and on Gymnasium's SyncVectorEnv of the
    single environment (full ``detect`` every step): the same steps, rewards, flags and infos
    (``reason``, ``event``: kind, detail; ``t``: its time) until both ended by ``reason``."""
    import gymnasium
    from gymnasium.vector import SyncVectorEnv

    from agro_mj.gym import ENV_ID
    from agro_mj.gym.vector import PathFollowVectorEnv

    kw = dict(model="analytic", start_offset=0.3, max_time=20.0, max_episode_steps=-1, **kwargs)
    vec = PathFollowVectorEnv(num_envs=2, threads=2, **kw)
    sync = SyncVectorEnv([lambda: gymnasium.make(ENV_ID, **kw)] * 2)
    o1, i1 = vec.reset(seed=3)
    o2, i2 = sync.reset(seed=3)
    ended = np.zeros(2, dtype=bool)
    for k in range(200):
        a = np.array([action(k)] * 2)
        (o1, r1, t1, u1, i1), (o2, r2, t2, u2, i2) = vec.step(a), sync.step(a)
        assert_same_step((o1, r1, t1, u1, i1), (o2, r2, t2, u2, i2))
        assert_same_infos(i1, i2)
        if t1.any():
            assert list(i1["reason"][t1]) == [reason] * int(t1.sum()) and all(i1["_event"][t1])
            ended |= t1
        if ended.all():
            break
    assert ended.all()
    vec.close()
    sync.close()


def _stuck_by_arrays(t, travel, driving, complete):
    """The stuck screen written with whole-array NumPy operations (the form it had before it
    was compiled): the reference for `agro_mj.run.event_screen.stuck_window`."""
    from agro_mj.run.event_screen import MARGIN

    episodes, n = t.shape
    covered = np.zeros((episodes, n))
    np.cumsum(travel[:, :-1], axis=1, out=covered[:, 1:])
    last_stop = np.maximum.accumulate(np.where(driving, -1, np.arange(n)), axis=1)[:, -2:]
    newest = t[:, -2:]
    j = (t[:, None, :] <= (newest - E.STUCK_TIME)[:, :, None]).sum(axis=2) - 1
    back = np.maximum(j, 0)
    rows = np.arange(episodes)[:, None]
    slow = covered[:, -2:] - covered[rows, back] < E.STUCK_SPEED * (newest - t[rows, back]) + MARGIN
    return np.where(j >= 0, (last_stop < j) & slow, ~complete[:, None]).any(axis=1)


def test_the_compiled_stuck_screen_equals_its_array_form():
    """Random windows: times from a start that may not reach back `STUCK_TIME`, repeated
    first rows, travels around the stuck threshold (some NaN), driving with gaps."""
    from agro_mj.run.event_screen import WINDOW_COLUMNS, stuck_window

    rng = np.random.default_rng(7)
    span = math.ceil(E.STUCK_TIME * RATE) + 3
    episodes = 400
    start = rng.integers(-span // 2, span, episodes)  # row number of the window's first row
    t = np.maximum(start[:, None] + np.arange(span), 0) / RATE
    travel = rng.choice([0.0, 0.5, 1.0, 2.0], (episodes, span)) * E.STUCK_SPEED / RATE
    travel[rng.random((episodes, span)) < 0.01] = np.nan
    travel[:, -1] = 0.0
    speed_cmd = np.where(rng.random((episodes, span)) < 0.03, 0.0, 1.0)
    mode = np.full((episodes, span), float(MODE_DRIVE))
    data = {"t": t, "mode": mode, "speed_cmd": speed_cmd, "travel": travel}
    window = E.Rows(np.stack([data[c] for c in WINDOW_COLUMNS], axis=-1), WINDOW_COLUMNS)
    complete = start <= 0
    expected = _stuck_by_arrays(t, travel, E.driving_rows(window), complete)
    assert 0 < expected.sum() < episodes
    screened = [stuck_window(t[e], travel[e], mode[e], speed_cmd[e], complete[e]) for e in range(episodes)]
    np.testing.assert_array_equal(screened, expected)


def test_the_compiled_row_tests_equal_the_rules_row_tests(runs):
    """Random newest rows around every threshold (some NaN), on a terrain with an edge: the
    compiled screen (`screen_episode`) flags an episode where one of the rules' own row tests
    of `agro_mj.run.events` holds at one of its two rows (two wheels unloaded are left to the
    chassis box's clearance), and marks `sunk_rows`' and `unloaded_rows`' rows for it."""
    from agro_mj.run.event_screen import LAST_COLUMNS, WINDOW_COLUMNS, edge_extent, screen_constants, screen_episode

    run = runs["bumps"]
    vehicle, r0 = run.vehicle, run.vehicle.wheel_radius
    roll_max, pitch_max = vehicle.tip_over_attitude
    x0, x1, y0, y1 = run.terrain.heightfield.extent
    rng = np.random.default_rng(11)
    episodes = 3000
    shape = (episodes, 2)
    data = {"x": rng.uniform(x0 - 0.3, x1 + 0.3, shape), "y": rng.uniform(y0 - 0.3, y1 + 0.3, shape),
            "z": np.zeros(shape), "yaw": rng.uniform(-np.pi, np.pi, shape),
            "roll": rng.normal(0.0, roll_max / 3, shape), "pitch": rng.normal(0.0, pitch_max / 3, shape),
            "mode": rng.choice([float(MODE_DRIVE), float(MODE_BRAKE)], shape, p=[0.9, 0.1])}
    for w in WHEELS:
        data[f"fz_{w}"] = rng.choice([0.0, -1.0, 245.0], shape, p=[0.15, 0.05, 0.8])
        data[f"sinkage_{w}"] = rng.choice([0.0, 0.01, r0, r0 * 1.01], shape, p=[0.4, 0.5, 0.07, 0.03])
    for name in ("roll", "fz_fl", "sinkage_rr", "x"):
        data[name][rng.random(shape) < 0.01] = np.nan
    last = E.Rows(np.stack([data[c] for c in LAST_COLUMNS], axis=-1), LAST_COLUMNS)
    wx, wy = E.wheel_centres_xy(last, vehicle)
    expected = (E.tipped_rows(last, vehicle) | E.deep_wheels(last, vehicle).any(axis=-1)
                | E.braked_rows(last) | E.beyond_rows(wx, wy, edge_extent(run.terrain))).any(axis=1)
    assert 0.1 < expected.mean() < 0.9
    constants = screen_constants(vehicle, run.terrain)
    window = np.zeros((len(WINDOW_COLUMNS), 4))  # a short episode's window: never stuck
    ground_rows = np.zeros((episodes, 2), dtype=bool)
    flags = [screen_episode(last.data[e], window, True, constants, ground_rows[e]) for e in range(episodes)]
    np.testing.assert_array_equal(flags, expected)
    np.testing.assert_array_equal(ground_rows, E.sunk_rows(last) | E.unloaded_rows(last))
    assert 0.05 < E.unloaded_rows(last).mean() and 0.05 < (E.sunk_rows(last) & ~E.unloaded_rows(last)).mean()
