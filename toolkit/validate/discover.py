"""Which YAML files in a repository are animation sets (for ``locomo lint`` and its pre-commit hook).

A repository holds other YAML too: CI workflows, compose files, virtual environments' and build
folders' copies of packages' data. Discovery skips folders no animation set lives in (hidden ones
such as ``.git`` and ``.github``, virtual environments — any folder with a ``pyvenv.cfg`` — and the
usual build and cache folders), and keeps a file only when it declares itself an animation set:
the animset schema in a yaml-language-server modeline, or a top-level ``format:`` key beside one
of the set's own top-level keys, or two of those keys. Any file under ``animsets/`` is taken as
given (that folder is the convention). A broken set is still found: the test is on the text, before
any YAML is parsed, so a syntax error does not hide it.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import UsageError

YAML_SUFFIXES = (".yaml", ".yml")

SKIPPED_FOLDERS = frozenset({"venv", "env", "build", "dist", "node_modules", "__pycache__", "site-packages",
                             "htmlcov", "target"})
"""Folder names never searched (besides hidden folders and virtual environments)."""

SNIFF_BYTES = 64 * 1024
"""How much of a file is read to tell whether it is an animation set."""

_MODELINE = re.compile(r"^#\s*yaml-language-server:\s*\$schema=\S*animset\.schema\.json", re.MULTILINE)
_TOP_KEY = re.compile(r"^(format|default_stance|stances|transfers|direct|clips)\s*:", re.MULTILINE)


def looks_like_animset(text: str) -> bool:
    """Whether a YAML text declares itself an animation set (see the module docstring)."""
    if _MODELINE.search(text):
        return True
    keys = set(_TOP_KEY.findall(text))
    return len(keys) >= 2


def declares_animset(path: str | os.PathLike[str], text: str) -> bool:
    """Whether the file at ``path`` with contents ``text`` is an animation set: under an ``animsets``
    folder, or declared by its text (``looks_like_animset``). The language server asks the same."""
    return "animsets" in Path(path).parts[:-1] or looks_like_animset(text[:SNIFF_BYTES])


def _is_animset_file(path: Path) -> bool:
    from ..errors import InputError
    from ..io import read_bounded

    try:  # the one reader: a FIFO or a device is refused, never opened to block
        head = read_bounded(path, SNIFF_BYTES, "YAML file")[:SNIFF_BYTES]
    except InputError:
        return True  # unreadable: let the validator say why (exit 2), rather than skip it unmentioned
    if head[:2] in (b"\xff\xfe", b"\xfe\xff"):
        return declares_animset(path, head.decode("utf-16", errors="replace"))
    return declares_animset(path, head.decode("utf-8", errors="replace"))


def _skipped_folder(folder: Path) -> bool:
    return folder.name.startswith(".") or folder.name in SKIPPED_FOLDERS or (folder / "pyvenv.cfg").is_file()


@dataclass
class Discovery:
    """The animation sets found, and how many other YAML files were looked at and left out."""

    files: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    refused: list[str] = field(default_factory=list)
    """Messages for what a folder holds but is not read: links to files outside it (as validate)."""


def _search(root: Path, out: Discovery) -> None:
    real_root = root.resolve()
    for folder, subfolders, names in os.walk(root):  # links to folders are not followed
        here = Path(folder)
        subfolders[:] = sorted(d for d in subfolders if not _skipped_folder(here / d))
        for name in sorted(names):
            path = here / name
            if path.suffix not in YAML_SUFFIXES:
                continue
            try:
                inside = real_root in path.resolve().parents
                is_file = path.is_file()
            except (OSError, RuntimeError):  # a loop of links
                out.refused.append(f"{path}: a loop of symbolic links; not read")
                continue
            if not inside:  # a pull request's folder must not make lint print other files
                out.refused.append(f"{path}: a symbolic link to a file outside {root}; not followed")
                continue
            if not is_file:
                continue
            if _is_animset_file(path):
                out.files.append(str(path))
            else:
                out.skipped.append(str(path))


def discover(paths: Iterable[str | os.PathLike[str]], only_animsets: bool = False) -> Discovery:
    """The animation sets among ``paths``: folders are searched as described above; files named are
    kept as given, or, with ``only_animsets`` (the pre-commit hook, handed every staged YAML file),
    only when they look like animation sets."""
    out = Discovery()
    for p in paths:
        path = Path(p)
        if path.is_dir():
            _search(path, out)
        elif path.exists():
            if not only_animsets or _is_animset_file(path):
                out.files.append(str(path))
            else:
                out.skipped.append(str(path))
        else:
            raise UsageError(f"{p}: no such file or folder")
    return out
