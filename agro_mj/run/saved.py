"""A run on disk: `save_result` writes the table and its ``.json`` sidecar, `load_result`
reads them back into a `agro_mj.run.result.Result` (``Result.save`` / ``Result.load``).

The file's columns are the result table's followed by the MJCF state, ``qpos_*`` then
``qvel_*`` (names and units: `agro_mj.plants.layout.state_columns`). A Parquet file describes
itself (`agro_mj.run.provenance`: the resolved run description, the package versions, the
digest, and the rest of the run in ``agro_mj.result``), so it loads and replays alone. The
sidecar ``<stem>.json`` holds ``scenario, model, vehicle, rows, error, events``, ``meta``
(with ``meta.run``, the resolved run description), ``versions`` (the packages that made the
numbers), ``units`` (column -> unit, for the CSV that has no field metadata) and ``table``
(``file``, ``rows``, ``columns``, ``digest``, ``digest_method``), and for a run with sensors
``sensors`` (its tables beside it: `agro_mj.run.sensor_files`), and for a run that made ruts
``ground`` (its ground at each pass end beside it, ``<stem>.ground.npz``:
`agro_mj.run.ground_files`), so a replay draws them. The course's path (a few thousand points)
is not stored: `load_result` rebuilds it from the run description.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from agro_mj.outputs import atomic_write
from agro_mj.run import provenance
from agro_mj.run.ground_files import ground_entry, load_ground, save_ground
from agro_mj.run.provenance import jsonable as _jsonable, package_versions
from agro_mj.run.result import Event, Result
from agro_mj.run.saved_checks import SavedRunError, check_columns, check_document, read_frame, read_sidecar
from agro_mj.run.sensor_files import load_sensors, save_sensors
from agro_mj.run.tables import DIGEST_METHOD, check_suffix, parquet_metadata, parquet_units, save_table, table_digest
from agro_mj.run.units import describe_column
from agro_mj.terrain.input_files import input_file

UNDESCRIBED = ("", "a column agro-mj does not describe")


def state_names(result: Result) -> tuple[list[tuple], list[tuple]]:
    """(qpos, qvel) column entries ``(name, unit, description)`` of ``result``: its
    ``meta["state_columns"]``, or ``qpos_<i>`` / ``qvel_<i>`` when it has none."""
    named = result.meta.get("state_columns")
    nq = result.qpos.shape[1] if result.qpos is not None and result.qpos.ndim == 2 else 0
    nv = result.qvel.shape[1] if result.qvel is not None and result.qvel.ndim == 2 else 0
    if named and len(named[0]) == nq and len(named[1]) == nv:
        return [tuple(c) for c in named[0]], [tuple(c) for c in named[1]]
    return ([(f"qpos_{i}", "", f"MJCF qpos[{i}]") for i in range(nq)],
            [(f"qvel_{i}", "", f"MJCF qvel[{i}]") for i in range(nv)])


def result_frame(result: Result) -> tuple[pd.DataFrame, dict[str, tuple[str, str]]]:
    """The table as saved (result columns, then qpos and qvel) and column -> (unit, description)."""
    qpos_cols, qvel_cols = state_names(result)
    columns = {c: describe_column(c) or UNDESCRIBED for c in result.table.columns.tolist()}
    parts = [result.table.reset_index(drop=True)]
    for cols, values in ((qpos_cols, result.qpos), (qvel_cols, result.qvel)):
        if cols:
            parts.append(pd.DataFrame(np.asarray(values, dtype=float), columns=[c[0] for c in cols]))
            columns.update({name: (unit, text) for name, unit, text in cols})
    return pd.concat(parts, axis=1), columns


def write_result_table(result: Result, path: str | Path, sensors: dict | None = None) -> tuple[pd.DataFrame, dict]:
    """Write ``result``'s table with its state columns to ``path`` atomically
    (`agro_mj.run.tables.save_table`: ``.parquet`` with units in the field metadata and the
    run in the file metadata, or ``.csv``; ``sensors``: the record of its sensor tables,
    `agro_mj.run.sensor_files.save_sensors`), its ruts beside it first
    (`agro_mj.run.ground_files.save_ground`); return the frame written and its column
    descriptions."""
    frame, columns = result_frame(result)
    ground = save_ground(result.ground_history, path)  # first: the table announces it
    record = run_record(result) if check_suffix(path).suffix == ".parquet" else None
    if record is not None and sensors is not None:
        record["sensors"] = sensors
    if record is not None and ground is not None:
        record["ground"] = ground
    description = record["meta"].pop("run", None) if record is not None else None
    save_table(frame, path, columns, kind="run", description=description, result=record)
    return frame, columns


def run_record(result: Result) -> dict:
    """``scenario, model, vehicle, rows, error, events, meta`` of ``result`` as saved (the
    course without its path, which `load_result` rebuilds)."""
    meta = dict(result.meta)
    if isinstance(meta.get("course"), dict):
        meta["course"] = {k: v for k, v in meta["course"].items() if k != "path"}
    doc = result.summary_dict()
    doc["meta"] = meta
    return doc


def sidecar(result: Result, path: Path, frame: pd.DataFrame, columns: dict) -> dict:
    """The ``.json`` sidecar of ``result`` saved at ``path`` (module docstring)."""
    doc = run_record(result)
    doc["versions"] = package_versions()
    doc["units"] = {c: u for c, (u, _) in columns.items()}
    doc["table"] = {"file": path.name, "rows": len(frame), "columns": list(frame.columns),
                    "digest": table_digest(frame), "digest_method": DIGEST_METHOD}
    ground = ground_entry(result.ground_history, path)
    if ground is not None:
        doc["ground"] = ground
    return doc


def save_result(result: Result, path: str | Path) -> Path:
    """Write ``result`` to ``path`` and ``<stem>.json`` beside it, each atomically
    (`agro_mj.outputs.atomic_write`: a reader never sees half a file)."""
    path = check_suffix(path)
    sensors = save_sensors(result, path)  # first: the run's files record them
    frame, columns = write_result_table(result, path, sensors)
    doc = sidecar(result, path, frame, columns)
    if sensors is not None:
        doc["sensors"] = sensors
    text = json.dumps(doc, indent=2, default=_jsonable)
    atomic_write(path.with_suffix(".json"), lambda p: p.write_text(text))
    return path


def load_result(path: str | Path, verify: bool = True, sensors: bool = True) -> Result:
    """The `Result` saved at ``path`` (module docstring): a Parquet file from its own metadata
    (a sidecar is not needed), a CSV (or a Parquet file written before files described
    themselves) with its ``.json`` sidecar. Without either the scenario is the file's stem and
    the model ``"unknown"``. ``verify``: refuse a table whose digest differs from the one
    recorded (the file was changed after it was written). Bad files raise a ``ValueError``
    naming the file: `agro_mj.terrain.input_files.InputFileError` for a path that is no
    regular file, `SavedRunError` (`agro_mj.run.saved_checks`) for a table that is not a run's
    (no rows, result columns missing, text in a column) or a description (the Parquet
    metadata, the sidecar) that is not the JSON object ``save`` writes, or a run whose recorded
    sensor tables or ruts are not beside it (``sensors=False``: read the run without its sensor
    tables; `agro_mj.run.sensor_files.load_sensors`, `agro_mj.run.ground_files.load_ground`)."""
    from agro_mj import constants as C

    path = input_file(check_suffix(path), "path")
    frame = read_frame(path)
    check_columns(frame, path)
    doc, recorded_in = _saved_document(path)
    digest = (doc.get("table") or {}).get("digest")
    if verify and digest is not None and table_digest(frame) != digest:
        raise SavedRunError(f"{path}: its values differ from the digest in {recorded_in} (the table was changed "
                            f"after it was written); Result.load(path, verify=False) reads it anyway")
    meta = dict(doc.get("meta") or {})
    run = meta.get("run") or doc.get("run")  # a sweep run's json keeps the description at "run"
    if run is not None:
        meta["run"] = run
    qpos_cols = [c for c in frame.columns if str(c).startswith("qpos_")]
    qvel_cols = [c for c in frame.columns if str(c).startswith("qvel_")]
    units = parquet_units(path) if path.suffix == ".parquet" else doc.get("units")
    meta["state_columns"] = _state_entries(meta.get("state_columns"), qpos_cols, qvel_cols,
                                           units if isinstance(units, dict) else {})
    if isinstance(meta.get("course"), dict) and "path" not in meta["course"] and run is not None:
        meta["course"] = _rebuilt_course(run) or meta["course"]
    table = frame.drop(columns=qpos_cols + qvel_cols)
    events = [Event(float(e["t"]), e["kind"], e["detail"]) for e in doc.get("events") or []]
    row = doc.get("row") or {}
    tables, sensor_truth = load_sensors(path, doc.get("sensors"), verify, described=bool(doc)) if sensors else ({}, {})
    return Result(
        scenario=doc.get("scenario") or (run or {}).get("scenario") or row.get("scenario") or path.stem,
        model=doc.get("model") or (run or {}).get("model") or "unknown",
        vehicle=doc.get("vehicle") or (run or {}).get("vehicle") or C.DEFAULT_VEHICLE,
        table=table, qpos=frame[qpos_cols].to_numpy(float), qvel=frame[qvel_cols].to_numpy(float),
        events=events, meta=meta, error=doc.get("error"), sensors=tables, sensor_truth=sensor_truth,
        ground_history=load_ground(path, doc.get("ground"), recorded_in),
    )


def _saved_document(path: Path) -> tuple[dict, str]:
    """What describes the run saved at ``path`` and where it was found: a Parquet file's own
    metadata (the sidecar layout, reassembled), else the ``.json`` sidecar, else nothing;
    either is checked as the sidecar is (`agro_mj.run.saved_checks.check_document`)."""
    if path.suffix == ".parquet":
        try:
            embedded = parquet_metadata(path)
        except ValueError as exc:  # a value that is not JSON
            raise SavedRunError(str(exc)) from None
        if provenance.RESULT in embedded or provenance.DESCRIPTION in embedded:
            doc = embedded.get(provenance.RESULT) or {}
            if not isinstance(doc, dict):
                raise SavedRunError(f"{path}: its Parquet key-value metadata {provenance.RESULT!r} is not a JSON "
                                    "object")
            doc = dict(doc)
            if isinstance(doc.get("meta"), dict) or doc.get("meta") is None:  # another type: refused below
                doc["meta"] = dict(doc.get("meta") or {})
                if embedded.get(provenance.DESCRIPTION):
                    doc["meta"]["run"] = embedded[provenance.DESCRIPTION]
            doc["versions"] = embedded.get(provenance.VERSIONS)
            doc["table"] = {"digest": embedded.get(provenance.DIGEST)}
            return check_document(doc, f"{path} (its Parquet metadata)"), "its Parquet metadata"
    side = path.with_suffix(".json")
    return read_sidecar(side), side.name


def describe_missing(path: str | Path, result: Result) -> str | None:
    """What a replay of the run loaded from ``path`` lacks, in words (None when nothing):
    the run description (in the Parquet metadata or the sidecar) and the MJCF pose columns."""
    path = Path(path)
    lacks = []
    if "run" not in result.meta or not result.meta["run"]:
        where = ("its Parquet key-value metadata has no 'agro_mj.description' and there is no "
                 if path.suffix == ".parquet" else "there is no ")
        lacks.append(f"the run description ({where}{path.with_suffix('.json').name} beside it with 'meta.run')")
    if result.qpos is None or result.qpos.ndim != 2 or result.qpos.shape[1] == 0:
        lacks.append("the MJCF pose (no qpos_* columns; Result.save writes them)")
    return " and ".join(lacks) or None


def _state_entries(saved, qpos_cols: list, qvel_cols: list, units: dict) -> tuple[tuple, tuple]:
    """The sidecar's state column entries when they name the file's columns, else entries
    from the column names and the sidecar's units."""
    try:
        if saved and [c[0] for c in saved[0]] == qpos_cols and [c[0] for c in saved[1]] == qvel_cols:
            return tuple(tuple(c) for c in saved[0]), tuple(tuple(c) for c in saved[1])
    except (TypeError, IndexError, KeyError):  # entries of another shape: rebuilt from the columns
        pass
    return (tuple((c, units.get(c, ""), "") for c in qpos_cols), tuple((c, units.get(c, ""), "") for c in qvel_cols))


def _rebuilt_course(run: dict) -> dict | None:
    """The scenario's course (with its path) rebuilt from a run description's JSON, or None."""
    from agro_mj import scenarios
    from agro_mj.vehicle import VehicleError, load

    try:
        file = Path(run.get("vehicle_file") or "")
        vehicle = load(str(file) if file.is_file() else run["vehicle"])
        return scenarios.setup_of(run["scenario"], vehicle, run.get("params")).course
    except (KeyError, ValueError, TypeError, VehicleError, OSError):
        return None
