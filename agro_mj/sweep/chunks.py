"""A sweep's runs in chunks (``sweep(..., batch=N)``, ``agro-mj sweep --batch N``): the runs of
a chunk advance together (`agro_mj.batch.simulate_many`), their time series go into one
Parquet file, ``runs/chunk-<digest>.parquet`` (the runs' rows one after another, a
``chunk_run`` column first: the run's index in the file's list of run ids), and each run
still gets its own ``runs/<run_id>.json`` row, written after the chunk's file: it marks that
run finished, and its ``series`` check names the chunk's file, its digest and row count and
where the run's rows are (``first``, ``count``, ``columns``). A run that made ruts gets its
ground at each pass end in ``runs/<run_id>.ground.npz``, as a run alone does
(`agro_mj.run.ground_files.save_ground`, written before its json row, which names it under
``series.ground``: `load_run_ground` reads it back).

So resume works per run (`agro_mj.sweep.files.load_finished` checks a run's row against the
chunk file it names), and so do the fault rules: a run that faults, has a terminal event or
cannot be described fails alone with its reason, the others of its chunk are untouched; if
the batched call itself raises, the chunk's runs run again one by one (`run_one`).
`load_run` gives a run's rows back from either layout.
"""

from __future__ import annotations

import hashlib
import json
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq

from agro_mj.sweep.files import file_digest, load_finished, write_row
from agro_mj.sweep.runs import describe_run, error_text, run_one, summary_row

RUN_COLUMN = "chunk_run"
"""A chunk file's first column: which of its runs a row belongs to (an index into the run ids
of its ``agro_mj.description``), numeric like every other column (Parquet's fast path)."""
RUN_COLUMN_META = ("", "the run these rows belong to: its index in the file's agro_mj.description runs")


def chunk_name(run_ids: list[str]) -> str:
    """The chunk file's name: a digest of its runs' ids, so a resumed sweep never overwrites
    a chunk whose runs (some of them finished) are not exactly these."""
    return "chunk-" + hashlib.sha256("\n".join(run_ids).encode()).hexdigest()[:16] + ".parquet"


def run_chunk(task: dict) -> list[dict]:
    """Run a chunk (``task``: ``chunk``, a list of `run_one` tasks; ``out``; ``threads``, numba
    threads of the batched calls), write its file and each run's row; return the rows in order.
    A run's ``wall_s`` is its share of the chunk's wall time."""
    from agro_mj.batch import simulate_many
    from agro_mj.run.simulation import fault_message
    from agro_mj.run.ground_files import save_ground

    t0 = time.perf_counter()
    members = task["chunk"]
    runs_dir = Path(task["out"]) / "runs"
    runs, errors = [], {}
    for member in members:
        try:
            runs.append(describe_run(member["scenario"], member["inputs"]))
        except Exception as exc:  # this run only: it fails with the reason, the chunk goes on
            runs.append(None)
            errors[member["run_id"]] = error_text(exc)
    try:
        results = iter(simulate_many([r for r in runs if r is not None], threads=task.get("threads", 1)))
    except Exception:  # not one run's fault: run them alone, each with its own rule
        return [run_one(member) for member in members]
    done = []
    for member, run in zip(members, runs):
        result = next(results) if run is not None else None
        error = errors.get(member["run_id"]) or (fault_message(result) if result is not None and result.error else None)
        done.append((member, run, result, error))
    table, columns, places = chunk_table([(member["run_id"], result) for member, _, result, _ in done
                                          if result is not None and len(result.table)])
    name = check = None
    if places:
        name = chunk_name([m["run_id"] for m in members])
        write_chunk(runs_dir / name, table, columns, list(places))
        check = {"rows": len(table), "sha256": file_digest(runs_dir / name)}
    grounds = {}
    for member, _, result, _ in done:  # each run's ruts beside it, as a run alone writes them
        if member["run_id"] in places:
            ground = save_ground(result.ground_history, runs_dir / f"{member['run_id']}.parquet")
            grounds[member["run_id"]] = {"ground": ground} if ground is not None else {}
    wall = (time.perf_counter() - t0) / len(members)
    rows = []
    for member, run, result, error in done:
        row, events = summary_row(member, run, result, error)
        place = places.get(member["run_id"])
        row["series"] = f"runs/{name}" if place is not None else None
        row["wall_s"] = round(wall, 4)
        description = result.meta["run"] if result is not None else None  # run.to_json(), made once
        write_row(runs_dir, row, events, run=description,
                  series={**check, **place, **grounds[member["run_id"]]} if place is not None else None)
        rows.append(row)
    return rows


