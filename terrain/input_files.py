"""Input files, opened only when they are what they claim to be.

Every file agro-mj reads (heightfields, soil and vehicle TOML, ``.tir`` tyres, measurement
tables, saved runs) goes through `input_file` or `open_input` first:

- only a regular file (or a symbolic link to one) is read; a named pipe (FIFO), a device,
  a socket, a directory, a symbolic-link loop or a dangling link is refused before it is
  opened, so nothing blocks on a pipe or reads a device without end;
- `open_input` opens without blocking and checks the open descriptor itself, so a pipe
  swapped in after the check cannot block either;
- a text file larger than its limit is refused before it is read (`MAX_TEXT_BYTES`), and
  text that is not UTF-8 is refused naming the line (`read_text`);
- the shape, type and size of a ``.npy`` array come from its header (`npy_header`) and are
  checked against the file's length before any data is read (images: Pillow reads only
  the header on open, `agro_mj.terrain.loaders`).

Refusals are `InputFileError` (a ``ValueError``) in the one refusal format
(``name = 'path': problem; allowed: ...``, as `agro_mj.checks.InputError`), where ``name``
is the option or argument that gave the path.
"""

from __future__ import annotations

import errno
import hashlib
import os
import stat
import time
from pathlib import Path

MAX_TEXT_BYTES = 64 * 2**20
"""Largest text input (TOML, ``.tir``, JSON sidecar) read [bytes]; a bigger one is no such file."""
REGULAR = "a regular file"
_KINDS = ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a named pipe (FIFO)"),
          (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))
_ERRNO = {errno.ELOOP: "is a loop of symbolic links", errno.ENOTDIR: "is under a file that is not a folder",
          errno.EACCES: "is not readable (permission denied)", errno.ENAMETOOLONG: "has a name too long for the system"}


class InputFileError(ValueError):
    """An input file refused before it is read: ``name`` (the option or argument), ``value``
    (the path, as text), ``problem`` and ``allowed``."""

    def __init__(self, name: str, path, problem: str, allowed: str = REGULAR):
        self.name, self.value, self.problem, self.allowed = name, str(path), problem, allowed
        super().__init__(f"{name} = {str(path)!r}: {problem}" + (f"; allowed: {allowed}" if allowed else ""))


def _kind(mode: int) -> str:
    return next((text for test, text in _KINDS if test(mode)), "not a regular file")


def _as_path(path, name: str) -> Path:
    if not isinstance(path, (str, os.PathLike)) or not str(os.fspath(path)).strip():
        raise InputFileError(name, path, "is not a file path", "a path (str or os.PathLike) to " + REGULAR)
    if "\0" in str(os.fspath(path)):
        raise InputFileError(name, path, "holds a NUL character")
    return Path(path)


def input_file(path, name: str, max_bytes: int | None = None) -> Path:
    """``path`` as a `Path` when it names a regular file (through symbolic links) of at most
    ``max_bytes`` bytes; `InputFileError` naming ``name`` and the path otherwise. Nothing is
    opened."""
    path = _as_path(path, name)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        problem = "is a symbolic link to a missing file" if os.path.islink(path) else "not found"
        raise InputFileError(name, path, problem) from None
    except OSError as exc:
        raise InputFileError(name, path, _ERRNO.get(exc.errno, f"cannot be read ({exc.strerror or exc})")) from None
    _check_stat(st, path, name, max_bytes)
    return path


def _check_stat(st: os.stat_result, path: Path, name: str, max_bytes: int | None) -> None:
    if not stat.S_ISREG(st.st_mode):
        raise InputFileError(name, path, f"is {_kind(st.st_mode)}, not a regular file")
    if max_bytes is not None and st.st_size > max_bytes:
        raise InputFileError(name, path, f"has {st.st_size:,} bytes, more than the {max_bytes:,} such a file may have",
                             f"{REGULAR} of at most {max_bytes:,} bytes")


