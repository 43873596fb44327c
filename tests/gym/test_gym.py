"""The Gymnasium environment agro_mj/PathFollow-v0 (issues 15 and 22)."""

import math
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import agro_mj.gym  # noqa: F401  (registers the environment)
from agro_mj.gym.bench import preview_policy
from agro_mj.gym.path_follow import OBSERVATION, PathFollowEnv

ENV_ID = "agro_mj/PathFollow-v0"
ROOT = Path(__file__).resolve().parents[2]


def make(**kw):
    return gymnasium.make(ENV_ID, disable_env_checker=True, **kw)


def test_registered_on_import_with_the_default_episode_as_time_limit():
    spec = gymnasium.registry[ENV_ID]
    assert spec.entry_point == "agro_mj.gym.path_follow:PathFollowEnv"
    assert spec.max_episode_steps == 200  # the dlc's 10 s at 20 Hz
    env = gymnasium.make(ENV_ID)
    assert env.spec.max_episode_steps == 200 and env.unwrapped.max_time * env.unwrapped.control_hz == 200
    entry_points = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["entry-points"]
    assert "gymnasium.envs" not in entry_points  # Gymnasium 1.x never loads that group: no dead entry point


def test_made_by_gymnasium_without_importing_agro_mj_first():
    """Gymnasium's own forms, in a fresh process: the module named in the id, and its
    register_envs idiom."""
    code = ("import gymnasium\n"
            "env = gymnasium.make('agro_mj.gym:agro_mj/PathFollow-v0', model='analytic')\n"
            "assert env.reset(seed=0)[0].shape == (15,) and env.spec.max_episode_steps == 200\n"
            "import agro_mj.gym\n"
            "gymnasium.register_envs(agro_mj.gym)\n"
            "print(type(gymnasium.make('agro_mj/PathFollow-v0').unwrapped).__name__)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300,
                         env={**os.environ, "PYTHONWARNINGS": "ignore"})
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "PathFollowEnv"


@pytest.mark.parametrize("model", ["analytic", "multibody"])
def test_passes_the_gymnasium_env_checker_with_rendering(model):
    env = gymnasium.make(ENV_ID, model=model, scenario="dlc", soil="hard", terrain="flat", render_mode="rgb_array",
                         render_size=(96, 72))
    check_env(env.unwrapped)  # renders, and makes the environment again in each render mode
    obs, info = env.reset(seed=3)
    assert env.observation_space.contains(obs) and obs.shape == (len(OBSERVATION),)
    assert info["soil"] == "hard" and info["terrain"] == "flat"
    assert env.metadata["render_fps"] == 20.0
    first = env.render()
    assert first.shape == (72, 96, 3) and first.dtype == np.uint8 and first.std() > 10  # a picture, not a fill
    for _ in range(20):
        env.step(np.array([0.0, 0.5], dtype=np.float32))
    moved = env.render()  # the chase camera follows the robot over the checkered ground: the picture changes
    assert moved.shape == first.shape and np.abs(moved.astype(int) - first).mean() > 1.0
    env.close()
    env.close()


def test_render_draws_the_plant_pose_with_the_viz_renderer(monkeypatch):
    """The frame is the viz layer's FrameRenderer of the plant's MJCF pose, on a new ground
    after a reset drew another terrain."""
    from agro_mj.viz import render as viz_render

    poses = []
    original = viz_render.FrameRenderer.render_qpos
    monkeypatch.setattr(viz_render.FrameRenderer, "render_qpos",
                        lambda self, qpos, *a, **k: poses.append(np.array(qpos)) or original(self, qpos, *a, **k))
    env = make(model="multibody", terrains=["flat", "iso_c"], render_mode="rgb_array", render_size=(64, 48))
    seen = set()
    for seed in range(4):
        env.reset(seed=seed)
        env.render()
        np.testing.assert_array_equal(poses[-1], env.unwrapped.plant.qpos())
        seen.add((env.unwrapped._terrain_name, id(env.unwrapped._renderer)))
    assert len({t for t, _ in seen}) == 2 and len(seen) >= 2  # a new renderer for a new ground
    env.close()


