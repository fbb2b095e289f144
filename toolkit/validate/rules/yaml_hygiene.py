"""YAML hygiene: problems the strict loader finds before any rule looks at the data.

Y001 yaml-syntax — the file is not valid YAML (or not UTF-8 text).
    Fails:  ``idle: [stand_idle, stand_idle_look_around`` (the list is never closed)
    Passes: ``idle: [stand_idle, stand_idle_look_around]``
Y002 duplicate-key — the same key twice in one mapping; readers disagree on which one wins.
    Fails:  ``run_stop_l: {duration: 1.1}`` twice under ``clips:``
Y003 yaml11-boolean — ``on``/``off``/``yes``/``no`` where YAML 1.1 readers see a boolean.
    Fails:  ``final: no``
    Passes: ``final: false`` (or ``'no'`` in quotes where a name is meant)
Y004 yaml11-number — sexagesimal ``1:30``, octal ``017``, ``0b101``, ``1_000``.
    Fails:  ``duration: 1:30``
    Passes: ``duration: 90``
Y005 alias-limit — more than 100 aliases, or aliases that blow the document up (alias bombs).
Y006 non-finite — ``.nan``, ``.inf`` or a figure too large to be a number.
    Fails:  ``space: .inf``
    Passes: ``space: 2.5``
Y007 size-limit — file over 64 MiB or nesting deeper than 64 levels.
Y008 unsupported — empty file, binary file, several documents, tags, complex keys.
"""

from __future__ import annotations

from ...findings import Severity
from .base import Family, Rule

E = Severity.ERROR
FAMILY = Family("yaml", (
    Rule("Y001", "yaml-syntax", E, "the file is not valid YAML text",
         "Fix the syntax at the line shown; the message says what libyaml expected.\n"
         "Fails: `stances: [stand`   Passes: `stances: [stand]`"),
    Rule("Y002", "duplicate-key", E, "a key appears twice in one mapping",
         "YAML readers disagree on which of two equal keys wins. Both lines are named; keep one."),
    Rule("Y003", "yaml11-boolean", E, "on/off/yes/no read as a boolean by YAML 1.1 readers",
         "Quote the word when it is a name (`to: 'no'`); write true/false when it is a flag."),
    Rule("Y004", "yaml11-number", E, "a number that YAML 1.1 and 1.2 read differently",
         "Sexagesimal (1:30), leading-zero octal (017), 0b/0o and underscores. Write the plain "
         "decimal figure, or quote it when it is a name."),
    Rule("Y005", "alias-limit", E, "too many aliases, or aliases that expand too far",
         "At most 100 aliases, adding at most 100,000 nodes. Write the values out."),
    Rule("Y006", "non-finite", E, "NaN, infinity or an out-of-range number",
         "Every figure must be a finite number: metres, seconds, degrees."),
    Rule("Y007", "size-limit", E, "the file is too large or too deeply nested",
         "Files are at most 64 MiB and 64 levels deep."),
    Rule("Y008", "unsupported", E, "empty file, binary file, several documents, tags, complex keys",
         "An animation set is one YAML document of plain mappings, lists and scalars."),
), None)
