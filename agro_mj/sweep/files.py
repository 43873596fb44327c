"""A sweep's files: each run's json row (written last, atomically: it marks the run finished),
the summary tables rebuilt from those rows in chunks, the sweep's spec, and resuming: a
finished run is trusted only when its json and its series pass `load_finished`'s checks."""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from agro_mj.outputs import atomic_write, temp_path, write_error
from agro_mj.run import provenance
from agro_mj.run.tables import DIGEST_METHOD, float_text, table_digest
from agro_mj.run.units import summary_column
from agro_mj.sweep.grid import canonical
from agro_mj.sweep.metrics import METRICS


ROW_UNITS = "SI"
"""Marks a run's json row whose metrics follow ``docs/outputs.md`` (SI, radians)."""


def jsonable(value):
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        value = float(value)
        return value if math.isfinite(value) else None
    if value is None or isinstance(value, (int, str)):
        return value
    return canonical(value)


ROW_KEYS = ("run_id", "scenario", *METRICS, "success", "reason", "series", "wall_s")
"""Keys every run's summary row has (the schema `load_finished` checks)."""


def file_digest(path: Path) -> str:
    """SHA-256 of a file's bytes (hex)."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


_CHUNK_FACTS: dict = {}


def series_facts(path: Path, chunk: bool) -> tuple[str, int, list[str]]:
    """(`file_digest`, rows, column names) of a series file; a chunk file, which many runs'
    rows name, is read once per version of it (its inode, size and modification time in ns)
    in this process."""
    st = Path(path).stat()
    key = (str(path), st.st_ino, st.st_size, st.st_mtime_ns)
    if chunk and key in _CHUNK_FACTS:
        return _CHUNK_FACTS[key]
    meta = pq.read_metadata(path)
    facts = file_digest(path), meta.num_rows, list(meta.schema.names)
    if chunk:
        if len(_CHUNK_FACTS) > 256:  # a long-lived process keeps only recent chunks
            _CHUNK_FACTS.clear()
        _CHUNK_FACTS[key] = facts
    return facts


def _doc_digest(doc: dict) -> str:
    body = {k: v for k, v in doc.items() if k != "sha256"}
    return hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()


def write_row(runs_dir: Path, row: dict, events=(), run: dict | None = None, series: dict | None = None) -> Path:
    """``runs/<run_id>.json``: the summary row (NaN as null), the run's events, its description
    (``run``: `RunDescription.to_json`, when the run got that far) and its series' check
    (``series``: ``{"rows": n, "sha256": ...}`` of ``runs/<run_id>.parquet``), with a SHA-256 of
    all of it (``sha256``), atomically."""
    path = Path(runs_dir) / f"{row['run_id']}.json"
    doc = {"row": {k: jsonable(v) for k, v in row.items()}, "events": list(events), "run": run,
           "metric_units": ROW_UNITS, "series": series}
    doc["sha256"] = _doc_digest(doc)
    atomic_write(path, lambda p: p.write_text(json.dumps(doc, indent=1)))
    return path


def load_finished(runs_dir: Path, rid: str) -> dict | None:
    """The stored row of a finished run, or None when it must (re)run: the json must parse,
    match its own SHA-256, hold a row of this run with every `ROW_KEYS` key and SI metrics
    (`ROW_UNITS`: an older row's ``max_roll`` was in degrees), and its series (if any) must be
    a Parquet table of the pinned columns with the row count and the SHA-256 the json keeps."""
    path = Path(runs_dir) / f"{rid}.json"
    try:
        doc = json.loads(path.read_text())
        row = doc["row"]
        if doc.get("sha256") != _doc_digest(doc) or row.get("run_id") != rid:
            return None
        if any(k not in row for k in ROW_KEYS) or not isinstance(row["success"], bool):
            return None
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return None
    if doc.get("metric_units") != ROW_UNITS:
        return None
    if row["series"] and not _series_ok(Path(runs_dir).parent / row["series"], doc.get("series")):
        return None
    return row


def _series_ok(path: Path, check) -> bool:
    from agro_mj.run.result import COLUMNS

    if not isinstance(check, dict) or not path.is_file():
        return False
    try:
        digest, rows, names = series_facts(path, chunk="first" in check)
    except (OSError, ValueError, pa.ArrowException):
        return False
    return digest == check.get("sha256") and rows == check.get("rows") and set(COLUMNS) <= set(names)


def write_spec(out: Path, scenario: str, grid: dict, fixed: dict, distance) -> dict:
    """``sweep.json``: the scenario, the grid, the fixed values and the target distance; returns it."""
    spec = {"scenario": scenario, "grid": {k: [jsonable(v) for v in vals] for k, vals in grid.items()},
            "fixed": {k: jsonable(v) for k, v in fixed.items()}, "distance": distance,
            "written": time.strftime("%Y-%m-%dT%H:%M:%S")}
    atomic_write(out / "sweep.json", lambda p: p.write_text(json.dumps(spec, indent=1)))
    return spec


SUMMARY_CHUNK = 2000
"""Rows read and written at a time when the summary is rebuilt (memory stays bounded)."""
CHECKED_ROWS = 20000
"""At most this many rows a sweep keeps, checked as its runs finish, for its summary (the
rest are read when it is rebuilt: memory stays bounded)."""
_ARROW = {"bool": pa.bool_(), "int": pa.int64(), "float": pa.float64(), "str": pa.string()}


def value_kind(values) -> str:
    """``bool``, ``int``, ``float`` or ``str``: the one column type that holds all ``values``
    (None ignored; ints and floats together are floats; anything else is text)."""
    kinds = {type(jsonable(v)) for v in values if jsonable(v) is not None}
    if not kinds:
        return "float"
    if kinds == {bool}:
        return "bool"
    if kinds == {int}:
        return "int"
    if kinds <= {int, float}:
        return "float"
    return "str"


def _column(values: list, kind: str) -> pa.Array:
    if kind == "str":
        values = [None if v is None else v if isinstance(v, str) else str(v) for v in values]
    elif kind == "float":
        values = [None if v is None else float(v) for v in values]
    return pa.array(values, type=_ARROW[kind])


def write_summary(out, runs, kinds: dict[str, str] | None = None, spec: dict | None = None,
                  checked: dict | None = None) -> pd.DataFrame:
    """Rebuild ``summary.parquet`` / ``summary.csv`` from the runs' json rows, in the order of
    ``runs`` (an iterable of `iter_runs`' dicts, consumed once), `SUMMARY_CHUNK` rows at a time;
    runs without a row yet are left out. ``checked``: run id -> its row as `load_finished`
    gave it earlier in this process (None: none), e.g. as each run finished while the others
    ran; the other runs' rows are read now. ``kinds`` types the input columns (`value_kind` of
    each key's grid values; otherwise taken from the first chunk); each Parquet field has its
    unit and meaning (`agro_mj.run.units.summary_column`), the file the sweep's ``spec`` (as in
    ``sweep.json``), the package versions and the digest (`agro_mj.run.provenance`). Both
    files are replaced atomically at the end; returns the summary."""
    out = Path(out)
    paths = (out / "summary.parquet", out / "summary.csv")
    temps = [temp_path(p) for p in paths]
    checked = checked or {}
    rows = (r for r in (checked[rid] if rid in checked else load_finished(out / "runs", rid)
                        for rid in (run["run_id"] for run in runs)) if r is not None)
    columns: list[str] | None = None
    types: dict[str, str] = {}
    chunks, schema = [], None
    try:
        with open(temps[1], "w", newline="") as csv:
            while True:
                chunk = list(itertools.islice(rows, SUMMARY_CHUNK))
                if not chunk:
                    break
                if columns is None:
                    columns, types = _layout(chunk, kinds or {})
                    scenario = chunk[0].get("scenario")
                    schema = pa.schema([pa.field(c, _ARROW[types[c]], metadata=dict(zip(
                        ("unit", "description"), summary_column(c, scenario)))) for c in columns])
                table = pa.table({c: _column([r.get(c) for r in chunk], types[c]) for c in columns}, schema=schema)
                chunks.append(table)
                table.to_pandas().to_csv(csv, header=csv.tell() == 0, index=False, float_format=float_text)
        table = pa.concat_tables(chunks) if chunks else pa.table({})
        frame = table.to_pandas()
        meta = provenance.encode("sweep_summary", spec, table_digest(frame), DIGEST_METHOD)
        pq.write_table(table.replace_schema_metadata({**(table.schema.metadata or {}), **meta}), temps[0])
        for tmp, path in zip(temps, paths):
            os.replace(tmp, path)
    except OSError as exc:  # a full disk: one message naming the file and the space left
        raise write_error(exc, paths[0]) from exc
    finally:
        for tmp in temps:
            tmp.unlink(missing_ok=True)
    return frame


def _layout(chunk: list[dict], kinds: dict[str, str]) -> tuple[list[str], dict[str, str]]:
    """The summary's columns in order (run id, scenario, model, the inputs, the metrics, the
    outcome) and each one's type."""
    keys = list(dict.fromkeys(k for r in chunk for k in r))
    head = [c for c in ("run_id", "scenario", "model") if c in keys]
    tail = list(METRICS) + ["success", "reason", "series", "wall_s"]
    inputs = [c for c in keys if c not in head and c not in tail]
    columns = head + inputs + [c for c in tail if c in keys]
    types = {c: "str" for c in columns}
    types.update({c: "float" for c in (*METRICS, "wall_s")}, success="bool")
    for c in inputs:
        types[c] = kinds.get(c) or value_kind(r.get(c) for r in chunk)
    return columns, types
