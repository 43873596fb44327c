"""The vectorised ``agro_mj/PathFollow-v0``: one batched call for all robots, equal per
environment to the single environment (reference: Gymnasium's own ``SyncVectorEnv`` over
``gymnasium.make`` environments, which defines the autoreset semantics)."""

import gymnasium
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, SyncVectorEnv, VectorEnv

import agro_mj.gym  # noqa: F401  (registers the environment)
from agro_mj.checks import InputError
from agro_mj.gym.vector import PathFollowVectorEnv
from vector_checks import assert_same_infos, assert_same_step

ENV_ID = "agro_mj/PathFollow-v0"


def _actions(rng, n):
    """Random actions with a forward bias, so episodes both run and end."""
    a = rng.uniform(-1.0, 1.0, size=(n, 2))
    a[:, 1] = np.clip(a[:, 1] + 0.6, -1.0, 1.0)
    return a


def _roll(envs, steps, seed=7, n=None):
    rng = np.random.default_rng(seed)
    obs, info = envs.reset(seed=seed)
    out = [(obs, None, None, None, info)]
    for _ in range(steps):
        obs, rew, term, trunc, info = envs.step(_actions(rng, envs.num_envs))
        out.append((obs, rew, term, trunc, info))
    return out


@pytest.mark.parametrize("model", ["analytic", "multibody"])
def test_vector_env_equals_gymnasiums_sync_vector_env_with_autoreset(model):
    """Episodes that end (off course, time limit) and autoreset on the next step: every
    observation, reward and end flag equals SyncVectorEnv's of the single environment."""
    kwargs = dict(model=model, scenario="dlc", start_offset=0.3, start_heading=0.2, max_episode_steps=12)
    vec = gymnasium.make_vec(ENV_ID, num_envs=3, vectorization_mode="vector_entry_point", threads=2, **kwargs)
    assert isinstance(vec.unwrapped, PathFollowVectorEnv) and isinstance(vec, VectorEnv)
    assert vec.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    sync = SyncVectorEnv([lambda: gymnasium.make(ENV_ID, **kwargs)] * 3)
    ours, theirs = _roll(vec, 30), _roll(sync, 30)
    ends = 0
    for (o1, r1, t1, u1, i1), (o2, r2, t2, u2, i2) in zip(ours, theirs):
        np.testing.assert_array_equal(o1, o2)
        assert_same_infos(i1, i2)
        if r1 is not None:
            np.testing.assert_array_equal(r1, r2)
            np.testing.assert_array_equal(t1, t2)
            np.testing.assert_array_equal(u1, u2)
            ends += int(t1.sum() + u1.sum())
    assert ends >= 3  # the comparison covers ends and the resets after them
    assert vec.observation_space.shape == (3, 15) and vec.action_space.shape == (3, 2)
    vec.close()
    sync.close()


def test_same_step_autoreset_reports_the_final_observation():
    kwargs = dict(model="analytic", scenario="dlc", max_episode_steps=5)
    vec = PathFollowVectorEnv(num_envs=2, autoreset_mode="SameStep", **kwargs)
    sync = SyncVectorEnv([lambda: gymnasium.make(ENV_ID, **kwargs)] * 2, autoreset_mode=AutoresetMode.SAME_STEP)
    for envs in (vec, sync):
        envs.reset(seed=1)
    finals = 0
    for _ in range(6):
        a = np.tile([0.0, 0.2], (2, 1))
        (o1, r1, t1, u1, i1), (o2, r2, t2, u2, i2) = vec.step(a), sync.step(a)
        assert_same_step((o1, r1, t1, u1, i1), (o2, r2, t2, u2, i2))
        assert ("final_obs" in i1) == ("final_obs" in i2)
        if "final_obs" in i1:
            finals += 1
            for j in range(2):
                np.testing.assert_array_equal(i1["final_obs"][j], i2["final_obs"][j])
            np.testing.assert_array_equal(i1["_final_obs"], i2["_final_obs"])
            assert_same_infos(i1["final_info"], i2["final_info"])
        assert_same_infos(*({k: v for k, v in i.items() if "final" not in k} for i in (i1, i2)))
    assert finals == 1 and vec.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP


@pytest.mark.parametrize("kwargs, name", [
    (dict(num_envs=0), "num_envs"),
    (dict(num_envs=2.5), "num_envs"),
    (dict(num_envs=2, threads=0), "threads"),
    (dict(num_envs=2, autoreset_mode="sometimes"), "autoreset_mode"),
    (dict(num_envs=2, max_episode_steps=0), "max_episode_steps"),
])
def test_bad_vector_options_are_refused(kwargs, name):
    with pytest.raises(InputError) as info:
        PathFollowVectorEnv(model="analytic", **kwargs)
    assert info.value.name == name


def test_bad_actions_are_refused_naming_the_shape():
    vec = PathFollowVectorEnv(num_envs=2, model="analytic")
    vec.reset(seed=0)
    with pytest.raises(ValueError, match=r"not \(2, 2\)"):
        vec.step(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="not finite"):
        vec.step(np.array([[0.0, 0.0], [np.nan, 0.0]]))