def chunk_table(runs: list) -> tuple[pd.DataFrame | None, dict, dict]:
    """The chunk file's rows, column -> (unit, description) and each run's place (``first``,
    ``count``, ``columns``) from ``runs`` ((run id, `Result` with rows) pairs): `RUN_COLUMN`,
    then each run's rows as `agro_mj.run.saved.result_frame` gives them, one run after
    another (runs of one plant, the same columns: stacked column by column; else pandas'
    concat, which leaves a column a run lacks empty)."""
    from agro_mj.run.saved import result_frame, state_names

    if not runs:
        return None, {}, {}
    frame, described = result_frame(runs[0][1])
    names = frame.columns.tolist()  # (pandas' str columns iterate slowly: tolist)
    counts = [len(r.table) for _, r in runs]
    starts = np.concatenate([[0], np.cumsum(counts)])
    places = {rid: {"first": int(first), "count": n, "columns": names}
              for (rid, _), first, n in zip(runs, starts, counts)}
    columns = {RUN_COLUMN: RUN_COLUMN_META, **described}
    kinds = [(r.table.columns.tolist(), list(r.table.dtypes), state_names(r)) for _, r in runs]
    if any(kind != kinds[0] for kind in kinds):  # several plants: each run's own frame
        frames = []
        for j, (rid, result) in enumerate(runs):
            frame, described = result_frame(result)
            frame.insert(0, RUN_COLUMN, j)
            columns.update(described)
            frames.append(frame)
            places[rid]["columns"] = list(frame.columns[1:])
        return pd.concat(frames, ignore_index=True), columns, places
    tables = [r.table for _, r in runs]
    values = np.vstack([np.hstack([t.to_numpy(float), np.asarray(r.qpos, float).reshape(len(t), -1),
                                   np.asarray(r.qvel, float).reshape(len(t), -1)]) for t, (_, r) in zip(tables, runs)])
    exact = {c for c, dtype in zip(tables[0].columns, tables[0].dtypes) if dtype != np.float64}  # ints: no float trip
    data = {RUN_COLUMN: np.repeat(np.arange(len(runs), dtype=np.int64), counts)}
    for j, c in enumerate(names):
        data[c] = np.concatenate([t[c].to_numpy() for t in tables]) if c in exact else values[:, j]
    return pd.DataFrame(data), columns, places


def run_task(task: dict) -> list[dict]:
    """The rows of one task of a sweep's executor: a chunk (`run_chunk`) or one run (`run_one`)."""
    return run_chunk(task) if "chunk" in task else [run_one(task)]


def split(task: dict) -> list[dict]:
    """A task's runs as tasks of one run each (a chunk whose worker died is rerun so)."""
    return list(task["chunk"]) if "chunk" in task else [task]


def write_chunk(path: Path, frame: pd.DataFrame, columns: dict, run_ids: list[str]) -> None:
    """The chunk's rows as one self-describing Parquet file (kind ``sweep_chunk``, described
    by its run ids), atomically."""
    from agro_mj.run.tables import save_table

    save_table(frame, path, {c: columns[c] for c in frame.columns.tolist()}, kind="sweep_chunk",
               description={"runs": run_ids})


class RunNotFound(KeyError):
    """`load_run` found no finished run of that id (or its series is gone or changed)."""

    def __str__(self) -> str:
        return str(self.args[0])


def load_run(out, run_id: str) -> pd.DataFrame:
    """The time series of sweep run ``run_id`` in folder ``out`` (the run's table with its state
    columns, as ``runs/<run_id>.parquet`` holds it), from its own file or from its chunk's;
    `RunNotFound` when the run has not finished, has no rows, or its file fails its check."""
    runs_dir = Path(out) / "runs"
    row = load_finished(runs_dir, run_id)
    if row is None:
        raise RunNotFound(f"{out}: no finished run {run_id!r} (runs/{run_id}.json missing, or its series changed)")
    if not row["series"]:
        raise RunNotFound(f"{out}: run {run_id!r} has no rows ({row['reason']})")
    path = Path(out) / row["series"]
    check = json.loads((runs_dir / f"{run_id}.json").read_text())["series"]
    if "first" not in check:
        return pq.read_table(path).to_pandas()
    from agro_mj.run import provenance

    runs = provenance.decode(pq.read_schema(path).metadata, str(path))[provenance.DESCRIPTION]["runs"]
    table = pq.read_table(path, columns=[RUN_COLUMN, *check["columns"]]).slice(check["first"], check["count"])
    owners = [runs[j] for j in table.column(RUN_COLUMN).unique().to_pylist()]
    if owners != [run_id]:
        raise RunNotFound(f"{path}: rows {check['first']} .. {check['first'] + check['count']} belong to {owners}, "
                          f"not to run {run_id!r}")
    return table.drop([RUN_COLUMN]).to_pandas()


def load_run_ground(out, run_id: str) -> list:
    """The ruts of sweep run ``run_id`` in folder ``out``: its ground at each pass end
    (`agro_mj.run.result.GroundUpdate` list, empty for a run without ruts), from
    ``runs/<run_id>.ground.npz`` beside either layout; `RunNotFound` as `load_run`, a
    ``ValueError`` naming the file when the ruts it announces are missing or not readable."""
    from agro_mj.run.ground_files import load_ground
    from agro_mj.run.saved import load_result

    runs_dir = Path(out) / "runs"
    load_run(out, run_id)  # finished, its series checked
    row = load_finished(runs_dir, run_id)
    check = json.loads((runs_dir / f"{run_id}.json").read_text())["series"]
    if "first" not in check:  # its own table, which records its ruts
        return load_result(Path(out) / row["series"]).ground_history
    return load_ground(runs_dir / f"{run_id}.parquet", check.get("ground"), f"runs/{run_id}.json")
