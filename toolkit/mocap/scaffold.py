"""Draft animation sets from motion capture: ``locomo scaffold`` and ``locomo measure -f yaml``.

Each clip of a folder is measured and placed by its kind (:class:`~toolkit.mocap.measure.MotionKind`):
idles in the stance's ``idle``; loops as transfers (grouped by the gait word in their names —
walk, run, jog, sprint, sneak, crawl, strafe — with the measured speed and a foot cycle read from
the contacts); starts as pretransfers (direction of travel at their end, exit foot), stops as
posttransfers to the stance (entry foot), moving turns as posttransfers back into their transfer
(turn, entry foot), turns in place and steps as direct transitions and fail-safes. A start, stop or
moving turn goes to the transfer of its stance whose gait word its name shares, else to the one
nearest its speed; stances come from the clips' names (:func:`build`). Spaces are the measured
ones; sources are relative to the output set's folder. The draft is then validated: the
validator's findings, with the scaffold's own notes (clips it could not place, figures it could
not read), tell the designer what is missing. Without an idle clip the schema error would hold
back every other check, so those run on the draft with a stand-in idle.

The YAML is written by PyYAML's safe dumper, which quotes every string that needs it, so the file
is valid YAML whatever the clip or file names hold.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import UsageError
from ..findings import Finding, Severity
from ..kinds import ClipKind
from .measure import Measurement, MotionKind

GAIT_WORDS = ("sprint", "run", "jog", "walk", "sneak", "crawl", "strafe")
STANCE_WORDS = ("crouch", "prone", "kneel")
STANCE = "stand"
_CHANGE = re.compile(r"(stand|crouch|prone|kneel)_?to_?(stand|crouch|prone|kneel)")
MIN_SPACE_M = 0.05
_NAME = re.compile(r"[^A-Za-z0-9_.-]")


@dataclass(frozen=True, slots=True)
class Note:
    """Something the scaffold could not do or had to guess, for the designer."""

    severity: Severity
    message: str
    clip: str | None = None


@dataclass
class Draft:
    """A scaffolded set: its text, what was placed where, and what is missing."""

    text: str
    output: Path
    roles: dict[str, ClipKind]
    """Clip name -> the role it was given (UNUSED: listed under clips: only)."""
    notes: list[Note] = field(default_factory=list)
    findings: list[Finding] = field(default_factory=list)
    """The validator's findings on the draft."""

    @property
    def errors(self) -> int:
        return sum(f.severity is Severity.ERROR for f in self.findings) + \
            sum(n.severity is Severity.ERROR for n in self.notes)


def clip_names(paths: list[Path]) -> list[str]:
    """Names for clips from their file names: valid set names, unique in the order given."""
    out: list[str] = []
    seen: set[str] = set()
    for p in paths:
        base = _NAME.sub("_", p.stem)[:60] or "clip"
        if not (base[0].isalpha() or base[0] == "_"):
            base = "_" + base[:59]
        name, k = base, 2
        while name in seen:
            name, k = f"{base}_{k}", k + 1
        seen.add(name)
        out.append(name)
    return out


def source_path(clip: Path, relative_to: Path) -> str:
    """``clip`` relative to the folder ``relative_to``, with forward slashes (as a set's source)."""
    return Path(os.path.relpath(Path(clip).resolve(), Path(relative_to).resolve())).as_posix()


def comment(text: str) -> str:
    """Text that is safe on one comment line: control characters escaped."""
    return "".join(ch if ch.isprintable() else repr(ch)[1:-1] for ch in text)


def _dump(doc: dict[str, Any]) -> str:
    import yaml

    return str(yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, allow_unicode=True, width=1 << 20))


def measure_entries_yaml(results: list[Measurement], relative_to: Path,
                         overrides: dict[str, Any] | None = None) -> str:
    """``clips:`` entries for measured files (sources relative to ``relative_to``; the measuring
    ``overrides`` given — ``up``, ``unit_scale``, ``root`` — written into each, so that the set measures
    alike) and a comment per clip with the figures the set's entries need."""
    names = clip_names([Path(r.file) for r in results])
    given = {k: v for k, v in (overrides or {}).items() if v is not None}
    clips = {name: {"duration": round(r.duration_s, 4), "loop": r.loop and r.kind in (MotionKind.LOOP,
                                                                                       MotionKind.IDLE),
                    "source": source_path(Path(r.file), relative_to), **given}
             for name, r in zip(names, results, strict=True)}
    lines = ["# Measured by `locomo measure`; paste into an animation set and tweak by hand.",
             _dump({"clips": clips}).rstrip("\n")]
    for name, r in zip(names, results, strict=True):
        lines.append(comment(f"# {name}: {r.kind.value}, space {r.space_m:.2f} m, speed {r.speed_mps:.2f} m/s, turn "
                             f"{_angle(r.heading_change_deg):+d} deg, "
                             f"direction {_angle(r.travel_direction_deg):+d} deg, "
                             f"entry foot {r.entry_foot or '-'}, exit foot {r.exit_foot or '-'}"))
    return "\n".join(lines) + "\n"


