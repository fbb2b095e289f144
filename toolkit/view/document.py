"""The data a page shows: plain JSON-able dicts built from the library's own results.

One *view document* per page. Builders take what the stages return (``Level``, ``ProcessedPath``,
``Plan``, ``Simulation``, ``CrowdResult``, ``Tables``) and keep only what the page draws, in plan
metres, rounded, with per-frame values as columns (a 60 s simulation is a few hundred kB). The level
may be ``None`` (a scenario that kept only its path): the page then frames the paths.

The document (``version`` 1); every key is always present unless marked optional:

- ``kind``: ``"plan"`` | ``"simulation"`` | ``"crowd"`` | ``"evaluate"``; ``title``: str;
  ``palette``: ``{"colours": {name: colour}, "events": {event: colour}}`` (the pictures' colours);
  ``summary``: ``{name: number | str}`` shown in the header (the metrics);
- ``level``: ``{"polygons": [[x, y, x, y, ...], ...], "flags": {poly: [flag, ...]}, "corridor": [poly],
  "corridor_polygons": [[x, y, ...]], "limit": [[x0, y0, x1, y1]], "limit_radius": m,
  "bounds": [x0, y0, x1, y1], "flip_y": bool, "axis_names": [x name, y name] (``"x"``, ``"y"`` or ``"z"``),
  "axes": [x label, y label]}`` (labels for people: ``"x (m)"``). ``polygons`` are the level as loaded
  (``navigation.plot.Floor``); ``corridor`` indexes the level searched (shrunk by the clearance and corner
  margin) and ``corridor_polygons`` are those polygons, the ones the page tints; ``limit`` the segments of
  the centre's limit (the level at the character's radius ``limit_radius``; ``[]`` and 0 with none);
- ``path`` (plan, simulation): ``{"planned": [[x, y]], "flags": [[flag]], "funnel": [[x, y]],
  "replanned": [[x, y]]}`` (``replanned``: the path the executor followed after re-plans, else ``[]``);
- ``timeline`` (plan, simulation): ``{"source": "planned" | "simulated", "duration": s, "body_radius": m,
  "frames": {"t", "x", "y", "heading", "speed_scale", "playback_rate", "left", "right", "action"}``
  (columns of equal length; ``left``/``right`` 1 while planted, ``[]`` when unknown; ``action`` indexes
  ``actions``), ``"actions": [ActionDoc]``, ``"segments": [SegmentDoc]``, ``"events": [{"t", "event",
  "text", ...}]``, ``"foot_marks": [{"t", "foot", "what"}]``, ``"obstacles": [[x, y, r]]``,
  ``"roles": {role: colour}``, ``"role_labels": {role: text colour}``};
  - ``ActionDoc``: the ``Action`` fields (``kind``, ``clip``, ``start``, ``end``, ``heading_in``,
    ``heading_out``, ``trigger_at``, ``speed_scale``, ``playback_rate``, ``duration``, ``segment``,
    ``foot``, ``note``, ``end_kind``, ``turn_warp_deg``, ``start_correction_deg``, ``step_stretch``) and
    ``index``, ``t0``, ``t1``, ``role``, ``origin`` (``"plan"``, ``"re-plan"``: from a stack made while
    simulating, ``"executor"``: an evasive clip the executor inserted), ``limits`` (``{"gait", "speed_scale": [lo, hi],
    "playback_rate": [lo, hi], "rate_change_per_s"}`` or ``None``), ``warp`` (simulation: ``{"m", "deg"}``
    the executor blended out over the clip, measured from the frames; else ``None``);
  - ``SegmentDoc``: one run of consecutive actions of a segment: ``{"segment", "generation", "goal",
    "cost", "warnings", "actions": [index], "choice"}`` (``generation``: how many re-plans came before);
    ``choice`` is why this stack won, as ``planning.explain`` says (``SegmentExplanation.as_dict``:
    ``{"option": words, "cost", "rank", "terms": {term: value}, "lookahead": {term: value},
    "detail": {term: "WEIGHT x amount"}, "runner_up": the same keys | None, "options": count,
    "not_offered": [reason]}``, the terms the planner recorded while adding the cost up), or
    ``{"cost": total, "terms": None, "runner_up": None}`` when the page was built without the
    explanations, ``None`` for stacks made by a re-plan (the executor keeps none of their ``SegmentPlan``);
- ``crowd`` (crowd): ``{"frames", "dt", "stride", "agents": [{"id", "colour", "track": [x, y, x, y, ...],
  "start", "end", "distance_m"}], "track_key": legend text (says when colours repeat),
  "planning_ms": [ms per frame], "budget_ms": ms | None, "budget_units": u | None}``
  (``track`` holds every ``stride``-th frame, so that a page stays under its size budget);
- ``scenarios`` (evaluate): ``[{"name", "summary": {metric: value}, "document": a plan or simulation
  document}]``, worst first.

``scenario`` builds one entry of ``scenarios``; ``evaluate_document`` the evaluate page's document.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ..compile.tables import Tables
from ..execution.executor import BODY_RADIUS, Obstacle, Simulation
from ..kinds import ActionKind
from ..navigation.level import Level
from ..navigation.plot import Floor, floor_of, frame_bounds, ground_axes
from ..navigation.walls import walls
from ..planning.explain import SegmentExplanation
from ..planning.model import Action, Plan, wrap
from .palette import agent_colour, agent_key
from .roles import COLOURS, EVENT_COLOURS, LABEL_COLOURS, PALETTE, gait_of, role

VERSION = 1
PLAN_DT = 1.0 / 30.0
"""Frame step of a plan's timeline (a plan has no frames of its own; the page interpolates)."""
MAX_CROWD_POINTS = 400_000
"""Agent positions kept on a crowd page at most (2 numbers each): about 4.5 MB of JSON."""