def open_input(path, name: str, max_bytes: int | None = None):
    """``path`` opened for binary reading once `input_file` accepts it; the open descriptor is
    checked again (opened non-blocking: a pipe put in its place meanwhile is refused, not
    waited on). The caller closes it (``with open_input(...) as f``)."""
    path = input_file(path, name, max_bytes)
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(path, flags)
    except OSError as exc:
        raise InputFileError(name, path, _ERRNO.get(exc.errno, f"cannot be opened ({exc.strerror or exc})")) from None
    try:
        _check_stat(os.fstat(fd), path, name, max_bytes)
        os.set_blocking(fd, True)
    except BaseException:
        os.close(fd)
        raise
    return os.fdopen(fd, "rb")


def read_bytes(path, name: str, max_bytes: int | None = MAX_TEXT_BYTES) -> bytes:
    """The bytes of the regular file ``path`` (`open_input`)."""
    with open_input(path, name, max_bytes) as f:
        return f.read()


SETTLED_NS = 2 * 10**9
"""A file whose last change [ns] is younger than this is read again each time (`content_digest`):
two edits within the file system clock's resolution can leave the same size and times."""
_DIGESTS: dict[str, tuple[tuple, str]] = {}
_now_ns = time.time_ns


def content_digest(path, name: str, max_bytes: int | None = MAX_TEXT_BYTES) -> str:
    """SHA-1 (hex) of the bytes of the regular file ``path`` (`read_bytes`' checks), read again
    only when its status changed since the last read (device, inode, size, modification and
    change times in ns) or its last change is under `SETTLED_NS` old, so an edited file is
    always read afresh and an unchanged one is not read at every look."""
    try:
        st = os.stat(path)
    except (OSError, TypeError, ValueError):  # refused as `input_file` refuses it, naming ``name``
        st = os.stat(input_file(path, name, max_bytes))
    _check_stat(st, path, name, max_bytes)
    version = (st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns, st.st_ctime_ns)
    text = os.fspath(path)
    known = _DIGESTS.get(text)
    if known is not None and known[0] == version:
        return known[1]
    digest = hashlib.sha1(read_bytes(path, name, max_bytes)).hexdigest()
    if _now_ns() - max(st.st_mtime_ns, st.st_ctime_ns) > SETTLED_NS:
        if len(_DIGESTS) >= 1024:  # a long-lived process keeps only recent files
            _DIGESTS.clear()
        _DIGESTS[text] = (version, digest)
    return digest


def read_text(path, name: str, max_bytes: int | None = MAX_TEXT_BYTES, bom: bool = False) -> str:
    """The UTF-8 text of the regular file ``path`` (``bom``: a leading byte-order mark is
    skipped); text in another encoding is refused naming the line and the byte."""
    data = read_bytes(path, name, max_bytes)
    try:
        return data.decode("utf-8-sig" if bom else "utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        column = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        raise InputFileError(name, path, f"is not UTF-8 text: byte 0x{data[exc.start]:02x} at line {line}, column "
                                         f"{column} (save the file as UTF-8)", "a UTF-8 text file") from None


def npy_header(path, name: str) -> tuple[tuple[int, ...], object, int]:
    """(shape, dtype, data offset [bytes]) of the ``.npy`` file ``path``, read from its
    header alone; a file shorter than its header says (truncated) is refused."""
    import numpy as np

    fmt = np.lib.format
    with open_input(path, name) as f:
        try:
            version = fmt.read_magic(f)
            reader = fmt.read_array_header_1_0 if version == (1, 0) else fmt.read_array_header_2_0
            shape, _, dtype = reader(f)
        except (ValueError, OSError, SyntaxError) as exc:
            raise InputFileError(name, path, f"is not a .npy array file ({exc})", "a .npy file (numpy.save)") from None
        offset = f.tell()
        size = os.fstat(f.fileno()).st_size
    count = 1
    for n in shape:
        count *= int(n)
    if not dtype.hasobject and offset + count * dtype.itemsize > size:
        raise InputFileError(name, path, f"is truncated: its header says {shape} {dtype} ({count * dtype.itemsize:,} "
                                         f"bytes of data) but it holds {max(size - offset, 0):,}",
                             "a complete .npy file")
    return tuple(int(n) for n in shape), dtype, offset