def _gait(name: str) -> str | None:
    low = name.lower()
    return next((w for w in GAIT_WORDS if w in low), None)


def _angle(deg: float) -> int:
    """Whole degrees in [-180, 180] (the schema's range), a half turn written as 180."""
    a = round((deg + 180.0) % 360.0 - 180.0)
    return 180 if a == -180 else int(a)


def _space(m: Measurement) -> float:
    return round(max(m.space_m, math.hypot(*m.displacement_m), MIN_SPACE_M), 2)


def cycle(m: Measurement) -> tuple[dict[str, Any], str | None]:
    """A loop's foot cycle from its contacts: whole cycles in the clip, each foot's planted phase.
    Returns the cycle and a note when a foot's contacts could not be read."""
    counts, phases = {}, {}
    for side in ("left", "right"):
        runs = [list(iv) for iv in m.contacts.get(side, [])]
        if len(runs) > 1 and runs[0][0] <= 0.0 and runs[-1][1] >= 1.0:  # one plant across the loop's seam
            runs = [[runs[-1][0], runs[0][1]]] + runs[1:-1]
        counts[side] = len(runs)
        phases[side] = runs[0] if runs else None
    k = max(1, round((counts["left"] + counts["right"]) / 2))
    note = None
    out: dict[str, Any] = {"length": round(m.duration_s / k, 4)}
    for side, default in (("left", [0.0, 0.5]), ("right", [0.5, 1.0])):
        ph = phases[side]
        if ph is None:
            out[side] = default
            note = f"no {side} foot contact found in the loop: its phase is a guess"
        else:
            a, b = (ph[0] * k) % 1.0, (ph[1] * k) % 1.0
            if ph[1] >= 1.0 and k == 1:
                b = 1.0
            out[side] = [round(a, 3), round(b, 3)]
    return out, note


def _stance(name: str) -> str:
    low = name.lower()
    return next((w for w in STANCE_WORDS if w in low), STANCE)


def _change(name: str) -> tuple[str, str] | None:
    """(from, to) stances of a clip named like ``stand_to_crouch``, else None."""
    m = _CHANGE.search(name.lower())
    return (m.group(1), m.group(2)) if m else None


