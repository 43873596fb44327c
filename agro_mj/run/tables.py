"""Tables as files people and programs can open: Parquet with the unit (and meaning) of each
column in its field metadata and what made the numbers in its file metadata, CSV that reads
back with the same dtypes, and a digest of the values that both formats keep.

- `write_parquet(df, path, columns, kind=..., description=...)`: field metadata ``unit``
  (UDUNITS string, ``"1"`` dimensionless, ``""`` none) and ``description`` per column, from
  ``columns`` (name -> (unit, description)); file key-value metadata ``agro_mj.kind``,
  ``agro_mj.description``, ``agro_mj.versions``, ``agro_mj.digest`` (`agro_mj.run.provenance`);
- `write_csv(df, path)`: floats as the shortest text that reads back to the same float64,
  always with a decimal point or an exponent, so ``pd.read_csv`` keeps float columns float;
- `save_table(df, path, columns, kind=..., description=...)`: a table file as a command
  writes it: one of the two, chosen by the suffix, through `agro_mj.outputs.atomic_write`
  (a reader never sees half a file; a full disk raises ``OutputWriteError`` naming it);
- `read_table(path)`, `parquet_units(path)`, `parquet_metadata(path)`;
- `table_digest(df)`: sha256 over the column names and the values (`DIGEST_METHOD`).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from agro_mj.run import provenance

DIGEST_METHOD = ("sha256 over the column names joined by ',' (utf-8), then each column's values "
                 "as little-endian float64, column after column (a text column: the JSON list of "
                 "its values as text, null where missing, utf-8)")
SUFFIXES = (".csv", ".parquet")


def check_suffix(path: str | Path) -> Path:
    """``path`` if it ends in .csv or .parquet; ValueError naming it otherwise."""
    path = Path(path)
    if path.suffix not in SUFFIXES:
        raise ValueError(f"{path}: a table must end in .csv or .parquet")
    return path


def table_digest(df: pd.DataFrame) -> str:
    """sha256 hex digest of ``df``'s column names and values (`DIGEST_METHOD`); a table read
    back from its Parquet or CSV file has the same digest."""
    h = hashlib.sha256(",".join(map(str, df.columns.tolist())).encode())
    if all(isinstance(t, np.dtype) and (np.issubdtype(t, np.number) or np.issubdtype(t, np.bool_)) for t in df.dtypes):
        h.update(df.to_numpy(dtype="<f8").tobytes(order="F"))  # a run's table: the columns' float64, in one pass
        return h.hexdigest()
    for c in df.columns:
        h.update(_column_bytes(df[c]))
    return h.hexdigest()


def _column_bytes(column: pd.Series) -> bytes:
    """A column's values as `DIGEST_METHOD` hashes them: numbers (and flags) as float64, text as JSON."""
    if column.dtype != object and (pd.api.types.is_numeric_dtype(column) or pd.api.types.is_bool_dtype(column)):
        return np.ascontiguousarray(np.asarray(column, dtype="<f8")).tobytes()
    numbers = pd.to_numeric(column, errors="coerce")
    if (numbers.notna() == column.notna()).all():  # numbers (or flags) stored as objects
        return np.ascontiguousarray(np.asarray(numbers, dtype="<f8")).tobytes()
    return json.dumps([None if pd.isna(v) else str(v) for v in column]).encode()