Doc = dict[str, Any]


def _r(v: float, digits: int = 3) -> float:
    out = round(float(v), digits) + 0.0  # no "-0.0"
    return out if math.isfinite(out) else 0.0


def _pt(p: Sequence[float]) -> list[float]:
    return [_r(p[0]), _r(p[1])]


def _palette() -> Doc:
    return {"colours": dict(PALETTE), "events": dict(EVENT_COLOURS)}


def level_document(level: Level | Floor | None, corridor: Sequence[int] = (),
                   focus: Sequence[Sequence[float]] = ()) -> Doc:
    """The level as the page draws it: walkable polygons (flat x, y lists), flags, the corridor, the
    centre's limit. ``level`` a Level or a ``navigation.plot.Floor`` (the level as loaded, the corridor
    on the level searched, the limit at the radius), as the pictures draw it.

    Framed as the pictures are (``navigation.plot.frame_bounds``: a polyline's level, or none, a
    scenario that kept only its path, frames ``focus``, the paths). Without a level nothing is
    walkable-drawn.
    """
    floor = floor_of(level) if level is not None else None
    shown = floor.level if floor is not None else None
    x0, y0, x1, y1 = frame_bounds(shown, [(float(p[0]), float(p[1])) for p in focus])
    names = ground_axes(shown)
    out: Doc = {"polygons": [], "flags": {}, "corridor": [], "corridor_polygons": [], "limit": [],
                "limit_radius": 0.0, "bounds": [_r(x0), _r(y0), _r(x1), _r(y1)],
                "flip_y": False, "axis_names": list(names), "axes": [f"{n} (m)" for n in names]}
    if floor is None:
        return out
    lv, chosen = floor.level, sorted(set(int(c) for c in corridor))
    limit = floor.limit()
    out.update(polygons=[[_r(v) for p in lv.polygon(i) for v in p] for i in range(len(lv.polys))],
               flags={str(i): sorted(f) for i, f in enumerate(lv.flags) if f}, corridor=chosen,
               corridor_polygons=[[_r(v) for p in floor.searched.polygon(i) for v in p] for i in chosen],
               limit=[] if limit is None else [[_r(float(v)) for v in w.ravel()] for w in walls(limit)],
               limit_radius=floor.radius if limit is not None else 0.0, flip_y=lv.kind == "grid")
    return out


