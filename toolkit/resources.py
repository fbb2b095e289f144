"""Where the bundled files are: schemas and animation sets, in a checkout or an installed wheel.

In the repository they sit at the top level (``schemas/``, ``animsets/``); a built distribution
ships them inside the package as ``toolkit/schemas`` and ``toolkit/animsets``.
"""

from __future__ import annotations

import os
from pathlib import Path

_HERE = Path(__file__).resolve().parent


def bundled_dir(name: str) -> Path:
    """The folder of bundled ``name`` files ("schemas", "animsets", "levels")."""
    installed = _HERE / name
    if installed.is_dir():
        return installed
    return _HERE.parent / name


def schema_path(name: str = "animset") -> Path:
    return bundled_dir("schemas") / f"{name}.schema.json"


def bundled_animset(name: str = "soldier") -> Path:
    return bundled_dir("animsets") / f"{name}.yaml"


def bundled_animsets() -> list[str]:
    """The names of the bundled animation sets (``soldier``, ...), sorted."""
    return sorted(p.stem for p in bundled_dir("animsets").glob("*.yaml"))


def animset_argument(path: str | os.PathLike[str]) -> Path:
    """The file an animation-set argument names: ``path`` itself when it exists or looks like a
    path (a folder part or a suffix), else the bundled set of that name (``locomo plan sentry``).
    A bare name that is neither raises ``InputError`` naming the bundled sets (exit 2)."""
    from .errors import InputError

    given = Path(path)
    text = os.fspath(path)
    if given.exists() or given.is_symlink() or given.suffix or "/" in text or os.sep in text:
        return given
    bundled = bundled_animset(given.name)
    if not bundled.is_file():
        raise InputError(f"{path}: no such file, and no bundled set of that name (bundled: "
                         f"{', '.join(bundled_animsets())})")
    return bundled


def bundled_level(name: str = "courtyard.obj") -> Path:
    return bundled_dir("levels") / name


DEFAULT_ANIMSET = "soldier"
DEFAULT_LEVEL = "courtyard.obj"
DEFAULT_FROM = [2.0, 0.0, 2.0]
DEFAULT_TO = [28.0, 0.0, 18.0]
