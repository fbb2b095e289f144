"""Every rule: a failing case at its exact line and column, and a passing case."""

from __future__ import annotations

import pytest

from conftest import BASE, BROKEN, edit, line_of
from toolkit.findings import Severity
from toolkit.validate import RULES, validate_text
from toolkit.validate.config import Config


def run(text: str, config: Config | None = None):
    return validate_text(text, "set.yaml", config).findings


def hits(findings, rule):
    return [(f.line, f.column) for f in findings if f.rule == rule]


def test_the_base_set_is_clean():
    findings = run(BASE)
    assert [(f.rule, f.severity) for f in findings] == [("D002", Severity.INFO),
                                                        ("D001", Severity.INFO)]


STOP_R = "      - {clip: stop_r, to: {stance: stand}, space: 0.8, entry_foot: right}"
CROUCH = """  crouch:
    idle: [crouch_idle]
    changes: [{clip: crouch_to_stand, to: stand, space: 0.3}]
    failsafe: {turn: [c_l90, c_r90, c_180, c_l45, c_r45], step: [c_step]}
"""
CROUCH_DIRECT = """  - {clip: c_step, from: {stance: crouch}, to: {stance: crouch}, displacement: [0.4, 0], space: 0.5}
  - {clip: c_l45, from: {stance: crouch}, to: {stance: crouch}, turn: 45, space: 0.5}
  - {clip: c_r45, from: {stance: crouch}, to: {stance: crouch}, turn: -45, space: 0.5}
  - {clip: c_l90, from: {stance: crouch}, to: {stance: crouch}, turn: 90, space: 0.5}
  - {clip: c_r90, from: {stance: crouch}, to: {stance: crouch}, turn: -90, space: 0.5}
  - {clip: c_180, from: {stance: crouch}, to: {stance: crouch}, turn: 180, space: 0.6}
clips:
  crouch_idle: {duration: 3.0}
  crouch_to_stand: {duration: 0.6}
  c_step: {duration: 0.8}
  c_l45: {duration: 0.7}
  c_r45: {duration: 0.7}
  c_l90: {duration: 0.8}
  c_r90: {duration: 0.8}
  c_180: {duration: 1.1}
"""


def with_crouch(text: str) -> str:
    text = edit(text, ("transfers:\n", CROUCH + "transfers:\n"), ("clips:\n", CROUCH_DIRECT))
    return text