def _limits(action: Action, tables: Tables) -> Doc | None:
    gait = gait_of(action, tables)
    if gait is None:
        return None
    st = tables.states
    return {"gait": tables.state_names[gait],
            "speed_scale": [_r(x, 4) for x in st["speed_scale"][gait]],
            "playback_rate": [_r(x, 4) for x in st["playback_rate"][gait]],
            "rate_change_per_s": _r(st["rate_change_per_s"][gait], 4)}


def _action(index: int, a: Action, tables: Tables, t0: float, t1: float, warp: Doc | None = None) -> Doc:
    return {
        "index": index, "kind": str(a.kind), "clip": a.clip, "role": str(role(a, tables)),
        "start": _pt(a.start), "end": _pt(a.end), "heading_in": _r(a.heading_in, 2),
        "heading_out": _r(a.heading_out, 2), "trigger_at": _r(a.trigger_at, 4),
        "speed_scale": _r(a.speed_scale, 4), "playback_rate": _r(a.playback_rate, 4),
        "duration": _r(a.duration, 4), "segment": a.segment, "foot": a.foot, "note": a.note,
        "end_kind": None if a.end_kind is None else str(a.end_kind),
        "turn_warp_deg": _r(a.turn_warp_deg, 3), "start_correction_deg": _r(a.start_correction_deg, 3),
        "step_stretch": _r(a.step_stretch, 4),
        "t0": _r(t0, 4), "t1": _r(t1, 4), "limits": _limits(a, tables), "warp": warp, "origin": "plan",
    }


def _segments(plan: Plan, actions: Sequence[Doc], replans: Sequence[float] = (),
              explanations: Sequence[SegmentExplanation] | None = None) -> list[Doc]:
    """Runs of consecutive actions of one segment, each with what the planner said about it.

    Before the first re-plan the actions are the plan's, and its ``SegmentPlan`` says how the segment
    ends and what the stack cost. After a re-plan, segment numbers restart on the new path and the
    executor keeps no ``SegmentPlan`` of the new stacks: the goal is then the end kind of the run's
    last clip, when the planner filled it in (else ``None``), and the cost is unknown (``None``).
    """
    by_index = {sp.segment: sp for sp in plan.segments}
    why = {e.segment: e.as_dict() for e in explanations or ()}
    cuts = sorted(replans)
    out: list[Doc] = []
    for a in actions:
        if a["origin"] == "executor":
            continue
        generation = sum(1 for c in cuts if a["t0"] >= c - 1e-6)
        if out and out[-1]["segment"] == a["segment"] and out[-1]["generation"] == generation:
            out[-1]["actions"].append(a["index"])
            if a["end_kind"] is not None and generation:
                out[-1]["goal"] = a["end_kind"]
            continue
        sp = by_index.get(a["segment"]) if generation == 0 else None
        if sp is not None:
            run = {"segment": sp.segment, "generation": 0, "goal": str(sp.goal), "cost": _r(sp.cost, 4),
                   "warnings": list(sp.warnings), "actions": [a["index"]],
                   "choice": why.get(sp.segment) or {"cost": _r(sp.cost, 4), "terms": None, "runner_up": None}}
        else:
            run = {"segment": a["segment"], "generation": generation, "goal": a["end_kind"], "cost": None,
                   "warnings": [], "actions": [a["index"]], "choice": None}
        out.append(run)
    return out


def _foot_marks(actions: Sequence[Doc]) -> list[Doc]:
    """What the plan says about the feet: a posttransfer starts on its foot, a start leaves on its foot."""
    marks = []
    for a in actions:
        if a["foot"] is None:
            continue
        if a["kind"] == ActionKind.POSTTRANSFER:
            marks.append({"t": a["t0"], "foot": a["foot"], "what": f"{a['clip']} starts on the {a['foot']} foot"})
        elif a["kind"] == ActionKind.PRETRANSFER:
            marks.append({"t": a["t1"], "foot": a["foot"], "what": f"{a['clip']} leaves on the {a['foot']} foot"})
    return marks


