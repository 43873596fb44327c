"""A batched sweep writes each run's ruts as a run alone does (``runs/<run_id>.ground.npz``,
`agro_mj.run.ground_files.save_ground`).

Reference: the same grid swept without batches (each run's table written by
`agro_mj.run.saved.write_result_table`, its ruts beside it) and each run simulated alone
(``Result.ground_history``): the same ground updates, node block and heights to the bit."""

from __future__ import annotations

import json

import numpy as np

import agro_mj
from agro_mj.sweep import load_run_ground, sweep

GRID = {"speed": [1.0, 2.0], "ruts": [True, False]}


def _same(a, b) -> None:
    assert len(a) == len(b)
    for x, y in zip(a, b):
        assert (x.t, x.j0, x.j1, x.i0, x.i1) == (y.t, y.j0, y.j1, y.i0, y.i1)
        assert x.heights.dtype == y.heights.dtype and x.heights.tobytes() == y.heights.tobytes()


def test_a_batched_sweep_writes_each_runs_ruts_as_a_run_alone(tmp_path):
    fixed = {"soil": "sandy_loam", "duration": 0.3}
    sweep("straight", GRID, tmp_path / "alone", workers=0, progress=False, **fixed)
    out = tmp_path / "batched"
    df = sweep("straight", GRID, out, workers=0, progress=False, batch=4, threads=2, **fixed)
    assert df.success.all() and df.series.nunique() == 1  # one chunk
    for rid, speed, ruts in zip(df.run_id, df.speed, df.ruts):
        path = out / "runs" / f"{rid}.ground.npz"
        series = json.loads((out / "runs" / f"{rid}.json").read_text())["series"]
        if not ruts:
            assert not path.exists() and "ground" not in series and load_run_ground(out, rid) == []
            continue
        assert path.is_file() and series["ground"] == {"file": path.name, "updates": 1}
        ground = load_run_ground(out, rid)
        single = agro_mj.simulate("straight", speed=speed, ruts=True, **fixed).ground_history
        _same(ground, single)
        _same(ground, load_run_ground(tmp_path / "alone", rid))
        assert ground[0].heights.size and np.any(ground[0].heights < 0.0)  # the wheels sank in: ruts

