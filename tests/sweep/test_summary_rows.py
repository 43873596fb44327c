"""The sweep's summary from the rows it checked as its runs finished (`write_summary`'s
``checked``): the same table as rebuilt from the json rows on disk, each row read once.

Reference: `agro_mj.sweep.write_summary` of the same folder with nothing checked (every row
read from its file and verified then)."""

import pandas as pd

import agro_mj.sweep as sweep_package
from agro_mj.sweep import iter_runs, sweep, write_summary
from agro_mj.sweep import files


def test_the_summary_of_rows_checked_as_runs_finish_equals_the_one_rebuilt_from_the_files(tmp_path, monkeypatch):
    grid = {"speed": [0.8, 1.6, 2.4], "soil": ["hard", "sandy_loam"]}
    fixed = {"model": "multibody", "duration": 0.1}
    reads = []
    real = files.load_finished
    monkeypatch.setattr(sweep_package, "load_finished", lambda d, rid: reads.append(rid) or real(d, rid))
    monkeypatch.setattr(files, "load_finished", lambda d, rid: reads.append(rid) or real(d, rid))
    df = sweep("straight", grid, tmp_path, workers=0, batch=4, progress=False, duration=0.1)
    ids = [r["run_id"] for r in iter_runs(grid, "straight", **fixed)]
    assert sorted(reads) == sorted(ids * 2)  # none finished before (the resume look), then each checked once
    monkeypatch.setattr(files, "load_finished", real)
    rebuilt = write_summary(tmp_path, iter_runs(grid, "straight", **fixed), spec=None)
    pd.testing.assert_frame_equal(df, rebuilt, check_exact=True)
    assert list(df["run_id"]) == ids


def test_a_row_changed_after_it_was_checked_is_the_files_at_the_next_rebuild(tmp_path):
    grid = {"speed": [0.8, 1.6]}
    sweep("straight", grid, tmp_path, workers=0, batch=2, progress=False, duration=0.1)
    first = next(iter(iter_runs(grid, "straight", model="multibody", duration=0.1)))["run_id"]
    (tmp_path / "runs" / f"{first}.json").write_text("{}")  # broken: that run is no longer finished
    again = write_summary(tmp_path, iter_runs(grid, "straight", model="multibody", duration=0.1))
    assert first not in set(again["run_id"]) and len(again) == 1
