"""The vectorised environment's bench figures (``agro-mj bench``): its steps per second, its
scaling over threads and its rate over the single environment (`agro_mj.gym.vector`)."""

from __future__ import annotations

import numpy as np

from agro_mj.gym.bench import preview_actions, preview_policy


SHORT_EPISODE = 10
"""The episode length [steps] of ``vector_env_reset_overhead``: every environment resets
about four times in a round of 40 steps."""


def bench_vector_env(quick: bool = False) -> dict:
    """vector_env_steps_per_s / vector_env_steps_per_s_multibody: environment steps per second
    (64 (quick: 16) environments x vector steps over the wall time) of ``gymnasium.make_vec(
    "agro_mj/PathFollow-v0", num_envs=64, vectorization_mode="vector_entry_point",
    threads=2)`` on the analytic / multibody plant at its defaults, every environment driven by
    `preview_policy` computed for all of them at once (`preview_actions`: the (N, 2) action
    array a learner's batched policy hands a vector; the single environment gets its action
    from `preview_policy`, one observation a step), ends autoreset; vector_env_scaling_2: the
    analytic vector's rate on 2 threads over 1 (vector_env_scaling_2_multibody the same on the
    multibody plant); and vector_env_over_gym (_multibody): the vector's rate over the single environment's
    (``gym_steps_per_s``' loop), timed in the same interleaved rounds. Targets:
    vector_env_over_gym at least 2.2, vector_env_scaling_2 at least 1.8. Best of 3 (quick: 1)
    rounds of 40 (quick: 10) vector steps and 2000 (quick: 400) single steps.
    vector_env_reset_overhead (_multibody): the 2-thread vector's time for the same steps when
    its episodes last `SHORT_EPISODE` steps (``max_episode_steps``: every environment resets on
    the step after each, Gymnasium's autoreset, its start restored, not settled again:
    `agro_mj.plants.settled_starts`) over its time without ends, minus 1 (the median of the
    rounds; a reset step steps no physics for the environments it resets). And
    prange_scaling_2, the machine's own ceiling for vector_env_scaling_2 in the same rounds: a
    batched call of pure arithmetic (`agro_mj.bench.kernels.arithmetic_batch`, 64 items, each
    about 1/64 of the analytic vector's 1-thread step) on 2 threads over 1, its items handed
    out one at a time as the vector's robots are (`agro_mj.batch.kernels.launch`); and
    vector_env_physics_scaling_2 (_multibody), the ceiling of the robots' own work: the vector
    step's physics call alone (`_physics_only`), 2 threads over 1, in the same rounds."""
    import gymnasium
    import numpy as np

    import agro_mj.gym  # noqa: F401  (registers the environment)
    from agro_mj.batch.kernels import launch
    from agro_mj.bench.kernels import arithmetic_batch
    from agro_mj.bench.timing import best, interleaved, ratio

    n_envs, vec_steps, single_steps, rounds = (16, 10, 400, 1) if quick else (64, 40, 2000, 3)
    cases, out = {}, {}
    items, chain = np.zeros(64), 4000 if quick else 14000

    def run_arithmetic(threads):
        with launch(threads):
            for _ in range(vec_steps):
                arithmetic_batch(items, chain)

    cases["arith1"], cases["arith2"] = (lambda: run_arithmetic(1)), (lambda: run_arithmetic(2))
    for model in ("analytic", "multibody"):
        single = gymnasium.make("agro_mj/PathFollow-v0", model=model)
        act = preview_policy(single)
        state = {"obs": single.reset(seed=0)[0]}

        def run_single(env=single, act=act, state=state):
            for _ in range(single_steps):
                obs, _, term, trunc, _ = env.step(act(state["obs"]))
                state["obs"] = env.reset()[0] if term or trunc else obs

        cases[f"single_{model}"] = run_single
        for threads, episode in ((1, None), (2, None), (2, SHORT_EPISODE)):
            vec = gymnasium.make_vec("agro_mj/PathFollow-v0", num_envs=n_envs, vectorization_mode="vector_entry_point",
                                     model=model, threads=threads, max_episode_steps=episode)
            vstate, batch_act = {"obs": vec.reset(seed=0)[0]}, preview_actions(vec)

            def run_vec(vec=vec, act=batch_act, vstate=vstate):
                for _ in range(vec_steps):
                    vstate["obs"] = vec.step(act(vstate["obs"]))[0]

            cases[f"vec{threads}_{model}" if episode is None else f"short_{model}"] = run_vec
        for threads in (1, 2):
            vec = gymnasium.make_vec("agro_mj/PathFollow-v0", num_envs=n_envs, vectorization_mode="vector_entry_point",
                                     model=model, threads=threads)
            obs = vec.reset(seed=0)[0]
            vec.step(preview_actions(vec)(obs))  # the commands its periods hold
            cases[f"physics{threads}_{model}"] = lambda vec=vec: _physics_only(vec, vec_steps)
    times = interleaved(cases, rounds)
    for model, suffix in (("analytic", ""), ("multibody", "_multibody")):
        vec_rate = n_envs * vec_steps / best(times, f"vec2_{model}")
        out[f"vector_env_steps_per_s{suffix}"] = round(vec_rate, 1)
        out[f"vector_env_scaling_2{suffix}"] = round(ratio(times, f"vec1_{model}", f"vec2_{model}"), 2)
        # (n_envs vec_steps / t_vec) / (single_steps / t_single), the median of the rounds' ratios
        out[f"vector_env_over_gym{suffix}"] = round(ratio(times, f"single_{model}", f"vec2_{model}")
                                                    * n_envs * vec_steps / single_steps, 2)
        out[f"vector_env_reset_overhead{suffix}"] = round(ratio(times, f"short_{model}", f"vec2_{model}") - 1.0, 3)
        out[f"vector_env_physics_scaling_2{suffix}"] = round(ratio(times, f"physics1_{model}", f"physics2_{model}"), 2)
    out["prange_scaling_2"] = round(ratio(times, "arith1", "arith2"), 2)
    return out


def _physics_only(vec, steps: int) -> None:
    """``steps`` of the physics call alone of a vector's step, as `PathFollowVectorEnv.step`
    makes it (every robot's period with its follow-up on its thread: observation, reward, row
    log, screen), the commands of its last step held, without the step's Python around it (no
    action check, ends or infos). ``vec`` serves this bench only: its episodes are not ended."""
    from agro_mj.gym.vector_steps import PERIOD
    from agro_mj.physics.drivetrain import MODE_DRIVE

    env = vec.unwrapped
    first, moving = env.envs[0], np.ones(env.num_envs, dtype=bool)
    idx = np.flatnonzero(moving)
    for _ in range(steps):
        env._t += 1.0 / first.control_hz
        env._episodes.reserve(idx)
        env._plants().advance(first.substeps, env._steer_cmd, env._speed_cmd, MODE_DRIVE, moving, PERIOD,
                              env._state())
