"""``agro_mj/PathFollow-v0`` vectorised: N robots stepped in one batched compiled call.

    envs = gymnasium.make_vec("agro_mj/PathFollow-v0", num_envs=64,
                              vectorization_mode="vector_entry_point", model="multibody")

`PathFollowVectorEnv` holds N `agro_mj.gym.path_follow.PathFollowEnv` (same keywords, each
with its own plant: its own ``MjData`` or analytic state), which reset themselves (the
randomisation, a new plant), and steps all of them in one batched call
(`agro_mj.batch.plants.PlantBatch` with `agro_mj.gym.vector_steps.PERIOD`: numba ``prange``
over robots, ``threads`` of them), where each robot's physics is followed on its thread by
its observation, its reward and training end (the single environment's functions), its
episode's row logged and the terminal events of `agro_mj.run.events` screened
(`agro_mj.gym.episode_events.EpisodesEvents`: ``detect`` only where a rule may hold); the
ends and the infos are then built as arrays.
Environment i of the vector gives what the single environment gives for the same seed and
actions (tested against Gymnasium's ``SyncVectorEnv``); the vector keeps the episodes' state,
its `envs` are not stepped themselves.

Autoreset: Gymnasium's default, ``AutoresetMode.NEXT_STEP`` (declared in ``metadata``): the
step after an episode ends resets that environment (its action ignored, reward 0, neither
terminated nor truncated) and returns the first observation of the new episode. ``SAME_STEP``
(the final observation and info in ``info["final_obs"]`` / ``info["final_info"]``) and
``DISABLED`` are available through ``autoreset_mode=``. ``max_episode_steps`` truncates as
Gymnasium's ``TimeLimit`` does (the registered spec's 200 by default; None or -1: only the
environment's own ``max_time``).
"""

from __future__ import annotations

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from agro_mj.batch.plants import PlantBatch
from agro_mj.batch.runner import check_threads
from agro_mj.checks import InputError, number
from agro_mj.constants import WHEELS
from agro_mj.gym.episode_events import EpisodesEvents, bogged_wheels
from agro_mj.gym.outcome import END_REASONS, NO_END
from agro_mj.gym.path_follow import BOUND, ActionError, PathFollowEnv, checked_action
from agro_mj.gym.vector_steps import PERIOD, calm_period
from agro_mj.physics.drivetrain import MODE_DRIVE
from agro_mj.plants.layout import N_OBS, OBSERVATION_INDEX, PS_BOGGED

MAX_ENVS = 4096
"""The most environments one vector holds."""
_INFO_ROWS = {"x": OBSERVATION_INDEX["x"], "y": OBSERVATION_INDEX["y"], "yaw": OBSERVATION_INDEX["yaw"],
              "speed": OBSERVATION_INDEX["vx"]}
"""The infos taken from the plant row (`PathFollowEnv`'s info)."""
_INFO_FLOATS = ("t", "s", *_INFO_ROWS)
"""The float infos: the time, the arc length and `_INFO_ROWS`."""
_INFO_COLUMNS = np.array(list(_INFO_ROWS.values()))
_END_REASONS = np.array(END_REASONS, dtype=object)
"""`END_REASONS` indexed by an array of end codes."""
_BOGGED = [tuple(bogged_wheels(mask)) for mask in range(1 << len(WHEELS))]
"""The wheel names of each bogged-wheel mask (`bogged_wheels`), a new list of them per info."""