def _path_doc(points: Sequence[Sequence[float]], flags: Sequence[frozenset[str]], funnel: Sequence[Sequence[float]],
              replanned: Sequence[Sequence[float]] = ()) -> Doc:
    return {"planned": [_pt(p) for p in points], "flags": [sorted(f) for f in flags],
            "funnel": [_pt(p) for p in funnel], "replanned": [_pt(p) for p in replanned]}


def plan_document(tables: Tables, level: Level | Floor | None, points: Sequence[Sequence[float]],
                  flags: Sequence[frozenset[str]], corridor: Sequence[int], plan: Plan, title: str,
                  funnel: Sequence[Sequence[float]] = (),
                  explanations: Sequence[SegmentExplanation] | None = None) -> Doc:
    """A plan's page: its actions laid end to end at their planned durations; ``explanations``
    (``planning.explain``, one per segment) say why each segment's stack won.

    The character is placed by interpolating each action from its start to its end (heading from
    ``heading_in`` to ``heading_out``): the plan's schedule, not a simulation (``timeline.source``
    says so on the page). Feet: only what the plan fixes (the foot each stop or turn starts on).
    """
    t = 0.0
    actions = []
    for i, a in enumerate(plan.actions):
        actions.append(_action(i, a, tables, t, t + a.duration))
        t += a.duration
    cols: dict[str, list[float]] = {k: [] for k in ("t", "x", "y", "heading", "speed_scale", "playback_rate",
                                                    "action")}
    n = max(1, int(math.ceil(t / PLAN_DT)))
    k = 0
    for step in range(n + 1):
        now = min(t, step * PLAN_DT)
        while k + 1 < len(actions) and now > actions[k]["t1"]:
            k += 1
        if not plan.actions:
            break
        a, d = plan.actions[k], actions[k]
        u = 0.0 if d["t1"] <= d["t0"] else min(1.0, max(0.0, (now - d["t0"]) / (d["t1"] - d["t0"])))
        cols["t"].append(_r(now, 4))
        cols["x"].append(_r(a.start[0] + (a.end[0] - a.start[0]) * u))
        cols["y"].append(_r(a.start[1] + (a.end[1] - a.start[1]) * u))
        cols["heading"].append(_r(wrap(a.heading_in + wrap(a.heading_out - a.heading_in) * u), 1))
        cols["speed_scale"].append(_r(a.speed_scale, 4))
        cols["playback_rate"].append(_r(a.playback_rate, 4))
        cols["action"].append(k)
    frames: Doc = dict(cols)
    frames["left"], frames["right"] = [], []
    events = [{"t": d["t0"], "event": "failsafe", "text": f"fail-safe {d['clip']}"} for d in actions
              if d["kind"] == ActionKind.FAILSAFE]
    events += [{"t": 0.0, "event": "warning", "text": w} for w in plan.warnings]
    return {
        "version": VERSION, "kind": "plan", "title": title, "palette": _palette(),
        "summary": {"actions": len(plan.actions), "duration_s": _r(plan.duration, 3),
                    "path_m": _r(sum(math.dist(p, q) for p, q in zip(points, points[1:], strict=False)), 3),
                    "warnings": len(plan.warnings)},
        "level": level_document(level, corridor, [*points, *funnel]),
        "path": _path_doc(points, flags, funnel),
        "timeline": {"source": "planned", "duration": _r(t, 4), "body_radius": BODY_RADIUS, "frames": frames,
                     "actions": actions, "segments": _segments(plan, actions, (), explanations), "events": events,
                     "foot_marks": _foot_marks(actions), "obstacles": [],
                     "roles": {str(k): v for k, v in COLOURS.items()},
                     "role_labels": {str(k): v for k, v in LABEL_COLOURS.items()}},
    }


