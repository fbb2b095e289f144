"""Generate a valid animation set of about N clips, for scale benchmarks.

Each group is a stance with its own gait: an idle, four starts, a loop, two stops, three turns,
five fail-safe turns and a step, and stance changes to and from the default stance.

    python bench/gen_animset.py 10000 > /tmp/big.yaml
"""

from __future__ import annotations

import sys

PER_GROUP = 19


def generate(n_clips: int) -> str:
    groups = max(1, round(n_clips / PER_GROUP))
    lines = ["format: 1", f"name: generated_{n_clips}", "default_stance: home", "stances:",
             "  home:", "    idle: [home_idle]", "    changes:"]
    clips = ["  home_idle: {duration: 4.0, loop: true}"]
    for g in range(groups):
        lines.append(f"      - {{clip: home_to_s{g}, to: s{g}, space: 0.3}}")
        clips.append(f"  home_to_s{g}: {{duration: 0.6}}")
    lines.append("    failsafe: {turn: [s0_turn_l45, s0_turn_r45, s0_turn_l90, s0_turn_r90, s0_turn_180], "
                 "step: [s0_step]}")
    direct = []
    transfers = []
    for g in range(groups):
        s, t = f"s{g}", f"g{g}"
        lines += [f"  {s}:", f"    idle: [{s}_idle]", "    pretransfer:"]
        for d, name, foot in ((0, "f", "left"), (90, "l90", "right"), (-90, "r90", "left"),
                              (180, "b180", "left")):
            lines.append(f"      - {{clip: {s}_start_{name}, transfer: {t}, direction: {d}, space: 1.0, "
                         f"exit_foot: {foot}}}")
            clips.append(f"  {s}_start_{name}: {{duration: 0.9}}")
        lines += ["    changes:", f"      - {{clip: {s}_to_home, to: home, space: 0.3}}",
                  f"    failsafe: {{turn: [{s}_turn_l45, {s}_turn_r45, {s}_turn_l90, {s}_turn_r90, "
                  f"{s}_turn_180], step: [{s}_step]}}"]
        clips += [f"  {s}_idle: {{duration: 3.0, loop: true}}", f"  {s}_to_home: {{duration: 0.6}}"]
        transfers += [f"  {t}:", f"    stance: {s}", f"    loop: [{t}_loop]", "    speed: 1.4",
                      "    cycle: {length: 1.1, left: [0.0, 0.6], right: [0.5, 0.1]}",
                      "    posttransfer:"]
        clips.append(f"  {t}_loop: {{duration: 1.1, loop: true}}")
        for name, to, turn, foot in (("stop_l", f"{{stance: {s}}}", 0, "left"),
                                     ("stop_r", f"{{stance: {s}}}", 0, "right"),
                                     ("turn_l90", f"{{transfer: {t}}}", 90, "left"),
                                     ("turn_r90", f"{{transfer: {t}}}", -90, "right"),
                                     ("turn_180", f"{{transfer: {t}}}", 180, "left")):
            transfers.append(f"      - {{clip: {t}_{name}, to: {to}, turn: {turn}, space: 1.0, "
                             f"entry_foot: {foot}}}")
            clips.append(f"  {t}_{name}: {{duration: 0.9}}")
        for name, turn in (("l45", 45), ("r45", -45), ("l90", 90), ("r90", -90), ("180", 180)):
            direct.append(f"  - {{clip: {s}_turn_{name}, from: {{stance: {s}}}, to: {{stance: {s}}}, "
                          f"turn: {turn}, space: 0.5}}")
            clips.append(f"  {s}_turn_{name}: {{duration: 0.7}}")
        direct.append(f"  - {{clip: {s}_step, from: {{stance: {s}}}, to: {{stance: {s}}}, "
                      "displacement: [0.5, 0.0], space: 0.6}")
        clips.append(f"  {s}_step: {{duration: 0.7}}")
    # The home stance reuses group 0's turns and step as its fail-safe: give it its own instead.
    lines[lines.index("    failsafe: {turn: [s0_turn_l45, s0_turn_r45, s0_turn_l90, s0_turn_r90, s0_turn_180], "
                      "step: [s0_step]}")] = (
        "    failsafe: {turn: [home_turn_l90, home_turn_r90, home_turn_180, home_turn_l45, "
        "home_turn_r45], step: [home_step]}")
    for name, turn in (("l45", 45), ("r45", -45), ("l90", 90), ("r90", -90), ("180", 180)):
        direct.append(f"  - {{clip: home_turn_{name}, from: {{stance: home}}, to: {{stance: home}}, "
                      f"turn: {turn}, space: 0.5}}")
        clips.append(f"  home_turn_{name}: {{duration: 0.7}}")
    direct.append("  - {clip: home_step, from: {stance: home}, to: {stance: home}, "
                  "displacement: [0.5, 0.0], space: 0.6}")
    clips.append("  home_step: {duration: 0.7}")
    return "\n".join(lines + ["transfers:"] + transfers + ["direct:"] + direct + ["clips:"] + clips) + "\n"


def clip_count(text: str) -> int:
    return text.split("\nclips:\n", 1)[1].count("\n")


if __name__ == "__main__":
    sys.stdout.write(generate(int(sys.argv[1]) if len(sys.argv) > 1 else 10_000))
