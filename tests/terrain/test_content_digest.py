"""`agro_mj.terrain.input_files.content_digest`: a file's digest, re-read only when its status
changed or it changed lately; the caches keyed by it (`MagicFormula.shared`, the vehicle
loader's `folder_version`) still see every edit.

References: hashlib's SHA-1 of the file's bytes, and the tyre file's own value as written."""

import hashlib
import os
import shutil
import time

import pytest

from agro_mj.terrain import input_files
from agro_mj.terrain.input_files import InputFileError, content_digest
from agro_mj.tyre import MagicFormula
from agro_mj.vehicle import load
from agro_mj.vehicle.loader import folder_version

def later(monkeypatch):
    """The clock 10 s on: every file here changed long ago."""
    monkeypatch.setattr(input_files, "_now_ns", lambda: time.time_ns() + 10 * 10**9)


def reads(monkeypatch):
    count = []
    real = input_files.read_bytes
    monkeypatch.setattr(input_files, "read_bytes", lambda *a, **k: count.append(1) or real(*a, **k))
    return count


def test_an_unchanged_file_is_hashed_once_and_an_edit_of_the_same_size_is_seen(tmp_path, monkeypatch):
    path = tmp_path / "a.txt"
    path.write_bytes(b"alpha")
    later(monkeypatch)
    count = reads(monkeypatch)
    assert content_digest(path, "x") == hashlib.sha1(b"alpha").hexdigest()
    assert content_digest(path, "x") == hashlib.sha1(b"alpha").hexdigest()
    assert len(count) == 1
    stat = os.stat(path)
    time.sleep(0.05)  # past the file system clock's tick
    path.write_bytes(b"omega")  # the same size, its times put back: the change time still moves
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    assert content_digest(path, "x") == hashlib.sha1(b"omega").hexdigest()
    assert len(count) == 2


def test_a_file_changed_lately_is_read_at_every_look(tmp_path, monkeypatch):
    """Two edits within a clock tick can leave the same size and times: a file changed under
    SETTLED_NS ago is never taken from the cache, so such an edit is seen too."""
    path = tmp_path / "a.txt"
    path.write_bytes(b"alpha")
    count = reads(monkeypatch)
    assert content_digest(path, "x") == hashlib.sha1(b"alpha").hexdigest()
    path.write_bytes(b"omega")  # at once: maybe the same tick
    assert content_digest(path, "x") == hashlib.sha1(b"omega").hexdigest()
    assert len(count) == 2


def test_a_file_that_is_no_regular_file_is_refused_naming_the_option(tmp_path):
    with pytest.raises(InputFileError, match=r"tyre = .*: is a directory"):
        content_digest(tmp_path, "tyre")


def test_an_edited_tyre_file_gives_another_shared_tyre_and_an_unchanged_one_the_same(tmp_path):
    path = tmp_path / "tyre.tir"
    shutil.copy(load().tyre_path, path)
    first = MagicFormula.shared(path)
    assert MagicFormula.shared(path) is first
    text = path.read_text()
    radius = first.unloaded_radius
    line = next(ln for ln in text.splitlines() if ln.strip().upper().startswith("UNLOADED_RADIUS"))
    path.write_text(text.replace(line, f"UNLOADED_RADIUS = {radius + 0.01!r}"))
    edited = MagicFormula.shared(path)
    assert edited is not first and edited.unloaded_radius == pytest.approx(radius + 0.01, abs=1e-12)


def test_an_edited_vehicle_file_changes_the_folder_version(tmp_path):
    folder = tmp_path / "robot"
    shutil.copytree(load().toml_path.parent, folder)
    before = folder_version(folder, (".toml", ".xml", ".tir"))
    assert folder_version(folder, (".toml", ".xml", ".tir")) == before
    toml = folder / "vehicle.toml"
    toml.write_text(toml.read_text() + "\n# edited\n")
    assert folder_version(folder, (".toml", ".xml", ".tir")) != before
