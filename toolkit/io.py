"""File input and output shared by every stage.

Input — one reader for every input file (sets, clip sources, tables, levels, configs, BVH,
``--check`` targets): ``read_input`` opens the file without blocking (a pipe opened for reading
would wait for a writer), refuses anything but a regular file from the open descriptor itself
(no check-then-open race), checks the size before reading a byte and reads at most the limit.
``read_bounded`` is the same without the size error, for callers whose size limit is a finding.

Output — ``write_bytes_atomic`` replaces regular files only, whole or not at all: the data goes to
a temporary file in the destination's folder, is flushed to disk, then renamed over it. What is
not a regular file is never replaced: a symbolic link is followed (the file it names is written,
the link stays); a character device or a pipe (``/dev/null``, ``/dev/stdout``, a terminal, a FIFO
with a reader) is written through; a folder, a block device or a socket is refused. An output that
is one of the command's inputs is refused. A full disk, a read-only folder or a pipe without a
reader is an ``InputError`` (exit 2) with the system's reason. SIGTERM and SIGHUP during a write
remove the temporary file before the process ends (SIGINT does already, as KeyboardInterrupt).
"""

from __future__ import annotations

import errno
import os
import signal
import stat
import tempfile
import threading
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from .errors import InputError, LocomoError


class Terminated(LocomoError):
    """The process got SIGTERM or SIGHUP while writing; the temporary file was removed."""

    def __init__(self, signum: int) -> None:
        super().__init__(f"stopped by {signal.Signals(signum).name}; nothing was written")
        self.exit_code = 128 + signum