# (rule, edits, text on the reported line, text the column points at)
CASES = [
    ("Y001", [("    idle: [idle]\n", "    idle: [idle\n")], "pretransfer:", ":"),
    ("Y002", [("    speed: 1.3\n", "    speed: 1.3\n    speed: 1.5\n")], "speed: 1.5", "speed: 1.5"),
    ("Y003", [(STOP_R, STOP_R.replace("right}", "right, final: no}"))], "final: no", "no}"),
    ("Y004", [("  idle: {duration: 5.0, loop: true}", "  idle: {duration: 1:30, loop: true}")],
     "1:30", "1:30"),
    ("Y006", [("space: 0.65}", "space: .nan}")], ".nan", ".nan"),
    ("S001", [(STOP_R, STOP_R.replace(", entry_foot: right", ""))], "clip: stop_r", "{clip: stop_r"),
    ("R001", [("    idle: [idle]", "    idle: [idel]")], "idle: [idel]", "idel"),
    ("R002", [("    stance: stand\n    loop:", "    stance: stnad\n    loop:")], "stnad", "stnad"),
    ("R003", [("transfer: walk, direction: 90", "transfer: wlak, direction: 90")], "wlak", "wlak"),
    ("R004", [(STOP_R, STOP_R.replace("clip: stop_r", "clip: stop_l"))],
     "stop_l, to: {stance: stand}, space: 0.8, entry_foot: right", "stop_l"),
    ("R005", [("  turn_180: {duration: 1.1}\n", "  turn_180: {duration: 1.1}\n  wave: {duration: 2}\n")],
     "wave:", "wave"),
    ("R006", [("      step: [step_f]", "      step: [start_f]")], "step: [start_f]", "start_f"),
    ("R007", [(STOP_R, STOP_R.replace("right}", "right, final: false, then: [turn_walk_180]}"))],
     "then: [turn_walk_180]", "turn_walk_180]"),
    ("R008", [("    speed: 1.3\n", "    speed: 1.3\n    flag: jump\n")], "flag: jump", "flag"),
    ("G001", [("transfers:\n", CROUCH + "transfers:\n"), ("clips:\n", CROUCH_DIRECT)],
     "  crouch:", "crouch"),
    ("G002", [("transfers:\n", CROUCH.replace(
        "    changes: [{clip: crouch_to_stand, to: stand, space: 0.3}]\n", "") + "transfers:\n"),
        ("clips:\n", CROUCH_DIRECT.replace("  crouch_to_stand: {duration: 0.6}\n", "")),
        ("      step: [step_f]\n", "      step: [step_f]\n    changes: [{clip: crouch_to_stand, to: "
         "crouch, space: 0.3}]\n"),
        ("  c_step: {duration: 0.8}", "  crouch_to_stand: {duration: 0.6}\n  c_step: {duration: 0.8}")],
     "  crouch:", "crouch"),
    ("G003", [("turn: 90, space: 1.1, entry_foot: left}",
               "turn: 90, space: 1.1, entry_foot: left, final: false, then: [turn_walk_r90]}"),
              ("turn: -90, space: 1.1, entry_foot: right}",
               "turn: -90, space: 1.1, entry_foot: right, final: false, then: [turn_walk_l90]}")],
     "then: [turn_walk_r90]", "then"),
    ("G004", [("      - {clip: stop_l, to: {stance: stand}, space: 0.8, entry_foot: left}\n", ""),
              (STOP_R + "\n", ""), ("  stop_l: {duration: 0.9}\n  stop_r: {duration: 0.9}\n", "")],
     "  walk:", "walk"),
    ("G005", [("transfers:\n", CROUCH + "transfers:\n"), ("clips:\n", CROUCH_DIRECT),
              ("      step: [step_f]\n", "      step: [step_f]\n    changes: [{clip: stand_crouch, to: "
               "crouch, space: 0.3}]\n"),
              ("  c_step: {duration: 0.8}", "  stand_crouch: {duration: 0.6}\n  c_step: {duration: 0.8}")],
     "  crouch:", "crouch"),
    ("F001", [("      turn: [turn_l90, turn_r90, turn_180, turn_l45, turn_r45]",
               "      turn: [turn_l90, turn_r90]"),
              ("default_stance: stand\n", "default_stance: stand\nsettings: {failsafe_max_turns: 1}\n")],
     "turn: [turn_l90, turn_r90]", "turn"),
    ("F002", [("displacement: [0.55, 0.0], space: 0.65}", "displacement: [1.5, 0.0], space: 1.6}")],
     "step: [step_f]", "step"),
    ("C001", [("      - {clip: start_r90,  transfer: walk, direction: -90, space: 1.0, exit_foot: left}\n",
               ""), ("  start_r90: {duration: 1.0}\n", ""),
              ("      - {clip: start_b180, transfer: walk, direction: 180, space: 1.2, exit_foot: left}\n",
               ""), ("  start_b180: {duration: 1.2}\n", "")],
     "    pretransfer:", "pretransfer"),
    ("C002", [("      - {clip: turn_walk_r90, to: {transfer: walk}, turn: -90, space: 1.1, entry_foot: right}\n",
               ""), ("  turn_walk_r90: {duration: 1.1}\n", "")],
     "    posttransfer:", "posttransfer"),
    ("C003", [(STOP_R + "\n", ""), ("  stop_r: {duration: 0.9}\n", "")],
     "    posttransfer:", "posttransfer"),
    ("P001", [("direction: 180, space: 1.2", "direction: 180, space: 40")], "space: 40", "40"),
    ("P002", [("displacement: [0.55, 0.0], space: 0.65}", "displacement: [0.55, 0.0], space: 0.3}")],
     "space: 0.3}", "0.3"),
    ("P003", [("{clip: stop_l, to: {stance: stand}, space: 0.8,", "{clip: stop_l, to: {stance: stand}, space: 0.05,")],
     "space: 0.05", "0.05"),
    ("P004", [("  walk_loop: {duration: 2.3, loop: true}", "  walk_loop: {duration: 1.7, loop: true}")],
     "    loop: [walk_loop]", "walk_loop"),
    ("V001", [("    speed: 1.3\n", "    speed: 1e-300\n")], "speed: 1e-300", "1e-300"),
]