def simulation_document(tables: Tables, level: Level | Floor | None, points: Sequence[Sequence[float]],
                        flags: Sequence[frozenset[str]], corridor: Sequence[int], plan: Plan, sim: Simulation,
                        title: str, funnel: Sequence[Sequence[float]] = (), obstacles: Sequence[Obstacle] = (),
                        start: tuple[float, float] | None = None, start_heading: float | None = None,
                        dt: float | None = None, explanations: Sequence[SegmentExplanation] | None = None) -> Doc:
    """A simulation's page: every frame the executor played, the actions it played, its events;
    ``explanations`` say why each of the plan's segment stacks won (``plan_document``).

    ``start`` and ``start_heading``: where the run began when not on the plan's first action (as given
    to ``Executor.run``); the first clip's warp is measured from there. ``dt``: the frame time the
    simulation ran at (default: read from the frames).
    """
    if dt is None:
        dt = sim.frames[1].t - sim.frames[0].t if len(sim.frames) > 1 else (sim.frames[0].t if sim.frames else 1 / 60)
    owner = [f.action for f in sim.frames]  # the executor stamps each frame with the action it plays
    spans: dict[int, list[int]] = {}
    for i, k in enumerate(owner):
        if k >= 0:
            spans.setdefault(k, [i, i])[1] = i
    actions = []
    for k, a in enumerate(sim.actions):
        if k in spans:
            first, last = spans[k]
            t0, t1 = sim.frames[first].t - dt, sim.frames[last].t
            before = sim.frames[first - 1] if first > 0 else None
        else:  # played no frame: at the time the next action starts
            nxt = next((spans[j][0] for j in range(k + 1, len(sim.actions)) if j in spans), None)
            t0 = t1 = sim.frames[nxt].t - dt if nxt is not None else (sim.frames[-1].t if sim.frames else 0.0)
            before = None
        warp = None
        if a.kind != ActionKind.TRANSFER:
            if before is not None:
                pos, heading = (before.x, before.y), before.heading
            elif k == 0:
                pos = start if start is not None else a.start
                heading = start_heading if start_heading is not None else a.heading_in
            else:
                pos, heading = a.start, a.heading_in
            warp = {"m": _r(math.dist(pos, a.start), 4), "deg": _r(abs(wrap(heading - a.heading_in)), 2)}
        actions.append(_action(k, a, tables, max(0.0, t0), t1, warp))
    # The evasive clips the executor inserts when an obstacle is hit: the event names the clip, at the
    # time its first frame plays. Actions after a re-plan come from the new stacks.
    replans = [float(e["t"]) for e in sim.events if e.get("event") == "replan"]  # type: ignore[arg-type]
    for d in actions:
        if any(d["t0"] >= c - 1e-6 for c in replans):
            d["origin"] = "re-plan"
    for e in sim.events:
        if e.get("event") == "obstacle_hit" and e.get("evasive_clip"):
            t = float(e["t"])  # type: ignore[arg-type]
            hit = [d for d in actions if d["clip"] == e["evasive_clip"] and abs(d["t0"] - t) <= 1.5 * dt]
            if hit:
                hit[0]["origin"] = "executor"
    fr = sim.frames
    frames = {
        "t": [_r(f.t, 4) for f in fr], "x": [_r(f.x) for f in fr], "y": [_r(f.y) for f in fr],
        "heading": [_r(f.heading, 1) for f in fr], "speed_scale": [_r(f.speed_scale, 4) for f in fr],
        "playback_rate": [_r(f.playback_rate, 4) for f in fr], "left": [int(f.left) for f in fr],
        "right": [int(f.right) for f in fr], "action": owner,
    }
    events: list[Doc] = []
    for e in sim.events:
        extra = {k: v for k, v in e.items() if k not in ("t", "event")}
        events.append({"t": _r(float(e["t"]), 4), "event": str(e["event"]),  # type: ignore[arg-type]
                       "text": str(e["event"]).replace("_", " ") + (
                           " (" + ", ".join(f"{k} {v}" for k, v in extra.items()) + ")" if extra else ""),
                       **extra})
    events += [{"t": d["t0"], "event": "failsafe", "text": f"fail-safe {d['clip']}"} for d in actions
               if d["kind"] == ActionKind.FAILSAFE]
    events.sort(key=lambda e: float(e["t"]))
    summary: Doc = {k: v for k, v in sim.metrics.items()}
    replanned = sim.path if [tuple(p) for p in sim.path] != [tuple(p) for p in points] else []
    return {
        "version": VERSION, "kind": "simulation", "title": title, "palette": _palette(), "summary": summary,
        "level": level_document(level, corridor, [*points, *replanned, *((f.x, f.y) for f in fr)]),
        "path": _path_doc(points, flags, funnel, replanned),
        "timeline": {"source": "simulated", "duration": _r(fr[-1].t if fr else 0.0, 4), "body_radius": BODY_RADIUS,
                     "frames": frames, "actions": actions,
                     "segments": _segments(plan, actions, replans, explanations),
                     "events": events, "foot_marks": _foot_marks(actions),
                     "obstacles": [[_r(o.x), _r(o.y), _r(o.r)] for o in obstacles],
                     "roles": {str(k): v for k, v in COLOURS.items()},
                     "role_labels": {str(k): v for k, v in LABEL_COLOURS.items()}},
    }