def test_render_without_a_mode_warns_and_bad_render_options_are_refused(monkeypatch):
    said = []
    monkeypatch.setattr(gymnasium.logger, "warn", lambda text, *a, **k: said.append(text))
    env = make()
    env.reset(seed=0)
    assert env.unwrapped.render() is None and any("render_mode" in s for s in said)
    for kwargs, words in (({"render_mode": "human"}, ["human", "rgb_array"]),
                          ({"render_mode": "rgb_array", "render_size": (0, 10)}, ["render_size", "1..4096"]),
                          ({"render_mode": "rgb_array", "camera": "drone"}, ["drone", "chase"])):
        with pytest.raises(ValueError) as exc:
            PathFollowEnv(**kwargs)
        assert all(w in str(exc.value) for w in words), str(exc.value)


@pytest.mark.parametrize("model", ["analytic", "multibody"])
def test_follows_the_course_with_a_simple_policy(model):
    env = make(model=model, scenario="dlc", soil="hard", max_time=4.0)
    act = preview_policy(env)
    obs, _ = env.reset(seed=0)
    total, n = 0.0, 0
    while True:
        obs, r, term, trunc, info = env.step(act(obs))
        total, n = total + r, n + 1
        assert abs(obs[0]) < 0.3  # within the lane
        if term or trunc:
            break
    assert info["reason"] == "time_limit" and n == 80  # 4 s at 20 Hz
    assert total > 0.8 * n  # progress near 1 per step, small penalties
    assert info["s"] == pytest.approx(3.0 * 4.0, rel=0.1)


def test_seeded_randomisation_of_soil_terrain_and_start():
    env = make(model="analytic", soils=["hard", "sandy_loam", "clayey_soil"], terrains=["flat", "iso_c"],
               start_offset=0.2, start_heading=0.05)
    first = env.reset(seed=7)
    again = env.reset(seed=7)
    assert np.array_equal(first[0], again[0]) and first[1]["soil"] == again[1]["soil"]
    draws = {(i["soil"], i["terrain"], round(float(o[0]), 6)) for o, i in (env.reset(seed=s) for s in range(8))}
    assert len({d[0] for d in draws}) >= 2 and len({d[1] for d in draws}) == 2
    assert len({d[2] for d in draws}) == 8  # the start offset differs per seed
    assert all(abs(d[2]) <= 0.2 + 1e-6 for d in draws)


@pytest.mark.parametrize("model", ["analytic", "multibody"])
def test_a_repeated_start_settles_once_and_its_episodes_equal_a_fresh_environments(monkeypatch, model):
    """Reference: a new environment, whose plant settles its own start; the same seed and
    actions after an episode on a used plant, its start restored, give the same bits."""
    from agro_mj.plants.base import TyreSoilPlant

    def episode(env, steps=30):
        rng = np.random.default_rng(3)
        out = [env.reset(seed=5)[0]]
        for _ in range(steps):
            out.append(env.step(rng.uniform(-1.0, 1.0, 2).astype(np.float32))[0])
        return np.array(out)

    settles = []
    real = TyreSoilPlant.settle
    monkeypatch.setattr(TyreSoilPlant, "settle", lambda plant: settles.append(plant) or real(plant))
    used = make(model=model, soil="sandy_loam")
    first, again = episode(used), episode(used)
    assert len(settles) == 1  # the second reset restored the start the first settled
    fresh = episode(make(model=model, soil="sandy_loam"))
    assert len(settles) == 2
    assert first.tobytes() == fresh.tobytes() and again.tobytes() == fresh.tobytes()
    moved = make(model=model, soil="sandy_loam", start_offset=0.2)
    moved.reset(seed=1)
    moved.reset(seed=2)
    assert len(settles) == 4  # another start pose: settled afresh


def run_until_done(env, action, seed=0, limit=400):
    env.reset(seed=seed)
    for _ in range(limit):
        obs, r, term, trunc, info = env.step(np.asarray(action, dtype=np.float32))
        if term or trunc:
            return obs, r, term, trunc, info
    raise AssertionError("episode did not end")


