"""``agro-mj bench`` figures of the Gymnasium environment (registered in `agro_mj.bench`)."""

from __future__ import annotations

import math
import time

import numpy as np


def preview_policy(env):
    """A cheap path follower on the observation: pure pursuit of the 2 m preview point
    (steer = atan(2 L y / d^2)) at the scenario's reference speed, as an action."""
    e = env.unwrapped
    wheelbase, speed = e.vehicle.wheelbase, e.v_ref(0.0)

    def act(obs):
        return e.command_to_action(math.atan(2.0 * wheelbase * float(obs[12]) / 4.0), speed)

    return act


def preview_actions(env):
    """`preview_policy` for a batch of observations, as a learner hands a vectorised
    environment its actions: (N, obs) -> (N, 2) float32, each row the action `preview_policy`
    gives that observation (NumPy's arctan may differ from ``math.atan`` in the last bit).
    ``env``: a single environment or a vectorised one (its first environment's vehicle)."""
    e = env.unwrapped
    e = e.envs[0] if hasattr(e, "envs") else e
    wheelbase, speed = e.vehicle.wheelbase, e.v_ref(0.0)
    speed_action = 2.0 * speed / e.max_speed - 1.0

    def act(obs):
        steer = np.arctan(2.0 * wheelbase * np.asarray(obs[:, 12], dtype=np.float64) / 4.0)
        a = np.empty((len(steer), 2))
        a[:, 0], a[:, 1] = steer / e.steer_limit, speed_action
        return np.clip(a, -1.0, 1.0).astype(np.float32)

    return act


def bench_gym(quick: bool = False) -> dict:
    """gym_steps_per_s: environment steps per second of ``agro_mj/PathFollow-v0`` on the
    analytic plant at its defaults (dlc on hard ground, 20 Hz control, 2 ms physics step),
    made by ``gymnasium.make``, driven by `preview_policy` (episodes reset when they end);
    gym_steps_per_s_multibody: the same on the multibody plant. Best of 3 (quick: 1) runs of
    2000 (quick: 400) steps."""
    import gymnasium

    import agro_mj.gym  # noqa: F401  (registers the environment)

    n, repeats = (400, 1) if quick else (2000, 3)
    out = {}
    for model, key in (("analytic", "gym_steps_per_s"), ("multibody", "gym_steps_per_s_multibody")):
        env = gymnasium.make("agro_mj/PathFollow-v0", model=model)
        act = preview_policy(env)
        obs, _ = env.reset(seed=0)
        for _ in range(50):  # warm up (compilation, first episode)
            obs, _, term, trunc, _ = env.step(act(obs))
        best = math.inf
        for r in range(repeats):
            obs, _ = env.reset(seed=r)
            t0 = time.perf_counter()
            for _ in range(n):
                obs, _, term, trunc, _ = env.step(act(obs))
                if term or trunc:
                    obs, _ = env.reset()
            best = min(best, time.perf_counter() - t0)
        out[key] = round(n / best, 1)
        env.close()
    return out