def size_text(limit: int) -> str:
    """A byte count as people write it: 64 MiB, 512 KiB, 100 bytes."""
    for unit, scale in (("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if limit >= scale:
            value = limit / scale
            return f"{value:.0f} {unit}" if value == int(value) else f"{value:.1f} {unit}"
    return f"{limit} bytes"


def _reason(exc: BaseException) -> str:
    if isinstance(exc, OSError):
        return exc.strerror or str(exc)
    return str(exc)


def input_error(path: str | os.PathLike[str], exc: OSError, what: str = "file",
                error: type[LocomoError] = InputError) -> LocomoError:
    """The message for a file that cannot be opened."""
    if isinstance(exc, FileNotFoundError):
        return error(f"{path}: no such {what}")
    if isinstance(exc, IsADirectoryError):
        return error(f"{path}: is a folder, not a {what}")
    if isinstance(exc, PermissionError):
        return error(f"{path}: permission denied")
    if exc.errno == errno.ELOOP:
        return error(f"{path}: a loop of symbolic links")
    if exc.errno == errno.ENAMETOOLONG:
        return error(f"{path[:80] if isinstance(path, str) else path}...: file name too long")
    return error(f"{path}: cannot read: {_reason(exc)}")


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a pipe"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def check_regular(path: str | os.PathLike[str], error: type[LocomoError] = InputError) -> None:
    """Refuse pipes, devices and sockets before anything opens them (reading one may never end)."""
    try:
        mode = os.stat(path).st_mode
    except (OSError, ValueError):
        return  # the reader reports what is wrong with the name
    if not stat.S_ISREG(mode) and not stat.S_ISDIR(mode):
        raise error(f"{path}: not a regular file ({_kind(mode)})")


def _open_regular(path: str | os.PathLike[str], what: str, error: type[LocomoError]) -> tuple[int, int]:
    """An open descriptor of a regular file and its size, or ``error``."""
    if str(path) == "":
        raise error(f"an empty name is not a {what}")
    try:
        # O_NONBLOCK: opening a FIFO for reading must not wait for a writer; it has no effect on
        # reading a regular file, the only kind read after the fstat below.
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_NOCTTY", 0))
    except ValueError:
        raise error(f"{path!r}: the file name has a NUL byte") from None
    except OSError as exc:
        raise input_error(path, exc, what, error) from None
    try:
        info = os.fstat(fd)
    except OSError as exc:  # pragma: no cover - fstat of an open descriptor
        os.close(fd)
        raise input_error(path, exc, what, error) from None
    if not stat.S_ISREG(info.st_mode):
        os.close(fd)
        if stat.S_ISDIR(info.st_mode):
            raise error(f"{path}: is a folder, not a {what}")
        raise error(f"{path}: not a regular file ({_kind(info.st_mode)})")
    return fd, info.st_size


def read_bounded(path: str | os.PathLike[str], limit: int, what: str = "file",
                 error: type[LocomoError] = InputError) -> bytes:
    """At most ``limit + 1`` bytes of a regular file (more than ``limit`` tells the caller it is too large)."""
    fd, _size = _open_regular(path, what, error)
    return _read_fd(fd, path, limit + 1, what, error)


def read_input(path: str | os.PathLike[str], what: str, limit: int, error: type[LocomoError] = InputError) -> bytes:
    """The bytes of a user's input file, or ``error`` with a message that says what is wrong."""
    fd, size = _open_regular(path, what, error)
    if size > limit:
        os.close(fd)
        raise error(f"{path}: {what} is larger than {size_text(limit)}")
    data = _read_fd(fd, path, limit + 1, what, error)
    if len(data) > limit:  # it grew while it was read
        raise error(f"{path}: {what} is larger than {size_text(limit)}")
    return data


def _read_fd(fd: int, path: str | os.PathLike[str], most: int, what: str, error: type[LocomoError]) -> bytes:
    try:
        os.set_blocking(fd, True)
        with os.fdopen(fd, "rb") as fh:
            return fh.read(most)
    except OSError as exc:
        raise input_error(path, exc, what, error) from None


# -- output --------------------------------------------------------------------------------------

def same_file(a: str | os.PathLike[str], b: str | os.PathLike[str]) -> bool:
    try:
        return os.path.samefile(a, b)
    except (OSError, ValueError):
        return False


def check_not_input(output: str | os.PathLike[str], inputs: Iterable[str | os.PathLike[str]]) -> None:
    """Refuse an output that is one of the inputs (the same file under any name or link)."""
    for source in inputs:
        if same_file(output, source):
            raise InputError(f"{output}: is also an input of this command ({source}); refusing to overwrite "
                             "it, give another output name")


def _write_error(path: str | os.PathLike[str], exc: BaseException) -> InputError:
    return InputError(f"{path}: cannot write: {_reason(exc)}")


_WRITING = threading.local()


@contextmanager
def _signals_raise() -> Iterator[None]:
    """While a temporary file exists, SIGTERM and SIGHUP raise ``Terminated`` (so it is removed)."""
    if threading.current_thread() is not threading.main_thread() or getattr(_WRITING, "on", False):
        yield
        return

    def handler(signum: int, _frame: Any) -> None:
        raise Terminated(signum)

    previous = {}
    for sig in (signal.SIGTERM, getattr(signal, "SIGHUP", None)):
        if sig is not None:
            previous[sig] = signal.signal(sig, handler)
    _WRITING.on = True
    try:
        yield
    finally:
        _WRITING.on = False
        for sig, old in previous.items():
            signal.signal(sig, old)


def _write_through(path: str | os.PathLike[str], data: bytes, append: bool) -> None:
    """Write to a character device, a pipe or a file behind /proc's links without replacing it."""
    flags = os.O_WRONLY | os.O_NONBLOCK | getattr(os, "O_NOCTTY", 0) | (os.O_APPEND if append else 0)
    try:
        fd = os.open(path, flags)
    except OSError as exc:
        if exc.errno == errno.ENXIO:
            raise InputError(f"{path}: a pipe that nobody reads; start its reader first") from None
        raise _write_error(path, exc) from None
    try:
        os.set_blocking(fd, True)
        view = memoryview(data)
        while view:
            done = os.write(fd, view)
            view = view[done:]
    except OSError as exc:
        raise _write_error(path, exc) from None
    finally:
        os.close(fd)


def write_bytes_atomic(path: str | os.PathLike[str], data: bytes,
                       inputs: Iterable[str | os.PathLike[str]] = ()) -> None:
    """Write ``data`` to ``path`` (see the module's docstring for what is replaced and what is not)."""
    if str(path) == "":
        raise InputError("an empty output name; give a file name")
    if "\x00" in str(path):
        raise InputError(f"{str(path)!r}: the output name has a NUL byte")
    check_not_input(path, inputs)
    target = Path(path)
    try:
        link = os.lstat(target)
    except FileNotFoundError:
        link = None
    except OSError as exc:
        raise _write_error(target, exc) from None
    if link is not None and stat.S_ISLNK(link.st_mode):
        try:
            info = os.stat(target)
        except FileNotFoundError:
            info = None  # a dangling link: create the file it names
        except OSError as exc:
            raise _write_error(target, exc) from None
        real = Path(os.path.realpath(target))
        if info is None or (stat.S_ISREG(info.st_mode) and not str(real).startswith("/proc/")):
            target = real  # the link stays; the file it names is replaced
        elif stat.S_ISREG(info.st_mode):  # /dev/stdout to a file: add to what the shell opened
            _write_through(path, data, append=True)
            return
        else:
            link = info
    if link is not None and not stat.S_ISLNK(link.st_mode) and not stat.S_ISREG(link.st_mode):
        mode = link.st_mode
        if stat.S_ISCHR(mode) or stat.S_ISFIFO(mode):
            _write_through(path, data, append=False)
            return
        if stat.S_ISDIR(mode):
            raise InputError(f"{path}: is a folder; give a file name for the output")
        raise InputError(f"{path}: {_kind(mode)}; refusing to write to it")
    _replace_regular(target, data)


def check_target(path: str | os.PathLike[str]) -> None:
    """Refuse, before any work is done, an output ``write_bytes_atomic`` would refuse once it is done:
    its folder missing, or a folder given for the file (``InputError``, exit 2, with the reason)."""
    target = Path(path)
    if target.is_dir():
        raise InputError(f"{path}: is a folder; give a file name for the output")
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise InputError(f"{target}: folder {folder} does not exist")


def _replace_regular(target: Path, data: bytes) -> None:
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise InputError(f"{target}: folder {folder} does not exist")
    with _signals_raise():
        try:
            fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=folder)
        except OSError as exc:
            raise _write_error(target, exc) from None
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
        except BaseException as exc:
            try:
                os.unlink(tmp)
            except OSError:
                pass
            if isinstance(exc, OSError):
                raise _write_error(target, exc) from None
            raise


def write_text_atomic(path: str | os.PathLike[str], text: str,
                      inputs: Iterable[str | os.PathLike[str]] = ()) -> None:
    write_bytes_atomic(path, text.encode("utf-8"), inputs)


# -- standard output -----------------------------------------------------------------------------

class _Closed:
    """Standard output as the process found it when descriptor 1 was closed."""

    encoding = "utf-8"
    errors = "strict"
    closed = True

    def write(self, _text: str) -> int:
        raise OSError(errno.EBADF, "standard output is closed")

    def flush(self) -> None:
        pass

    def isatty(self) -> bool:
        return False


def _null_on(fd: int) -> None:
    """Point descriptor ``fd`` at /dev/null."""
    try:
        null = os.open(os.devnull, os.O_WRONLY)
        if null != fd:
            os.dup2(null, fd)
            os.close(null)
    except OSError:  # pragma: no cover
        pass


def guard_stdout() -> None:
    """Install ``GuardedStdout`` as ``sys.stdout`` and ``GuardedStderr`` as ``sys.stderr``. When
    descriptor 1 or 2 is closed, /dev/null holds its place (no file the process opens gets it: an
    output file opened as descriptor 2 would receive the messages); the first write to a closed
    standard output is an error, writes to a closed standard error are dropped."""
    import sys

    closed = {}
    for fd in (1, 2):
        try:
            os.fstat(fd)
            closed[fd] = False
        except OSError:
            closed[fd] = True
            _null_on(fd)
    if not isinstance(sys.stdout, GuardedStdout):
        sys.stdout = GuardedStdout(None if closed[1] or sys.stdout is None else sys.stdout)  # type: ignore[assignment]
    if not isinstance(sys.stderr, GuardedStderr):
        sys.stderr = GuardedStderr(None if closed[2] or sys.stderr is None else sys.stderr)  # type: ignore[assignment]


class GuardedStdout:
    """``sys.stdout`` that turns a failed write into ``OutputError`` (exit 2) once, then goes quiet.

    A reader that went away (EPIPE: ``locomo rules | head -1``) is the same error: the output is
    lost, so the command did not do its job. After the first failure descriptor 1 is pointed at
    /dev/null, so that what is still buffered does not fail again when Python flushes it at exit.
    """

    def __init__(self, stream: Any) -> None:
        self._stream = stream if stream is not None else _Closed()
        self._failed = False

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)

    def _fail(self, exc: OSError) -> None:
        if self._failed:
            return
        self._failed = True
        _null_on(1)
        from .errors import OutputError

        reason = "the reader closed the pipe" if isinstance(exc, BrokenPipeError) else _reason(exc)
        raise OutputError(f"cannot write to standard output: {reason}") from None

    def write(self, text: str) -> int:
        if not isinstance(text, str):  # how click tells a text stream from a binary one
            raise TypeError(f"write() argument must be str, not {type(text).__name__}")
        if self._failed or not text:  # an empty write fails on /dev/full
            return len(text)
        try:
            return int(self._stream.write(text))
        except OSError as exc:
            self._fail(exc)
            return 0

    def flush(self) -> None:
        if self._failed:
            return
        try:
            self._stream.flush()
        except OSError as exc:
            self._fail(exc)


