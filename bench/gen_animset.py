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


def random_set(seed: int) -> str:
    """A valid set drawn at random (for property tests of the planner): one or two stances (the
    second named ``crouch``, stance changes both ways), one to three gaits each with random speeds,
    foot phases and limits (often not containing 1), starts in random directions, stops on either
    foot (sometimes not final, with a step after), turning clips of random angles (into the gait or
    another), gait changes, and sometimes a jump traversal from the first gait."""
    import random

    rng = random.Random(seed)
    r2 = lambda lo, hi: round(rng.uniform(lo, hi), 2)  # noqa: E731
    stances = ["home"] + (["crouch"] if rng.random() < 0.5 else [])
    gaits = {s: [f"{s}_g{k}" for k in range(rng.randint(1, 3 if s == "home" else 2))] for s in stances}
    jump = rng.random() < 0.5
    clips: dict[str, str] = {}

    def clip(name: str, lo: float = 0.4, hi: float = 1.4, loop: bool = False) -> str:
        clips[name] = f"{{duration: {r2(lo, hi)}{', loop: true' if loop else ''}}}"
        return name

    def limits() -> str:
        lo = r2(0.7, 1.08)
        plo = r2(0.75, 1.05)
        return (f"{{speed_scale: [{lo}, {round(lo + r2(0.05, 0.4), 2)}], "
                f"playback_rate: [{plo}, {round(plo + r2(0.05, 0.35), 2)}], rate_change_per_s: 0.5}}")

    def foot() -> str:
        return rng.choice(["left", "right"])

    lines = ["format: 1", f"name: random_{seed}", "default_stance: home", "stances:"]
    direct: list[str] = []
    for s in stances:
        lines += [f"  {s}:", f"    idle: [{clip(s + '_idle', 2.0, 4.0, True)}]", "    pretransfer:"]
        for g in gaits[s]:
            for k in range(rng.randint(1, 4)):
                d = rng.choice([0, 0, 45, -45, 90, -90, 135, -135, 180, rng.randint(-179, 180)])
                lines.append(f"      - {{clip: {clip(f'{g}_start{k}')}, transfer: {g}, direction: {d}, "
                             f"space: {r2(0.4, 2.5)}, exit_foot: {foot()}}}")
        others = [o for o in stances if o != s]
        if others:
            lines += ["    changes:", f"      - {{clip: {clip(f'{s}_to_{others[0]}')}, to: {others[0]}, space: 0.3}}"]
        turns = [f"{s}_turn_{n}" for n in ("l45", "r45", "l90", "r90", "180")]
        lines += ["    failsafe:", f"      turn: [{', '.join(turns)}]", f"      step: [{s}_step]"]
        for name, angle in zip(turns, (45, -45, 90, -90, 180), strict=True):
            direct.append(f"  - {{clip: {clip(name)}, from: {{stance: {s}}}, to: {{stance: {s}}}, turn: {angle}, "
                          "space: 0.5}")
        direct.append(f"  - {{clip: {clip(s + '_step')}, from: {{stance: {s}}}, to: {{stance: {s}}}, "
                      f"displacement: [{r2(0.3, 0.8)}, 0.0], space: 0.9}}")
        if rng.random() < 0.5:
            direct.append(f"  - {{clip: {clip(s + '_side')}, from: {{stance: {s}}}, to: {{stance: {s}}}, "
                          f"displacement: [0.0, {rng.choice([-1, 1]) * r2(0.3, 0.6)}], space: 0.7}}")
    lines.append("transfers:")
    for s in stances:
        for k, g in enumerate(gaits[s]):
            a, b = r2(0.0, 0.45), r2(0.5, 0.95)
            lines += [f"  {g}:", f"    stance: {s}", f"    loop: [{clip(g + '_loop', 0.6, 1.4, True)}]",
                      f"    speed: {r2(0.8, 5.0)}",
                      f"    cycle: {{length: {r2(0.5, 1.3)}, left: [{a}, {round(a + 0.3, 2)}], "
                      f"right: [{b}, {round(min(b + 0.3, 1.0), 2)}]}}",
                      f"    limits: {limits()}", "    posttransfer:"]
            for n in range(rng.randint(1, 2)):
                lines.append(f"      - {{clip: {clip(f'{g}_stop{n}')}, to: {{stance: {s}}}, space: {r2(0.5, 2.5)}, "
                             f"entry_foot: {foot()}}}")
            if rng.random() < 0.3:
                lines += [f"      - clip: {clip(g + '_skid')}", f"        to: {{stance: {s}}}",
                          f"        space: {r2(0.8, 2.0)}", f"        entry_foot: {foot()}", "        final: false",
                          f"        then: [{s}_step]"]
            for n in range(rng.randint(0, 4)):
                to = rng.choice(gaits[s])
                turn = rng.choice([45, -45, 90, -90, 135, -135, 180, rng.randint(-170, 170)])
                lines.append(f"      - {{clip: {clip(f'{g}_turn{n}')}, to: {{transfer: {to}}}, turn: {turn}, "
                             f"space: {r2(0.8, 3.0)}, entry_foot: {foot()}}}")
            for to in gaits[s]:
                if to != g and rng.random() < 0.5:
                    lines.append(f"      - {{clip: {clip(f'{g}_to_{to}')}, to: {{transfer: {to}}}, "
                                 f"space: {r2(0.8, 2.0)}, entry_foot: {foot()}}}")
            if jump and s == "home" and k == 0:
                lines.append(f"      - {{clip: {clip(g + '_takeoff')}, to: {{transfer: vault}}, "
                             f"space: {r2(0.8, 1.8)}, entry_foot: {foot()}}}")
    if jump:
        g0 = gaits["home"][0]
        lines += ["  vault:", "    stance: home", "    kind: traversal", "    flag: jump",
                  f"    distance: {r2(1.5, 3.0)}", f"    loop: [{clip('vault_loop', 0.5, 0.8, True)}]",
                  "    speed: 4.0", "    cycle: {length: 0.6, left: [0.0, 0.15], right: [0.85, 1.0]}",
                  "    limits: {speed_scale: [0.95, 1.05], playback_rate: [0.95, 1.05], rate_change_per_s: 0.2}",
                  "    posttransfer:",
                  f"      - {{clip: {clip('vault_land_run')}, to: {{transfer: {g0}}}, space: 1.2, entry_foot: right}}",
                  f"      - {{clip: {clip('vault_land_stop')}, to: {{stance: home}}, space: 2.0, entry_foot: left}}"]
    return "\n".join(lines + ["direct:"] + direct + ["clips:"] + [f"  {k}: {v}" for k, v in clips.items()]) + "\n"
