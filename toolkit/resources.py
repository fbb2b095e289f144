"""Where the bundled files are: schemas and animation sets, in a checkout or an installed wheel.

In the repository they sit at the top level (``schemas/``, ``animsets/``); a built distribution
ships them inside the package as ``toolkit/schemas`` and ``toolkit/animsets``.
"""

from __future__ import annotations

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


def bundled_level(name: str = "courtyard.obj") -> Path:
    return bundled_dir("levels") / name


DEFAULT_ANIMSET = "soldier"
DEFAULT_LEVEL = "courtyard.obj"
DEFAULT_FROM = [2.0, 0.0, 2.0]
DEFAULT_TO = [28.0, 0.0, 18.0]
