"""Compiled tables on disk: the output's name checked against the asked format, the format of a file
from its first bytes, and whether a compiled file is current with its set (``locomo compile --check``)."""

from __future__ import annotations

import os
from enum import Enum
from pathlib import Path

from ..errors import OptionError
from ..io import read_input
from .check import MAX_TABLES_BYTES
from .tables import Tables

ZIP_MAGIC = b"PK\x03\x04"
"""First bytes of an ``.npz`` (a zip archive); JSON tables start with ``{``."""


class Freshness(Enum):
    """A compiled file against the tables its set compiles to now."""

    CURRENT = "up to date"
    STALE = "stale"
    MISSING = "missing"


def check_output_name(out: str | os.PathLike[str] | None, fmt: str | None) -> None:
    """Refuse a format that the output's own suffix contradicts (``x.json`` with ``npz``): the file
    would open as the wrong kind. A name with another suffix, or no format, is taken."""
    if out is None or fmt is None:
        return
    suffix = Path(out).suffix.lower()
    if suffix in (".json", ".npz") and suffix != f".{fmt}":
        raise OptionError(f"{{format}} {fmt} and the output name {out} disagree; name it "
                          f"{Path(out).with_suffix('.' + fmt)}, or leave {{format}} out", "format")


def sniff_format(data: bytes) -> str:
    """``npz`` or ``json``: the format of compiled tables, read from their bytes (the name may lie)."""
    return "npz" if data[:4] == ZIP_MAGIC else "json"


def freshness(tables: Tables, path: str | os.PathLike[str], fmt: str | None = None) -> Freshness:
    """Whether ``path`` holds exactly ``tables`` (in ``fmt``, default: the format the file is in).
    A dangling link counts as present (and stale): reading it says why."""
    target = Path(path)
    if not target.exists() and not target.is_symlink():
        return Freshness.MISSING
    current = read_input(target, "tables file", MAX_TABLES_BYTES)
    return Freshness.CURRENT if tables.to_bytes(fmt or sniff_format(current)) == current else Freshness.STALE
