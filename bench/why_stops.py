"""Why a set stops where the path goes on: every such corner of a levels judge run, re-planned, explained
and put in a class (issue 17, the sentry's stops).

Each scenario of the levels corpus (as ``locomo evaluate --corpus levels`` builds it) is played as the
judge plays it; where the judge counts a stop, each corner whose segment the plan ends in a stop (not
flagged stop or fail-safe) is explained (``planning.explain.explain_segment``) and classed by the
planner's own tests, never by the explanation's words:

- *room*: a turning clip matches the corner within the set's ``turn_warp_deg``, but every such clip's
  curve goes deeper inside the corner than its room (``planner.turn_in_room``);
- *short leg after*: one matches and fits the room, but the leg after cannot be finished after its carry
  (``Planner._can_finish``: no stop, no turning clip of the next corner, fits what is left);
- *wrong foot*: a turning clip was offered and lost, its cost holding the wrong-foot term;
- *short first leg*: none of these, and the character stands on the path's first leg (a step there);
- *after a stop*: the character stands at the corner before (stopped there) and steps or starts again;
- *other*.

    python bench/why_stops.py animsets/sentry.yaml --level ../shared/data/maps/arena.map \
        --level ../shared/data/maps/den312d.map --scenarios 60 --seed 1 [--rows]
"""

from __future__ import annotations

import argparse
import collections
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from toolkit.compile.compiler import load_or_compile  # noqa: E402
from toolkit.kinds import EndKind  # noqa: E402
from toolkit.navigation import ProcessOptions  # noqa: E402
from toolkit.planning.explain import explain_segment  # noqa: E402
from toolkit.planning.model import wrap  # noqa: E402
from toolkit.planning.planner import Planner, turn_in_room  # noqa: E402
from toolkit.planning.terms import Term  # noqa: E402
from toolkit.quality.corpora import build  # noqa: E402
from toolkit.quality.evaluate import stances_of  # noqa: E402
from toolkit.quality.run import _path, run_scenario  # noqa: E402

STOP_FLAGS = frozenset({"stop", "failsafe"})
CLASSES = ("short first leg", "room", "short leg after", "wrong foot", "after a stop", "other")


def classify(p: Planner, state, segments, i: int, explanation) -> str:  # type: ignore[no-untyped-def]
    """The class of the stop at the end of segment ``i``, planned from ``state``."""
    seg, nxt = segments[i], segments[i + 1]
    alpha = wrap(nxt.heading - seg.heading)
    room = p._corner_room(segments, i)
    gait = state.state if state.moving else (p.state_names.index(explanation.chosen.gait)
                                             if explanation.chosen.gait else -1)
    near = [t for t in (p._turns_near(gait, alpha) if gait >= 0 else [])
            if abs(wrap(t[2] - alpha)) <= p._turn_warp]
    if near and not any(turn_in_room(half, alpha, room) for _c, _to, _t, half, _k in near):
        return "room"
    fits = [t for t in near if turn_in_room(t[3], alpha, room)]
    if fits and not any(p._min_stop[to] <= nxt.length - half + 1e-6 or p._can_finish(to, segments, i + 1, half, 1)
                        for _c, to, _t, half, _k in fits):
        return "short leg after"
    if any(o.end_kind is EndKind.TURN and any(c.term is Term.WRONG_FOOT for c in o.terms)
           for o in explanation.options):
        return "wrong foot"
    if not state.moving and i == 0:
        return "short first leg"
    if not state.moving:
        return "after a stop"
    return "other"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("animset", type=Path)
    ap.add_argument("--level", type=Path, action="append", required=True)
    ap.add_argument("--scenarios", type=int, default=60)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--rows", action="store_true", help="print every stop, not only the table")
    a = ap.parse_args()
    tables = load_or_compile(a.animset)
    planner = Planner(tables)
    options = ProcessOptions.from_tables(tables)
    scenarios = build(["levels"], stances_of(tables), tables.state_names[tables.default_state], a.level,
                      a.scenarios, a.seed)
    counts: collections.Counter[str] = collections.Counter()
    judged = corners = 0
    for s in scenarios:
        result, replay = run_scenario(a.animset.stem, tables, s, keep=True)
        if not result.metrics or replay is None:
            continue
        judged += int(result.metrics["stops_where_path_goes_on"])
        corners += int(result.metrics["corners"])
        if not result.metrics["stops_where_path_goes_on"]:
            continue
        path, _area, _walkable, _disc, found = _path(s, options, tables)
        points = [(float(x), float(y)) for x, y in path.points]
        flags = list(path.flags)
        room = found.room if found is not None else None
        segments, state = planner.path_segments(points, flags, None, None, s.facing, room)
        for sp in replay.plan.segments:
            i = sp.segment
            if i + 1 < len(points) - 1 and sp.goal == EndKind.STOP and not flags[i + 1] & STOP_FLAGS:
                why = explain_segment(planner, state, segments, i)
                kind = classify(planner, state, segments, i, why)
                counts[kind] += 1
                if a.rows:
                    seg, nxt = segments[i], segments[i + 1]
                    print(f"{s.id} corner {i + 1}: {wrap(nxt.heading - seg.heading):+.1f} deg, legs "
                          f"{seg.length:.2f} / {nxt.length:.2f} m, room {planner._corner_room(segments, i):.2f} m: "
                          f"{kind} ({why.chosen.label})")
            state = sp.end
    print(f"| why ({a.animset.stem}; {len(scenarios)} scenarios, judged stops {judged} of {corners} corners) "
          f"| stops |\n|---|---|")
    for kind in CLASSES:
        print(f"| {kind} | {counts[kind]} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