@pytest.mark.parametrize("edit_from, edit_to, message", [
    ("    speed: 1.3\n", "    speed: 1e-300\n",
     "transfers.walk.speed is 1e-300 m/s: implausible for a transfer's speed; a character's figures lie between "
     "0.05 and 20 m/s"),
    ("  stop_r: {duration: 0.9}", "  stop_r: {duration: 0.000001}",
     "clips.stop_r.duration is 1e-06 s: implausible for a clip's duration (shorter than a frame at 120 fps?); a "
     "character's figures lie between 0.00833 and 600 s"),
    ("displacement: [0.55, 0.0]", "displacement: [0.55, 1e-9]",
     "direct.0.displacement.1 is 1e-09 m: implausible for a displacement (less than a millimetre?); a character's "
     "figures lie between 0.001 and 50 m"),
])
def test_implausible_values_are_errors_that_name_the_figure(edit_from, edit_to, message):
    findings = [f for f in run(edit(BASE, (edit_from, edit_to))) if f.rule == "V001"]
    assert [f.message for f in findings] == [message]


def test_zero_turns_and_displacements_are_plausible():
    text = edit(BASE, ("displacement: [0.55, 0.0]", "displacement: [0.55, 0]"))
    assert hits(run(text), "V001") == []


@pytest.mark.parametrize("rule, edits, line_text, col_text", CASES, ids=[c[0] for c in CASES])
def test_rule_fails_at_its_line_and_column(rule, edits, line_text, col_text):
    text = edit(BASE, *edits)
    findings = run(text)
    line = line_of(text, line_text)
    column = text.splitlines()[line - 1].index(col_text) + 1
    assert (line, column) in hits(findings, rule), [(f.rule, f.line, f.column) for f in findings]
    assert all(f.severity is RULES[rule].severity for f in findings if f.rule == rule)


@pytest.mark.parametrize("rule", sorted(RULES))
def test_rule_passes_on_the_base_set_and_the_bundled_sets(rule, tmp_path):
    from conftest import ANIMSETS
    from toolkit.validate import validate_file

    assert hits(run(BASE), rule) == [] or RULES[rule].severity is Severity.INFO
    for path in sorted(ANIMSETS.glob("*.yaml")):
        found = [f for f in validate_file(path).findings if f.rule == rule]
        assert all(f.severity is Severity.INFO for f in found), found


def test_every_rule_has_a_failing_case():
    covered = {c[0] for c in CASES} | {"Y005", "Y007", "Y008", "S002", "D001", "D002"} | \
        {"M001", "M002", "M003", "M004"}
    assert covered == set(RULES)


def test_derived_figures_name_the_shortest_stop_and_the_largest_space():
    findings = {f.rule: f for f in run(BASE)}
    assert findings["D001"].message == "minimum path segment: 0.8 m (the shortest stop, 'stop_l')"
    assert findings["D002"].message == "largest space need: 1.2 m ('start_b180')"
    assert findings["D001"].line == line_of(BASE, "{clip: stop_l,")


