"""File input and output shared by every stage.

Input: ``read_input`` reads a user's file with one set of clear errors (missing, a folder, a pipe or
device — opening one would block —, too large, unreadable). Output is atomic: a file is replaced
whole or not at all. Writes go to a temporary file in the destination's folder, are flushed to
disk, then renamed over the destination; an interrupted write leaves the previous file intact.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from .errors import InputError


def input_error(path: str | os.PathLike[str], exc: OSError, what: str = "file",
                error: type[InputError] = InputError) -> InputError:
    """The message for a file that cannot be opened."""
    if isinstance(exc, FileNotFoundError):
        return error(f"{path}: no such {what}")
    if isinstance(exc, IsADirectoryError):
        return error(f"{path}: is a folder, not a {what}")
    if isinstance(exc, PermissionError):
        return error(f"{path}: permission denied")
    return error(f"{path}: cannot read: {exc.strerror or exc}")


def check_regular(path: str | os.PathLike[str], error: type[InputError] = InputError) -> None:
    """Refuse pipes and devices before opening them (reading one may block or never end)."""
    if os.path.exists(path) and not os.path.isdir(path) and not os.path.isfile(path):
        raise error(f"{path}: not a regular file (a pipe or device?)")


def read_input(path: str | os.PathLike[str], what: str, limit: int, error: type[InputError] = InputError) -> bytes:
    """The bytes of a user's input file, or ``error`` with a message that says what is wrong."""
    check_regular(path, error)
    try:
        if os.stat(path).st_size > limit:
            raise error(f"{path}: {what} is larger than {limit // 2**20} MiB")
        with open(path, "rb") as fh:
            return fh.read(limit + 1)
    except OSError as exc:
        raise input_error(path, exc, what, error) from None


def write_bytes_atomic(path: str | os.PathLike[str], data: bytes) -> None:
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise InputError(f"{target}: folder {folder} does not exist")
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=folder)
    try:
        # mkstemp makes the file private (0600); give it the mode a plain open() would have,
        # or keep the mode of the file it replaces.
        try:
            mode = os.stat(target).st_mode & 0o7777
        except OSError:
            umask = os.umask(0)
            os.umask(umask)
            mode = 0o666 & ~umask
        os.chmod(tmp, mode)
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def write_text_atomic(path: str | os.PathLike[str], text: str) -> None:
    write_bytes_atomic(path, text.encode("utf-8"))
