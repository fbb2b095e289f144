"""Where a clip's motion-capture source is, and how it is measured: one resolver.

The validator's measured rules (M002, M003, M004), the compiler's root-motion curves and the language
server's hover all ask ``resolve`` about a clip's ``source``: the path (relative to the animation
set's folder, links followed), whether it leaves that folder (M003: then it is not measured unless the
project allows it) and the clip's measuring overrides (``up``, ``unit_scale``, ``root``). ``measure``
measures it (regular files only, cached by content). ``inputs`` lists the files a set is read from
(the set, its project configuration, its clips' sources): an output may be none of them.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ..mocap import Measurement


class SourceProblem(Enum):
    """Why a source is not measured."""

    LOOP = "a loop of symbolic links"
    OUTSIDE = "outside the animation set's folder"


@dataclass(frozen=True)
class ClipSource:
    """A clip's source as resolved: ``path`` is None when it cannot be resolved (``problem`` says why)."""

    clip: str
    written: str
    path: Path | None
    problem: SourceProblem | None = None
    up: str | None = None
    unit_scale: float | None = None
    root: str | None = None

    @property
    def measurable(self) -> bool:
        return self.problem is None and self.path is not None

    def measure(self) -> Measurement:
        """The measured figures; ``BvhError``, ``OSError`` or ``UsageError`` (a root joint the file
        lacks) when the file cannot be measured. Only a measurable source is measured."""
        from ..io import check_regular
        from ..mocap import BvhError, measure_cached

        if self.path is None or self.problem is not None:
            raise BvhError(f"{self.written}: not measured: {(self.problem or SourceProblem.LOOP).value}")
        check_regular(self.path, BvhError)  # a pipe or a device would block or never end
        return measure_cached(str(self.path), self.up, self.unit_scale, self.root)


def set_folder(set_file: str | os.PathLike[str]) -> Path:
    """The folder a set's sources are relative to (the real one, when the set's name is a link)."""
    return Path(set_file).resolve().parent


def resolve(set_file: str | os.PathLike[str], clip: str, written: str, up: str | None = None,
            unit_scale: float | None = None, root: str | None = None,
            allow_outside: bool = False, folder: Path | None = None) -> ClipSource:
    """The source ``written`` for ``clip`` in the set at ``set_file`` (or, given, in ``folder``; see
    the module docstring)."""
    folder = set_folder(set_file) if folder is None else Path(folder).resolve()
    try:
        path = (folder / written).resolve()
    except (OSError, RuntimeError, ValueError):  # a loop of symbolic links (RuntimeError before 3.13)
        return ClipSource(clip, written, None, SourceProblem.LOOP, up, unit_scale, root)
    problem = None if allow_outside or folder in path.parents else SourceProblem.OUTSIDE
    return ClipSource(clip, written, path, problem, up, unit_scale, root)


def _override(entry: dict[str, Any], key: str, kind: type | tuple[type, ...]) -> Any:
    value = entry.get(key)
    return value if isinstance(value, kind) and not isinstance(value, bool) else None


def entry_source(set_file: str | os.PathLike[str], clip: str, entry: Any,
                 allow_outside: bool = False) -> ClipSource | None:
    """The source of a clip's entry as written in the document (a mapping with ``source``, and
    perhaps ``up``, ``unit_scale``, ``root``); None when it names none. For text that may not have
    passed the schema (the language server's hover, the inputs of a broken set)."""
    if not isinstance(entry, dict) or not isinstance(entry.get("source"), str) or not entry["source"]:
        return None
    return resolve(set_file, clip, entry["source"], _override(entry, "up", str),
                   _override(entry, "unit_scale", (int, float)), _override(entry, "root", str), allow_outside)


def document_sources(set_file: str | os.PathLike[str], data: Any, allow_outside: bool = False) -> list[ClipSource]:
    """Every clip's source in a loaded document (whatever its other errors)."""
    clips = data.get("clips") if isinstance(data, dict) else None
    if not isinstance(clips, dict):
        return []
    found = (entry_source(set_file, str(name), entry, allow_outside) for name, entry in clips.items())
    return [s for s in found if s is not None]


def inputs(set_file: str | os.PathLike[str], data: Any, config_file: str | None) -> list[str]:
    """The files a set is read from: the set, its project configuration, each clip's source."""
    out = [str(set_file), *([config_file] if config_file else [])]
    out += [str(s.path) for s in document_sources(set_file, data, allow_outside=True) if s.path is not None]
    return out