def build(measured: list[tuple[str, Measurement]], output: Path,
          overrides: dict[str, Any] | None = None) -> tuple[dict[str, Any], dict[str, ClipKind], list[Note]]:
    """The draft set (as data) for named measurements, the role of each clip, and the notes.

    Clips are grouped into stances by a stance word in their names (``crouch``, ``prone``, ``kneel``;
    none: ``stand``); a clip named ``A_to_B`` with two stance words is a stance change from A to B.
    Within a stance, clips are placed by their kind (the module docstring)."""
    notes: list[Note] = []
    roles: dict[str, ClipKind] = {}
    groups: dict[str, dict[MotionKind, list[tuple[str, Measurement]]]] = {}
    changes: dict[str, list[dict[str, Any]]] = {}
    for name, m in measured:  # doubts about a clip's reading are the validator's M004
        change = _change(name)
        if change is not None:
            changes.setdefault(change[0], []).append({"clip": name, "to": change[1], "space": _space(m)})
            roles[name] = ClipKind.STANCE
            groups.setdefault(change[1], {})
            groups.setdefault(change[0], {})
            continue
        groups.setdefault(_stance(name), {}).setdefault(m.kind, []).append((name, m))
    if not groups:
        groups[STANCE] = {}
    stances: dict[str, dict[str, Any]] = {}
    transfers: dict[str, dict[str, Any]] = {}
    direct: list[dict[str, Any]] = []

    def foot(name: str, m: Measurement, which: str) -> str:
        got = m.entry_foot if which == "entry" else m.exit_foot
        if got is None:
            notes.append(Note(Severity.WARNING, f"clip '{name}': no {which} foot read from the contacts; "
                              "'left' written, check it", name))
            return "left"
        return got

    for stance_name in sorted(groups, key=lambda s: (s != STANCE, s)):
        by_kind = groups[stance_name]
        stance: dict[str, Any] = {"idle": [n for n, _ in by_kind.get(MotionKind.IDLE, [])]}
        for n in stance["idle"]:
            roles[n] = ClipKind.IDLE
        if not stance["idle"]:
            notes.append(Note(Severity.ERROR, f"no idle clip: stance '{stance_name}' needs one under idle: (a clip "
                              "that stands still and turns less than 20 degrees)"))
        mine: dict[str, float] = {}  # this stance's transfers and their speeds
        for name, m in by_kind.get(MotionKind.LOOP, []):
            gait = _gait(name) or name
            if stance_name != STANCE and gait != name:
                gait = f"{stance_name}_{gait}"
            if gait in transfers:
                transfers[gait]["loop"].append(name)
                roles[name] = ClipKind.LOOP
                notes.append(Note(Severity.INFO, f"loop '{name}' joins transfer '{gait}' (speed from its first "
                                  "loop)", name))
                continue
            cyc, note = cycle(m)
            if note:
                notes.append(Note(Severity.WARNING, f"loop '{name}': {note}", name))
            transfers[gait] = {"stance": stance_name, "loop": [name], "speed": round(m.speed_mps, 3), "cycle": cyc,
                               "posttransfer": []}
            mine[gait] = m.speed_mps
            roles[name] = ClipKind.LOOP

        def transfer_for(name: str, speed: float, what: str, mine: dict[str, float] = mine,
                         stance_name: str = stance_name) -> str | None:
            if not mine:
                notes.append(Note(Severity.ERROR, f"{what} '{name}' not placed: no loop clip of stance "
                                  f"'{stance_name}' to be its transfer", name))
                roles[name] = ClipKind.UNUSED
                return None
            gait = _gait(name)
            for candidate in (gait, f"{stance_name}_{gait}"):
                if candidate in mine:
                    return candidate
            best = min(mine, key=lambda gait_name: abs(mine[gait_name] - speed))
            notes.append(Note(Severity.INFO, f"{what} '{name}' placed in transfer '{best}' by its speed "
                              f"({speed:.2f} m/s)", name))
            return best

        starts: list[dict[str, Any]] = []
        for name, m in by_kind.get(MotionKind.START, []):
            t = transfer_for(name, m.end_speed_mps, "start")
            if t is not None:
                starts.append({"clip": name, "transfer": t, "direction": _angle(m.end_direction_deg),
                               "space": _space(m), "exit_foot": foot(name, m, "exit")})
                roles[name] = ClipKind.PRETRANSFER
        if starts:
            stance["pretransfer"] = starts
        if changes.get(stance_name):
            stance["changes"] = changes[stance_name]
        for name, m in by_kind.get(MotionKind.STOP, []):
            t = transfer_for(name, m.start_speed_mps, "stop")
            if t is not None:
                transfers[t]["posttransfer"].append({"clip": name, "to": {"stance": stance_name},
                                                     "space": _space(m), "entry_foot": foot(name, m, "entry")})
                roles[name] = ClipKind.POSTTRANSFER
        for name, m in by_kind.get(MotionKind.MOVING_TURN, []):
            t = transfer_for(name, m.speed_mps, "moving turn")
            if t is not None:
                transfers[t]["posttransfer"].append({"clip": name, "to": {"transfer": t},
                                                     "turn": _angle(m.heading_change_deg), "space": _space(m),
                                                     "entry_foot": foot(name, m, "entry")})
                roles[name] = ClipKind.POSTTRANSFER
        failsafe: dict[str, list[str]] = {}
        here = {"stance": stance_name}
        for name, m in by_kind.get(MotionKind.TURN, []):
            direct.append({"clip": name, "from": dict(here), "to": dict(here),
                           "turn": _angle(m.heading_change_deg), "space": _space(m)})
            failsafe.setdefault("turn", []).append(name)
            roles[name] = ClipKind.DIRECT
        for name, m in by_kind.get(MotionKind.STEP, []):
            direct.append({"clip": name, "from": dict(here), "to": dict(here),
                           "displacement": [round(m.displacement_m[0], 3), round(m.displacement_m[1], 3)],
                           "space": _space(m)})
            failsafe.setdefault("step", []).append(name)
            roles[name] = ClipKind.DIRECT
        if failsafe:
            stance["failsafe"] = failsafe
        for kind in (MotionKind.START_STOP, MotionKind.MOVE):
            for name, _m in by_kind.get(kind, []):
                roles[name] = ClipKind.UNUSED
                notes.append(Note(Severity.WARNING, f"clip '{name}' is a {kind.value}: no place in a set by itself "
                                  "(cut it into a start, a loop and a stop)", name))
        stances[stance_name] = stance
    for entry in transfers.values():
        if not entry["posttransfer"]:
            del entry["posttransfer"]
    default = STANCE if STANCE in stances else next(iter(stances))
    doc: dict[str, Any] = {"format": 1, "name": _NAME.sub("_", output.stem) or "draft", "default_stance": default,
                           "stances": stances}
    if transfers:
        doc["transfers"] = transfers
    if direct:
        doc["direct"] = direct
    doc["clips"] = {name: {"duration": round(m.duration_s, 4),
                           **({"loop": True} if m.kind in (MotionKind.LOOP, MotionKind.IDLE) and
                              _change(name) is None else {}),
                           "source": source_path(Path(m.file), output.parent), **(overrides or {})}
                    for name, m in measured}
    return doc, roles, notes