def test_termination_reasons():
    env = make(off_course=100.0)
    obs, r, term, _, info = run_until_done(env, [1.0, 1.0])  # full lock, top speed
    roll_limit = env.unwrapped.vehicle.tip_over_angles[0]  # run.events' rolled_over: the static tip-over angle
    assert term and info["reason"] == "rolled_over" and abs(obs[7]) > roll_limit and "tip-over" in info["event"]
    assert r < -5.0  # the failure penalty
    obs, _, term, _, info = run_until_done(make(off_course=100.0, rollover_angle=math.radians(15)), [1.0, 1.0])
    assert term and info["reason"] == "tilt_limit" and math.radians(15) < abs(obs[7]) < roll_limit
    obs, _, term, _, info = run_until_done(make(soil="snow"), [0.0, 0.0])
    assert term and info["reason"] == "bogged_down" and obs[14] > 0.135  # sunk beyond the wheel radius
    obs, _, term, _, info = run_until_done(make(), [0.0, 0.25])  # straight on: leaves the lane change
    assert term and info["reason"] == "off_course" and abs(obs[0]) > 1.0
    _, _, term, trunc, info = run_until_done(make(max_time=1.0), [0.0, 0.25])
    assert trunc and not term and info["reason"] == "time_limit" and info["t"] == pytest.approx(1.0)
    env = make(length_scale=0.05, run_in=0.5, max_time=60.0, max_episode_steps=-1)  # the env's own limit only
    act = preview_policy(env)
    obs, _ = env.reset(seed=0)
    while True:
        obs, r, term, trunc, info = env.step(act(obs))
        if term or trunc:
            break
    assert term and info["reason"] == "course_end"


def test_actions_map_to_the_vehicle_limits():
    e = make().unwrapped
    assert e.action_to_command([1.0, 1.0]) == pytest.approx((e.steer_limit, e.vehicle.drive.max_speed))
    assert e.action_to_command([-1.0, -1.0]) == pytest.approx((-e.steer_limit, 0.0))
    assert e.action_to_command([5.0, 0.0])[0] == pytest.approx(e.steer_limit)  # clipped
    assert e.command_to_action(*e.action_to_command([0.3, -0.2])) == pytest.approx([0.3, -0.2], abs=1e-6)
    e.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        e.step([math.nan, 0.0])


@pytest.mark.parametrize("kwargs, words", [
    ({"model": "bicycle"}, ["bicycle", "analytic", "multibody"]),
    ({"scenario": "step_steer"}, ["step_steer", "dlc"]),
    ({"soil": "tarmac"}, ["tarmac"]),
    ({"control_hz": 30.0}, ["control_hz", "30"]),
    ({"soils": ["hard", "lava"]}, ["soils", "lava"]),
    ({"terrains": ["moon"]}, ["terrains", "moon"]),
    ({"reward_weights": {"smile": 1.0}}, ["reward_weights", "smile"]),
    ({"off_course": -1.0}, ["off_course"]),
])
def test_bad_options_are_refused(kwargs, words):
    with pytest.raises((ValueError, KeyError)) as exc:
        make(**kwargs)
    assert all(w in str(exc.value) for w in words), str(exc.value)


def test_bench_reports_the_pinned_key():
    from agro_mj.bench import BENCHMARKS

    assert any(fn.__name__ == "bench_gym" for fn in BENCHMARKS)
    from agro_mj.gym.bench import bench_gym

    figures = bench_gym(quick=True)
    assert figures["gym_steps_per_s"] > 0 and figures["gym_steps_per_s_multibody"] > 0


def test_the_batched_preview_policy_gives_each_observation_the_single_policys_action():
    """Reference: `preview_policy`, one observation at a time (NumPy's arctan may round the
    last bit differently from ``math.atan``: at most 1 float32 ulp)."""
    from agro_mj.gym.bench import preview_actions

    env = make(model="analytic", max_time=2.0)
    act = preview_policy(env)
    obs, _ = env.reset(seed=3)
    seen = [obs]
    for _ in range(30):
        obs = env.step(act(obs))[0]
        seen.append(obs)
    seen = np.array(seen)
    seen[::4, 12] *= 40.0  # some far off the path: the steer clipped at its limit
    batched = preview_actions(env)(seen)
    assert batched.dtype == np.float32 and batched.shape == (len(seen), 2)
    np.testing.assert_array_max_ulp(batched, np.array([act(o) for o in seen]), maxulp=1)
    assert (np.abs(batched[::4, 0]) == 1.0).any() and (np.abs(batched[1::4, 0]) < 1.0).all()
