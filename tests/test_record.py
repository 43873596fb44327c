"""rerun recordings (viz.record): they read back with rerun's own reader, with the entities."""

import numpy as np
import pytest
from rerun.chunk import RrdReader

from terrain.heightfield import Heightfield
from viz.record import SIGNALS, WHEEL_QUANTITIES, body_poses, record
from viz.render import FrameRenderer, result_frames
from viz.video import write_mp4

from test_render import scene_model, synthetic_result


@pytest.fixture(scope="module")
def model():
    return scene_model()


def _entities(path) -> set[str]:
    return set(RrdReader(path).store().schema().entity_paths())


def test_comparison_recording_has_scene_signals_and_video(tmp_path, model):
    mb = synthetic_result(model, plant="multibody")
    an = synthetic_result(model, plant="analytic", phase=0.3)
    video = tmp_path / "run.mp4"
    with FrameRenderer(model, 160, 120, "chase", shadows=False) as fr:
        write_mp4(result_frames(fr, mb, 30), video, 30)
    path = record([mb, an], tmp_path / "run.rrd", model=model, video_path=video)
    names = _entities(path)
    for plant in ("multibody", "analytic"):
        for s in SIGNALS:
            assert f"/signals/{s}/{plant}" in names
        for q in WHEEL_QUANTITIES:
            assert f"/wheels/{q}/fl/{plant}" in names and f"/wheels/{q}/rr/{plant}" in names
        for body in ("chassis", "wheel_fl", "wheel_rr", "steer_fl"):
            assert f"/world/{plant}/{body}" in names
        assert f"/world/{plant}/trajectory" in names
    assert {"/world/terrain", "/world/course/cones", "/world/course/path", "/video"} <= names
    assert len(RrdReader(path).blueprints()) == 1  # the default layout travels with the data
    assert path.stat().st_size < 5e6


def test_single_run_with_a_heightfield_terrain(tmp_path, model):
    res = synthetic_result(model)
    res.meta.pop("course")
    hf = Heightfield(np.random.default_rng(1).normal(size=(50, 80)) * 0.02, 0.1, (-2.0, -2.5))
    names = _entities(record(res, tmp_path / "one.rrd", model=model, terrain=hf))
    assert "/world/terrain" in names and "/signals/yaw_rate/multibody" in names
    assert "/video" not in names and "/world/course/cones" not in names


def test_body_poses_follow_qpos(model):
    res = synthetic_result(model)
    pos, quat = body_poses(model, res.qpos)
    chassis = 1
    np.testing.assert_allclose(pos[:, chassis, :2], res.qpos[:, :2])
    np.testing.assert_allclose(quat[:, chassis], res.qpos[:, [4, 5, 6, 3]], atol=1e-12)  # xyzw