class PathFollowVectorEnv(VectorEnv):
    """N path-following robots in one batch (module docstring). ``num_envs`` 1 .. `MAX_ENVS`;
    ``threads``: numba threads of the batched physics (None: all); ``autoreset_mode``;
    ``max_episode_steps``; every other keyword goes to each `PathFollowEnv`."""

    def __init__(self, num_envs: int = 1, threads: int | None = None,
                 autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP, max_episode_steps: int | None = None,
                 **kwargs):
        self.num_envs = int(number("num_envs", num_envs, 1, MAX_ENVS, integer=True))
        self.threads = check_threads(threads)
        try:
            self.autoreset_mode = AutoresetMode(autoreset_mode)
        except ValueError:
            raise InputError("autoreset_mode", autoreset_mode, "not an autoreset mode",
                             ", ".join(m.value for m in AutoresetMode)) from None
        if max_episode_steps is not None and max_episode_steps != -1:
            max_episode_steps = int(number("max_episode_steps", max_episode_steps, 1, None, integer=True))
        self.max_episode_steps = None if max_episode_steps in (None, -1) else max_episode_steps
        if kwargs.get("render_mode") is not None:
            raise InputError("render_mode", kwargs["render_mode"], "the vectorised environment does not render",
                             "None (render one PathFollowEnv instead)")
        self.envs = [PathFollowEnv(**kwargs) for _ in range(self.num_envs)]
        first = self.envs[0]  # every environment has the same keywords: the same course, limits and weights
        self.metadata = {**first.metadata, "autoreset_mode": self.autoreset_mode}
        self.render_mode = None
        self.single_action_space, self.single_observation_space = first.action_space, first.observation_space
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        limits = np.array([first.tilt_limit, first.stall_limit, first.off_course])
        self._course = (first.path.points, first.path.s, np.ascontiguousarray(first.driver.speed_profile.table), BOUND,
                        float(first.control_hz), first.reward_weights, float(first.s_end), limits, MODE_DRIVE)
        n = self.num_envs
        self._obs = np.zeros((n, *self.single_observation_space.shape), dtype=self.single_observation_space.dtype)
        self._rows = np.zeros((n, N_OBS))
        self._t, self._s, self._stalled, self._last_a0 = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
        self._hint, self._masks = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64)
        self._soil = np.full(n, None, dtype=object)
        self._terrain = np.full(n, None, dtype=object)
        self._event = [None] * n  # each episode's last terminal event found (PathFollowEnv._event)
        self._episodes = EpisodesEvents(n, first.control_hz, first.max_time * first.control_hz + 2)
        self._autoreset = np.zeros(n, dtype=bool)
        self._steps = np.zeros(n, dtype=np.int64)
        self._a0, self._speed_cmd, self._steer_cmd = np.zeros(n), np.zeros(n), np.zeros(n)
        self._rewards, self._codes, self._stalled_after = np.zeros(n), np.zeros(n, dtype=np.int64), np.zeros(n)
        self._batch, self._period_state = None, None

    def reset(self, *, seed: int | list | None = None, options: dict | None = None):
        """Reset every environment: ``seed`` an int (environment i gets seed + i), a list of N
        seeds (or None), or None."""
        super().reset(seed=seed)
        if seed is None or isinstance(seed, (int, np.integer)):
            seeds = [None if seed is None else int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise InputError("seed", seed, f"{len(seeds)} seeds for {self.num_envs} environments",
                                 f"an int, None, or a list of {self.num_envs} seeds")
        for i, s in enumerate(seeds):
            self._restart(i, seed=s, options=options)
        self._autoreset[:] = False
        self._steps[:] = 0
        return self._obs.copy(), self._infos(None)

    def step(self, actions):
        """One step of every environment: ``actions`` of shape (num_envs, 2)."""
        actions = np.asarray(actions, dtype=np.float64) if not isinstance(actions, np.ndarray) else actions
        if actions.shape != (self.num_envs, 2):
            raise ActionError("actions", actions, f"shape {actions.shape}, not ({self.num_envs}, 2)",
                              "a float array of shape (num_envs, 2), each row (steer, speed) in [-1, 1]")
        first = self.envs[0]
        resetting = self._autoreset & (self.autoreset_mode == AutoresetMode.NEXT_STEP)
        moving = ~resetting
        a = _checked(actions, moving)  # before any work
        a0, speed_cmd, steer_cmd = self._a0, self._speed_cmd, self._steer_cmd  # the state's arrays, in place
        a0[:] = a[:, 0]
        speed_cmd[:] = (a[:, 1] + 1.0) * 0.5 * first.max_speed
        steer_cmd[:] = a0 * first.steer_limit
        for i in np.flatnonzero(resetting):
            self._restart(i)
        idx = np.flatnonzero(moving)
        self._t[idx] += 1.0 / first.control_hz
        self._episodes.reserve(idx)
        self._rewards[:], self._codes[:], self._stalled_after[:] = 0.0, 0, self._stalled
        done = self._plants().advance(first.substeps, steer_cmd, speed_cmd, MODE_DRIVE, moving, PERIOD, self._state())
        rewards, codes, stalled = self._rewards.copy(), self._codes, self._stalled_after
        episodes = self._episodes.arrays()
        if calm_period(moving, done, first.substeps, codes, episodes.flags, episodes.ground_rows, self._episodes.ended):
            np.copyto(self._stalled, stalled)  # stalled_after holds the stall time before where not moving
            reasons, terminated = None, np.zeros(self.num_envs, dtype=bool)
        else:
            reasons = self._reasons(idx, done, codes, stalled)
            terminated = reasons.astype(bool)  # a reason (an object array: None is False)
            failed = terminated & (reasons != "course_end")
            rewards[failed] -= first.weights["failure_penalty"]
        self._last_a0[idx] = a0[idx]
        truncated = moving & ~terminated & (self._t >= first.max_time - 1e-9)
        if truncated.any():
            reasons = np.full(self.num_envs, None, dtype=object) if reasons is None else reasons
            reasons[truncated] = "time_limit"
        self._steps[idx] += 1
        if self.max_episode_steps is not None:
            truncated |= moving & (self._steps >= self.max_episode_steps)
        finals = []
        if self.autoreset_mode == AutoresetMode.SAME_STEP and (terminated | truncated).any():
            reasons = np.full(self.num_envs, None, dtype=object) if reasons is None else reasons
            for i in np.flatnonzero(terminated | truncated):
                finals.append((i, {"final_obs": self._obs[i].copy(), "final_info": self._info(i, reasons[i])}))
                self._restart(i)
                reasons[i] = None
        infos = self._infos(reasons)
        for i, final in finals:
            infos = self._add_info(infos, final, i)
        self._autoreset = terminated | truncated
        return self._obs.copy(), rewards, terminated, truncated, infos

    def _restart(self, i: int, **kwargs) -> None:
        """Reset environment i (``kwargs`` to `PathFollowEnv.reset`) and take its episode over."""
        env = self.envs[i]
        obs, info = env.reset(**kwargs)
        s, hint, row, episode = env.episode_start()
        self._obs[i], self._rows[i] = obs, row
        self._t[i], self._s[i], self._hint[i], self._stalled[i], self._last_a0[i] = info["t"], s, hint, 0.0, 0.0
        self._soil[i], self._terrain[i] = info["soil"], info["terrain"]
        self._masks[i] = env.plant.status[PS_BOGGED]
        self._event[i], self._steps[i] = None, 0
        self._episodes.restart(i, episode)
        if self._batch is not None and self._batch.plants[i] is not env.plant:
            self._batch = None  # a new plant: `_plants` gathers the batch again

    def _reasons(self, idx: np.ndarray, done: np.ndarray, codes: np.ndarray, stalled: np.ndarray) -> np.ndarray:
        """Each stepped environment's end (`PathFollowEnv._termination`): ``fault`` (fewer steps
        done than asked), a terminal event, or a training end (``codes``); None where none.
        The stall time counts on where no fault and no event ended the step."""
        reasons = np.full(self.num_envs, None, dtype=object)
        fault = done[idx] < self.envs[0].substeps
        calm = idx
        if fault.any():
            reasons[idx[fault]] = "fault"
            calm = idx[~fault]
        found = self._episodes.found(calm)
        if found:
            for i, event in found.items():
                self._event[i], reasons[i] = event, event.kind
            calm = calm[np.isin(calm, list(found), invert=True)]
        self._stalled[calm] = stalled[calm]
        ends = calm[codes[calm] != NO_END]
        reasons[ends] = _END_REASONS[codes[ends]]
        return reasons

    def _info(self, i: int, reason) -> dict:
        """Environment i's info as `PathFollowEnv` gives it (``reason``: its end, or None)."""
        info = {"t": float(self._t[i]), "s": float(self._s[i]),
                **{key: float(self._rows[i, c]) for key, c in _INFO_ROWS.items()},
                "soil": self._soil[i], "terrain": self._terrain[i], "bogged": bogged_wheels(int(self._masks[i]))}
        if reason is not None:
            info["reason"] = reason
            if reason != "time_limit" and self._event[i] is not None:  # terminated, an event found
                info["event"] = self._event[i].detail
        return info

    def _infos(self, reasons: np.ndarray | None) -> dict:
        """The vector's info, key by key as Gymnasium's ``_add_info`` builds it from each
        environment's `_info` (``reasons``: each environment's end, or None; None: no ends)."""
        n = self.num_envs
        floats = np.empty((len(_INFO_FLOATS), n))  # one array for the float infos, one row each
        floats[0], floats[1] = self._t, self._s
        floats[2:] = self._rows[:, _INFO_COLUMNS].T
        infos = dict(zip(_INFO_FLOATS, floats))
        bogged = np.fromiter((list(_BOGGED[mask]) for mask in self._masks.tolist()), dtype=object, count=n)
        infos.update(soil=self._soil.copy(), terrain=self._terrain.copy(), bogged=bogged)
        every = np.ones((len(infos), n), dtype=np.bool_)
        out = {}
        for (key, value), mask in zip(infos.items(), every):
            out[key], out[f"_{key}"] = value, mask
        has_reason = None if reasons is None else reasons.astype(bool)
        if has_reason is not None and has_reason.any():
            out["reason"], out["_reason"] = reasons.copy(), has_reason
            detail = np.full(n, None, dtype=object)
            for i in np.flatnonzero(has_reason):
                if reasons[i] != "time_limit" and self._event[i] is not None:  # terminated, an event found
                    detail[i] = self._event[i].detail
            has_event = detail.astype(bool)
            if has_event.any():
                out["event"], out["_event"] = detail, has_event
        return out

    def _state(self) -> tuple:
        """`agro_mj.gym.vector_steps.after_period`'s state: the same tuple while the episodes'
        arrays stay the same."""
        episodes = self._episodes.arrays()
        if self._period_state is None or self._period_state[2] is not episodes:
            envs = (self._t, self._hint, self._rows, self._obs, self._s, self._masks, self._a0, self._last_a0,
                    self._speed_cmd, self._steer_cmd, self._stalled, self._rewards, self._codes, self._stalled_after)
            self._period_state = (self._course, envs, episodes)
        return self._period_state

    def _plants(self) -> PlantBatch:
        """The batch of the environments' plants (gathered again after a reset gave one a new
        plant: `_restart`)."""
        if self._batch is None:
            self._batch = PlantBatch([env.plant for env in self.envs], self.threads)
        return self._batch

    def close_extras(self, **kwargs) -> None:
        for env in self.envs:
            env.close()


def _checked(actions: np.ndarray, moving: np.ndarray) -> np.ndarray:
    """The actions as float (num_envs, 2), clipped to [-1, 1]; the first row of a moving
    environment that `checked_action` refuses raises its `ActionError`."""
    try:
        a = np.asarray(actions, dtype=np.float64)
        ok = bool(np.isfinite(a[moving]).all())
    except (TypeError, ValueError):
        a, ok = None, False
    if not ok:
        a = np.array([checked_action(row) if go else (0.0, 0.0) for row, go in zip(actions, moving)])
    return np.clip(a, -1.0, 1.0)