def test_schema_errors_are_all_reported_and_semantic_checks_wait():
    text = edit(BASE, ("    speed: 1.3", "    speed: fast"), ("space: 0.65}", "space: -1}"),
                ("  stand:\n", "  stand:\n    colour: red\n"))
    findings = run(text)
    schema = [(f.line, f.message) for f in findings if f.rule == "S001"]
    assert len(schema) == 3
    assert [f.rule for f in findings if f.severity is Severity.INFO] == ["S002"]
    assert not any(f.rule.startswith(("R", "G", "F", "C", "P")) for f in findings)
    unknown = [m for _, m in schema if "unknown key 'colour'" in m]
    assert unknown and "expected one of: description, idle" in unknown[0]


def test_enum_error_suggests_the_close_value():
    text = edit(BASE, ("exit_foot: right}", "exit_foot: rigth}"))
    (f,) = [f for f in run(text) if f.rule == "S001"]
    assert "expected one of: left, right; did you mean 'right'?" in f.message


def test_duplicate_key_still_lets_semantic_rules_run():
    text = edit(BASE, ("    speed: 1.3\n", "    speed: 1.3\n    speed: 1.3\n"),
                ("    idle: [idle]", "    idle: [idel]"))
    rules = {f.rule for f in run(text)}
    assert {"Y002", "R001"} <= rules


def test_per_clip_suppression_silences_that_rule_for_that_clip_only():
    text = edit(BASE, ("  turn_180: {duration: 1.1}\n",
                       "  turn_180: {duration: 1.1}\n  wave: {duration: 2, suppress: [unused-clip]}\n"
                       "  wink: {duration: 1}\n"))
    unused = [f.message for f in run(text) if f.rule == "R005"]
    assert len(unused) == 1 and "'wink'" in unused[0]


def test_per_state_suppression():
    text = edit(BASE, (STOP_R + "\n", ""), ("  stop_r: {duration: 0.9}\n", ""),
                ("    stance: stand\n    loop:", "    stance: stand\n    suppress: [C003]\n    loop:"))
    assert hits(run(text), "C003") == []


def test_config_changes_severity_and_disables_rules():
    text = edit(BASE, (STOP_R + "\n", ""), ("  stop_r: {duration: 0.9}\n", ""))
    config = Config(severity={"C003": Severity.ERROR}, disabled=frozenset({"D001", "D002"}))
    findings = run(text, config)
    assert [(f.rule, f.severity) for f in findings] == [("C003", Severity.ERROR)]


def test_traversal_needs_flag_and_distance():
    text = edit(BASE, ("    speed: 1.3\n", "    speed: 1.3\n    kind: traversal\n"))
    (f,) = [f for f in run(text) if f.rule == "R008"]
    assert "needs flag and distance" in f.message
    assert f.line == line_of(text, "  walk:")


def test_failsafe_turns_may_chain():
    # Only +90 in place, but up to 3 in a row: 0, 90, 180, 270 reachable, 45 deg off at worst.
    text = edit(BASE, ("      turn: [turn_l90, turn_r90, turn_180, turn_l45, turn_r45]",
                       "      turn: [turn_l90]"),
                ("default_stance: stand\n",
                 "default_stance: stand\nsettings: {failsafe_turn_tolerance_deg: 45}\n"))
    assert hits(run(text), "F001") == []


@pytest.mark.parametrize("path", sorted(BROKEN.glob("*.yaml")), ids=lambda p: p.stem)
def test_each_broken_example_fails_at_its_marked_line(path):
    from toolkit.validate import validate_paths

    text = path.read_text()
    (marker,) = [(n, line.split("# expect: ")[1].strip())
                 for n, line in enumerate(text.splitlines(), start=1) if "  # expect: " in line]
    report = validate_paths([path])
    assert report.exit_code() == 1
    assert (marker[0], marker[1]) in {(f.line, f.rule) for f in report.findings
                                      if f.severity is Severity.ERROR}
