"""Schema: the document must match ``schemas/animset.schema.json``.

S001 schema — every schema error, each at its own node: unknown keys (with a did-you-mean),
    missing keys (with what they mean), wrong types, values out of range, names that are not names.
    While there are any, the semantic rules (R, G, F, C, P, M, D) wait (S002): they need a
    well-formed set to say anything reliable.
    Fails:  ``- {clip: run_stop_l, to: {stance: stand}, space: 2.4}`` (no ``entry_foot``)
    Passes: ``- {clip: run_stop_l, to: {stance: stand}, space: 2.4, entry_foot: left}``
"""

from __future__ import annotations

from ...findings import Severity
from .base import Family, Rule

FAMILY = Family("schema", (
    Rule("S001", "schema", Severity.ERROR, "the document does not match the animation-set schema",
         __doc__ or ""),
    Rule("S002", "semantic-checks-skipped", Severity.INFO,
         "semantic checks wait until the schema errors are fixed",
         "Reported once per file that has schema errors."),
), None)