def bvh_files(folder: Path) -> list[Path]:
    """The ``.bvh`` files under ``folder``, sorted, regular files only."""
    if not folder.is_dir():
        raise UsageError(f"{folder}: not a folder")
    files = sorted(f for f in folder.rglob("*") if f.suffix.lower() == ".bvh" and f.is_file())
    if not files:
        raise UsageError(f"no .bvh files found in {folder}")
    return files


def clip_files(paths: Iterable[Path]) -> list[Path]:
    """The clips a command is given: each folder's ``.bvh`` files (``bvh_files``), each file as it is,
    in order; a path that does not exist is a ``UsageError``."""
    files: list[Path] = []
    for p in paths:
        if p.is_dir():
            files += bvh_files(p)
        elif p.exists():
            files.append(p)
        else:
            raise UsageError(f"{p}: no such file or folder")
    return files


def scaffold(folder: Path, output: Path, measure: Callable[[Path], Measurement] | None = None,
             up: str | None = None, unit_scale: float | None = None) -> Draft:
    """Measure every clip under ``folder`` and draft the set that ``output`` will hold; validate it.

    ``measure`` measures one file (default: the cached measurement the validator also uses, so that
    its M001 check compares against the same figures). ``up`` and ``unit_scale`` say what every clip
    holds (as ``locomo measure``'s options); they are written into each clip's entry, where the
    validator measures with them too. A file that cannot be measured is left out with an error note.
    Nothing is written here.
    """
    from ..validate import validate_text
    from ..validate.config import find_config, load_config
    from . import BvhError, measure_cached
    from .measure import check_unit_scale, check_up

    files = bvh_files(folder)
    if output.resolve() in {f.resolve() for f in files}:
        raise UsageError(f"{output} is one of the clips to measure; write the set elsewhere")
    overrides: dict[str, Any] = {}
    if up is not None:
        overrides["up"] = check_up(up)
    if unit_scale is not None:
        overrides["unit_scale"] = check_unit_scale(unit_scale)
    names = clip_names(files)
    # Resolved paths, as the validator's M rules measure them: its pass then finds every clip cached.
    measure_one = measure or (lambda p: measure_cached(str(p.resolve()), overrides.get("up"),
                                                       overrides.get("unit_scale")))
    measured: list[tuple[str, Measurement]] = []
    unread: list[Note] = []
    for name, f in zip(names, files, strict=True):
        try:
            measured.append((name, measure_one(f)))
        except (BvhError, OSError) as exc:
            unread.append(Note(Severity.ERROR, f"clip '{name}' left out: {exc}", name))
    doc, roles, notes = build(measured, output, overrides)
    notes = unread + notes
    folder_r, out_r = folder.resolve(), output.resolve().parent
    outside = out_r != folder_r and out_r not in folder_r.parents
    header = (f"# Draft animation set scaffolded by `locomo scaffold` from {len(files)} clips.\n"
              "# Figures are measured from the motion capture; check the feet, spaces and angles by hand.\n")
    text = header + _dump(doc)
    found = find_config(output.parent) if output.parent.exists() else None
    config = load_config(found) if found else None
    findings = list(validate_text(text, str(output), config).findings)
    if outside and not (config is not None and config.allow_sources_outside):
        # One note says it for every clip (the validator's M003 on each source would repeat it).
        notes.insert(0, Note(Severity.ERROR, f"the set is not in or above {folder}: every source leaves the set's "
                             f"folder (M003); write the set in or above {folder}, or set allow_sources_outside = "
                             "true in the project's [tool.locomo]"))
        findings = [f for f in findings if f.rule != "M003"]
    bare = [st for st in doc["stances"].values() if not st["idle"]]
    if bare:
        # The schema error (no idle) holds back every other check; run them on the draft with a
        # stand-in idle clip, added after every other line, so the designer sees all that is missing.
        stand_in = "_missing_idle"
        for st in bare:
            st["idle"] = [stand_in]
        doc["clips"][stand_in] = {"duration": 1.0, "loop": True}
        probe = header + _dump(doc)
        more = [f for f in validate_text(probe, str(output), config).findings
                if stand_in not in f.message and f.rule not in ("S001", "S002")]
        findings = [f for f in findings if f.rule != "S002"] + [f for f in more if not (outside and f.rule == "M003")]
    return Draft(text, output, roles, notes, findings)
