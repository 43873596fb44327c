"""The vectorised environment's period (`agro_mj.gym.vector`), `PERIOD` for
`agro_mj.batch.plants.PlantBatch.advance`: every robot's physics steps and, on the robot's
thread right after them, what follows (`after_period`): its observation, its reward and
training end by the single environment's own functions
(`agro_mj.gym.tracking.observation`, `agro_mj.gym.outcome`), and its episode's new row logged
and gathered for the event screen (`agro_mj.gym.episode_events`). Every array is indexed by
environment; a robot writes only its own entries."""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from agro_mj.batch.plants import Period, advance_robot
from agro_mj.driver import speed_at
from agro_mj.gym.episode_events import hold_command, log_episode, report_bogged
from agro_mj.gym.outcome import NO_END, step_reward, training_end
from agro_mj.gym.tracking import observation
from agro_mj.plants.layout import PS_BOGGED


@njit(cache=True)
def after_period(j, row, status, state):
    """Environment j after its period, from its plant's observation ``row`` and ``status``.
    ``state`` = (course, environments, episodes):

    - course: (path points, path arc lengths [m], speed profile table, observation bound,
      control rate [Hz], reward weights, course end [m], (tilt limit [rad], stall time [s],
      off-course distance [m]), drive mode);
    - environments: (time [s] at the period's end, path hints, plant rows, observations, arc
      lengths [m], bogged-wheel masks, steering actions and the last ones, speed and steering
      commands [m/s, rad], stall times [s] before; rewards, end codes, stall times after: out);
    - episodes: `agro_mj.gym.episode_events.EpisodesEvents.arrays`.

    The episode's newest row gets the period's command (`hold_command`), the new row is
    observed (``PathFollowEnv``'s observation, the arc length gained), the plant's bogged report
    kept (`report_bogged`), the row logged with its command (`log_episode`), and the reward
    and training end follow (`step_reward`, `training_end`)."""
    points, arc, profile, bound, control_hz, weights, s_end, limits, mode = state[0]
    t, hints, rows, obs, s, masks, a0, last_a0, speed_cmd, steer_cmd, stalled, rewards, codes, stalled_after = state[1]
    episodes = state[2]
    hold_command(j, speed_cmd[j], steer_cmd[j], mode, episodes)
    rows[j, :] = row
    v_ref = speed_at(profile, t[j])
    s_before = s[j]
    s[j], hints[j] = observation(row, points, arc, hints[j], v_ref, bound, obs[j])
    masks[j] = status[PS_BOGGED]
    report_bogged(j, t[j], masks[j], episodes)
    log_episode(j, t[j], row, speed_cmd[j], steer_cmd[j], mode, episodes)
    rewards[j] = step_reward(obs[j], s[j] - s_before, v_ref, control_hz, a0[j], last_a0[j], weights)
    codes[j], stalled_after[j] = training_end(obs[j], s[j], s_end, speed_cmd[j], stalled[j], 1.0 / control_hz,
                                              limits[0], limits[1], limits[2])


@njit(cache=True, parallel=True, nogil=True)
def period_batch(robots, members, n, steer, speed, mode, active, done, states):
    """`PERIOD`'s kernel (`agro_mj.batch.plants.Period.kernel`): each active robot's period
    (`advance_robot`) and `after_period`, on numba's threads."""
    for m in prange(done.shape[0]):
        if active[m]:
            robot, j = robots[np.int64(m)], members[m]
            done[m] = advance_robot(robot, n, steer[j], speed[j], mode)
            after_period(j, robot[1], robot[2], states[0])


@njit(cache=True)
def calm_period(which, done, n, codes, flags, ground_rows, ended) -> bool:
    """Whether no environment j with ``which[j]`` needs its end decided after its period: it
    did all n steps (``done[j]``), has no training end (``codes[j]``), and its episode has no
    screen flag (``flags[j]``), no row for the chassis box's clearance (``ground_rows[j]``) and
    no terminal event found before (``ended[j]``) (`agro_mj.gym.episode_events.EpisodesEvents`)."""
    for j in range(which.size):
        near = ground_rows[j, 0] or ground_rows[j, 1]
        if which[j] and (done[j] < n or codes[j] != NO_END or flags[j] or near or ended[j]):
            return False
    return True


PERIOD = Period(period_batch, after_period)
"""The vectorised environment's period."""