class GuardedStderr(GuardedStdout):
    """``sys.stderr`` that stops writing when standard error fails (closed, full, a reader gone):
    messages are not the command's output, so losing them does not change the exit code, and no
    traceback is raised in the middle of reporting another error."""

    def _fail(self, exc: OSError) -> None:
        self._failed = True
        _null_on(2)


# -- JSON from users -------------------------------------------------------------------------------

MAX_JSON_DIGITS = 18
"""Longest integer a user's JSON file may hold (more is a typo or an attack: 400 digits, 2**4000)."""


def load_json(text: str | bytes, where: str, error: type[LocomoError] = InputError) -> Any:
    """A user's JSON document, or ``error`` "WHERE: ..." for what Python's reader raises or lets
    through: bad syntax, nesting deeper than the interpreter's stack, NaN / Infinity, integers of
    more than MAX_JSON_DIGITS digits and numbers that overflow to infinity."""
    import json
    import math

    def integer(digits: str) -> int:
        if len(digits.lstrip("-")) > MAX_JSON_DIGITS:
            raise ValueError(f"the number {digits[:24]}... has more than {MAX_JSON_DIGITS} digits")
        return int(digits)

    def real(digits: str) -> float:
        value = float(digits)
        if not math.isfinite(value):
            raise ValueError(f"the number {digits[:24]} overflows to infinity")
        return value

    def constant(name: str) -> float:
        raise ValueError(f"{name} is not a number JSON allows")

    try:
        return json.loads(text, parse_int=integer, parse_float=real, parse_constant=constant)
    except json.JSONDecodeError as exc:
        raise error(f"{where}:{exc.lineno}:{exc.colno}: invalid JSON: {exc.msg}") from None
    except RecursionError:
        raise error(f"{where}: JSON nested too deeply") from None
    except UnicodeDecodeError:
        raise error(f"{where}: not UTF-8 text") from None
    except ValueError as exc:
        raise error(f"{where}: {exc}") from None