def write_parquet(df: pd.DataFrame, path: str | Path, columns: Mapping[str, tuple[str, str]], *, kind: str,
                  description, result: Mapping | None = None) -> Path:
    """Write ``df`` to ``path`` (Parquet) with each field's ``unit`` and ``description`` from
    ``columns`` (a column missing from it is refused: every column has a unit) and the file
    metadata of `agro_mj.run.provenance`: ``kind``, ``description`` (what made the numbers),
    the package versions, the values' digest and, for a run, ``result``. Float columns are
    stored plainly, the others dictionary-encoded: a time series' floats seldom repeat, and
    trying a dictionary on each costs about half the write (and makes the file larger)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = arrow_table(df, columns, kind=kind, description=description, result=result)
    pq.write_table(table, path, use_dictionary=[f.name for f in table.schema if not pa.types.is_floating(f.type)])
    return Path(path)


def save_table(df: pd.DataFrame, path: str | Path, columns: Mapping[str, tuple[str, str]], *, kind: str,
               description, result: Mapping | None = None) -> Path:
    """Write ``df`` to ``path`` (``.parquet``: `write_parquet`, self-describing; ``.csv``:
    `write_csv`) atomically (`agro_mj.outputs.atomic_write`, its folder made if needed)."""
    from agro_mj.outputs import atomic_write

    path = check_suffix(path)
    if path.suffix == ".parquet":
        return atomic_write(path, lambda p: write_parquet(df, p, columns, kind=kind, description=description,
                                                          result=result))
    return atomic_write(path, lambda p: write_csv(df, p))


def arrow_table(df: pd.DataFrame, columns: Mapping[str, tuple[str, str]], *, kind: str, description,
                result: Mapping | None = None):
    """The Arrow table `write_parquet` writes (field and file metadata included)."""
    import pyarrow as pa

    names = df.columns.tolist()  # (pandas' str columns iterate slowly: tolist)
    missing = [c for c in names if c not in columns]
    if missing:
        raise ValueError(f"write_parquet: no unit for column(s) {', '.join(map(str, missing))}")
    meta = {c: {"unit": columns[c][0], "description": columns[c][1]} for c in names}
    if isinstance(df.index, pd.RangeIndex) and df.index.start == 0 and df.index.step == 1 and df.columns.is_unique \
            and all(isinstance(t, np.dtype) and np.issubdtype(t, np.number) for t in df.dtypes):
        table = _numeric_table(df, meta)  # a run's series: the same file, some 5x faster than from_pandas
    else:
        table = pa.Table.from_pandas(df, preserve_index=False)
        table = table.cast(pa.schema([f.with_metadata(meta[f.name]) for f in table.schema],
                                     metadata=table.schema.metadata))
    file_meta = dict(table.schema.metadata or {})
    file_meta.update(provenance.encode(kind, description, table_digest(df), DIGEST_METHOD, result))
    return table.replace_schema_metadata(file_meta)


def _numeric_table(df: pd.DataFrame, meta: dict):
    """The Arrow table of an all-numeric ``df`` (unique column names, a default index) with
    field metadata ``meta``, taken one dtype block at a time: pandas' per-column access and
    its schema metadata dominate ``Table.from_pandas`` for a hundred columns. Without that
    metadata `pandas.read_parquet` still restores the same frame (numeric columns, a
    RangeIndex)."""
    import pyarrow as pa

    arrays = {}
    for dtype in dict.fromkeys(df.dtypes):
        mask = (df.dtypes == dtype).to_numpy()
        block = df.loc[:, mask].to_numpy()
        for j, name in enumerate(df.columns[mask].tolist()):
            arrays[name] = pa.array(np.ascontiguousarray(block[:, j]))
    names = df.columns.tolist()
    schema = pa.schema([pa.field(n, arrays[n].type, metadata=meta[n]) for n in names])
    return pa.Table.from_arrays([arrays[n] for n in names], schema=schema)


def float_text(x: float) -> str:
    """The shortest text that reads back to the same float64 (CSV cells)."""
    return repr(float(x))


def write_csv(df: pd.DataFrame, path: str | Path) -> Path:
    """Write ``df`` as CSV; floats round-trip exactly and stay floats on read-back."""
    df.to_csv(path, index=False, float_format=float_text)
    return Path(path)


def read_table(path: str | Path) -> pd.DataFrame:
    """Read a table written by `write_parquet` or `write_csv` (chosen by suffix)."""
    path = check_suffix(path)
    return pd.read_parquet(path) if path.suffix == ".parquet" else pd.read_csv(path)


def parquet_metadata(path: str | Path) -> dict[str, object]:
    """The ``agro_mj.*`` file metadata of a Parquet file (`agro_mj.run.provenance`), parsed;
    empty for a file agro-mj did not write. Reads the footer only."""
    import pyarrow.parquet as pq

    return provenance.decode(pq.read_schema(path).metadata, str(path))


def parquet_units(path: str | Path) -> dict[str, str]:
    """Column -> unit, from a Parquet file's field metadata (columns without one are left out)."""
    import pyarrow.parquet as pq

    out = {}
    for f in pq.read_schema(path):
        meta = f.metadata or {}
        if b"unit" in meta:
            out[f.name] = meta[b"unit"].decode()
    return out
