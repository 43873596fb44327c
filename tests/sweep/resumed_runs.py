"""What the sweep tests share: a sweep's finished runs by the times their files were written,
and the check that a resumed sweep ran and skipped what it had to, rewriting only those runs."""

from __future__ import annotations

from pathlib import Path


def mtimes(runs_dir: Path) -> dict:
    """{file name: modification time [ns]} of the finished runs' ``.json`` files."""
    return {p.name: p.stat().st_mtime_ns for p in runs_dir.glob("*.json")}


def assert_resumed(df, runs_dir: Path, before: dict, ran: int, skipped: int, rerun: set = frozenset()) -> None:
    """A resumed sweep ``df`` ran ``ran`` runs and skipped ``skipped``; of the runs finished
    ``before``, those in ``rerun`` (their ``.json`` names) were written again, the others not."""
    assert df.attrs["ran"] == ran and df.attrs["skipped"] == skipped
    after = mtimes(runs_dir)
    assert {k: after[k] for k in before if k not in rerun} == {k: v for k, v in before.items() if k not in rerun}
    assert all(after[k] != before.get(k) for k in rerun)