def crowd_document(level: Level, positions: Sequence[Sequence[tuple[float, float]]], planning_ms: Sequence[float],
                   metrics: Mapping[str, Any], title: str, budget_ms: float | None = None,
                   budget_units: float | None = None, dt: float = 1.0 / 60.0) -> Doc:
    """A crowd's page: every agent's track (``positions[frame][agent]``), planning ms per frame."""
    frames = len(positions)
    agents = len(positions[0]) if positions else 0
    stride = max(1, math.ceil(frames * agents / MAX_CROWD_POINTS)) if agents else 1
    kept = list(range(0, frames, stride))
    if kept and kept[-1] != frames - 1:
        kept.append(frames - 1)
    out = []
    for k in range(agents):
        track = [positions[f][k] for f in range(frames)]
        distance = sum(math.dist(p, q) for p, q in zip(track, track[1:], strict=False))
        out.append({"id": k, "colour": agent_colour(k), "track": [_r(v, 2) for f in kept for v in positions[f][k]],
                    "start": _pt(track[0]), "end": _pt(track[-1]), "distance_m": _r(distance, 2)})
    return {
        "version": VERSION, "kind": "crowd", "title": title, "palette": _palette(),
        "summary": {k: v for k, v in metrics.items()},
        "level": level_document(level),
        "crowd": {"frames": frames, "dt": dt, "stride": stride, "kept": kept, "agents": out,
                  "track_key": agent_key(agents),
                  "planning_ms": [_r(v, 4) for v in planning_ms], "budget_ms": budget_ms,
                  "budget_units": budget_units},
    }


@dataclass(frozen=True, slots=True)
class Scenario:
    """One scenario on an evaluate page: its name, the figures that rank it, its own page's document."""

    name: str
    summary: Mapping[str, Any]
    document: Doc


def scenario(name: str, summary: Mapping[str, Any], document: Doc) -> Scenario:
    """An entry of an evaluate page; ``document`` comes from ``plan_document`` or ``simulation_document``."""
    if document.get("kind") not in ("plan", "simulation"):
        raise ValueError(f"scenario {name!r}: a scenario opens a plan or simulation document, "
                         f"not {document.get('kind')!r}")
    return Scenario(name, dict(summary), document)


def evaluate_document(scenarios: Sequence[Scenario], title: str, summary: Mapping[str, Any] | None = None) -> Doc:
    """An evaluate page: the scenarios in the order given (worst first), each openable."""
    return {
        "version": VERSION, "kind": "evaluate", "title": title, "palette": _palette(), "summary": dict(summary or {}),
        "scenarios": [{"name": s.name, "summary": dict(s.summary), "document": s.document} for s in scenarios],
    }
