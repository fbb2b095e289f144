"""Rendering an evaluation: text, JSON (the documented shape), JUnit (a test case per scenario), HTML.

The HTML page is self-contained (inline SVG and CSS, nothing fetched): the summary, the failures,
the worst scenarios drawn (they are run again here, which gives the same frames), and the atlas.
"""

from __future__ import annotations

import json
from html import escape
from typing import Any
from xml.sax.saxutils import quoteattr

from ..findings import printable
from . import atlas as atlas_mod
from .evaluate import Evaluation
from .metrics import BY_NAME, METRIC_NAMES
from .run import kept_planner, run_scenario

KEY_METRICS = ("stops_where_path_goes_on", "corners", "failsafe_segments", "segments", "turn_warp_deg",
               "start_correction_deg", "root_warp_m", "root_warp_deg", "step_stretch", "duration_regret_s",
               "wrong_foot_entries", "clearance_violation_frames", "max_penetration_m", "ends_in_other_stance",
               "unrequested_stance_changes", "turns_in_place_before_start", "max_heading_rate_deg_per_s",
               "heading_rate_over_limit_frames", "heading_rate_limit_share",
               "speed_scale_limit_share", "playback_rate_limit_share", "foot_slide_cm_per_m",
               "final_position_error_m", "final_heading_error_deg", "foot_slide_after_ik_cm_per_m",
               "planning_us_per_segment")


def as_json(ev: Evaluation) -> dict[str, Any]:
    scenarios = []
    for r in ev.results:
        d: dict[str, Any] = {"id": r.id, "animset": r.animset, "corpus": r.corpus, "path": r.path,
                             "metrics": r.metrics, "failures": ev.marks.get((r.animset, r.id), [])}
        if r.error:
            d["error"] = r.error
        scenarios.append(d)
    return {"animsets": ev.animsets, "scenarios": scenarios, "summary": ev.summary,
            "thresholds": [t.as_dict() for t in ev.thresholds], "failures": [f.as_dict() for f in ev.failures],
            "atlas": {n: a.as_dict() for n, a in ev.atlases.items()}}


def render_json(ev: Evaluation) -> str:
    return json.dumps(as_json(ev), indent=1) + "\n"


def _names(ids: list[str], n: int = 6) -> str:
    return ", ".join(ids[:n]) + (f" and {len(ids) - n} more" if len(ids) > n else "")


def render_text(ev: Evaluation) -> str:
    lines: list[str] = []
    for name in ev.animsets:
        rs = [r for r in ev.results if r.animset == name]
        lines.append(f"{name}: {len(rs)} scenarios")
        lines.append(f"  {'metric':<32} {'p50':>10} {'p95':>10} {'max':>10} {'total':>10}")
        per = ev.summary.get(name, {})
        for metric in KEY_METRICS:
            s = per.get(metric)
            if s is None:
                continue
            flag = "  (zero by construction)" if BY_NAME[metric].by_construction else \
                ("  (timing)" if BY_NAME[metric].timing else "")
            lines.append(f"  {metric:<32} {s['p50']:>10.4g} {s['p95']:>10.4g} {s['max']:>10.4g} {s['total']:>10.4g}"
                         f"{flag}")
        fails = [f for f in ev.failures if f.animset == name]
        for f in fails:
            lines.append(f"  FAIL {f.metric}: {f.value:g} > {f.threshold:g} ({f.kind}: {f.detail}); "
                         f"{len(f.scenarios)} scenario(s): {_names(f.scenarios)}")
        for r in rs:
            if r.error:
                lines.append(f"  error {r.id}: {r.error}")
        if name in ev.atlases:
            lines += ["  " + x for x in atlas_mod.text(ev.atlases[name])]
        lines.append("")
    n = len(ev.failures)
    lines.append(f"{'FAIL' if n else 'ok'}: {len(ev.results)} scenarios on {len(ev.animsets)} set(s), "
                 f"{n} failure(s)")
    # Names come from the user's files (set, level, scenario ids, error messages): no line of the
    # report may hold a control character that starts a forged line or drives the terminal.
    return "\n".join(printable(line) for line in lines) + "\n"


def render_junit(ev: Evaluation) -> str:
    out = ['<?xml version="1.0" encoding="UTF-8"?>']
    total_fail = sum(1 for r in ev.results if ev.marks.get((r.animset, r.id)) or r.error)
    out.append(f'<testsuites name="locomo evaluate" tests="{len(ev.results)}" failures="{total_fail}">')
    for name in ev.animsets:
        rs = [r for r in ev.results if r.animset == name]
        fails = sum(1 for r in rs if ev.marks.get((name, r.id)) or r.error)
        out.append(f'  <testsuite name={quoteattr(name)} tests="{len(rs)}" failures="{fails}">')
        by_metric = {f.metric: f for f in ev.failures if f.animset == name}
        for r in rs:
            time_s = r.metrics.get("duration_s", 0.0)
            out.append(f'    <testcase classname={quoteattr(f"locomo.evaluate.{name}.{r.corpus}")} '
                       f'name={quoteattr(r.id)} time="{time_s:g}">')
            marks = ev.marks.get((name, r.id), [])
            if r.error:
                out.append(f"      <failure message={quoteattr('could not run: ' + r.error)}/>")
            elif marks:
                msg = "; ".join(f"{m} = {r.metrics.get(m, '-')} ({by_metric[m].detail})" if m in by_metric else m
                                for m in marks)
                out.append(f"      <failure message={quoteattr(msg)}/>")
            out.append("    </testcase>")
        out.append("  </testsuite>")
    out.append("</testsuites>")
    return "\n".join(out) + "\n"


def _draw(path: dict[str, Any], xs: list[float], ys: list[float], title: str, size: int = 300,
          hs: list[float] | None = None) -> str:
    """The planned path (grey), the executed track (orange) and the facing every tenth frame (ticks)."""
    import math

    pts = [tuple(p) for p in path["points"]]
    allx = [p[0] for p in pts] + xs
    ally = [p[1] for p in pts] + ys
    x0, x1, y0, y1 = min(allx) - 1, max(allx) + 1, min(ally) - 1, max(ally) + 1
    span = max(x1 - x0, y1 - y0, 1e-6)
    k = (size - 20) / span

    def tx(x: float, y: float) -> str:
        return f"{10 + (x - x0) * k:.1f},{size - 10 - (y - y0) * k:.1f}"

    planned = " ".join(tx(*p) for p in pts)
    track = " ".join(tx(x, y) for x, y in zip(xs[::2], ys[::2], strict=False))
    tick = max(0.25, span / 25)
    ticks = "".join(
        f'<line x1="{tx(x, y).split(",")[0]}" y1="{tx(x, y).split(",")[1]}" '
        f'x2="{tx(x + tick * math.cos(math.radians(h)), y + tick * math.sin(math.radians(h))).split(",")[0]}" '
        f'y2="{tx(x + tick * math.cos(math.radians(h)), y + tick * math.sin(math.radians(h))).split(",")[1]}" '
        f'stroke="#1565c0" stroke-width="1"/>'
        for x, y, h in zip(xs[::10], ys[::10], (hs or [])[::10], strict=False))
    return (f'<figure><svg xmlns="http://www.w3.org/2000/svg" width="{size}" height="{size}" '
            f'style="background:#fafafa;border:1px solid #ddd">'
            f'<polyline points="{planned}" fill="none" stroke="#9e9e9e" stroke-width="6" stroke-opacity="0.5"/>'
            f'<polyline points="{track}" fill="none" stroke="#ef6c00" stroke-width="1.5"/>{ticks}'
            + "".join(f'<circle cx="{tx(*p).split(",")[0]}" cy="{tx(*p).split(",")[1]}" r="3" fill="#616161"/>'
                      for p in pts)
            + f'</svg><figcaption>{escape(title)}</figcaption></figure>')


def worst(ev: Evaluation, name: str, n: int = 8) -> list[str]:
    """Per failure of a set, its worst scenario (the largest value of the failing metric; the first of
    equals), each once, at most ``n``."""
    by_id = {r.id: r for r in ev.results if r.animset == name}
    out: list[str] = []
    for f in ev.failures:
        if f.animset != name or not f.scenarios:
            continue
        pick = max(f.scenarios, key=lambda sid: (by_id[sid].metrics.get(f.metric, 0.0) if sid in by_id else 0.0,
                                                 -f.scenarios.index(sid)))
        if pick not in out:
            out.append(pick)
    return out[:n]


def render_html(ev: Evaluation) -> str:
    css = ("body{font-family:sans-serif;margin:2em;color:#222}table{border-collapse:collapse;margin:1em 0}"
           "td,th{border:1px solid #ccc;padding:2px 8px;text-align:right}th{background:#eee}"
           "td:first-child{text-align:left}.fail{color:#c62828;font-weight:bold}.ok{color:#2e7d32;font-weight:bold}"
           "figure{display:inline-block;margin:6px}figcaption{font-size:11px;max-width:300px}pre{background:#f5f5f5;"
           "padding:8px;font-size:12px}")
    parts = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>locomo evaluate</title><style>{css}</style>"
             "</head><body><h1>locomo evaluate</h1>"]
    verdict = "fail" if ev.failures else "ok"
    parts.append(f"<p class='{verdict}'>{verdict.upper()}: {len(ev.results)} scenarios on "
                 f"{len(ev.animsets)} set(s), {len(ev.failures)} failure(s)</p>")
    for name in ev.animsets:
        parts.append(f"<h2>{escape(name)}</h2><table><tr><th>metric</th><th>p50</th><th>p95</th><th>max</th>"
                     "<th>total</th><th>note</th></tr>")
        per = ev.summary.get(name, {})
        for metric in METRIC_NAMES:
            s = per.get(metric)
            if s is None:
                continue
            m = BY_NAME[metric]
            note = "zero by construction" if m.by_construction else ("timing" if m.timing else "")
            parts.append(f"<tr><td title='{escape(m.summary)}'>{metric}</td><td>{s['p50']:.4g}</td>"
                         f"<td>{s['p95']:.4g}</td><td>{s['max']:.4g}</td><td>{s['total']:.4g}</td><td>{note}</td></tr>")
        parts.append("</table>")
        fails = [f for f in ev.failures if f.animset == name]
        if fails:
            parts.append("<h3>failures</h3><ul>")
            for f in fails:
                parts.append(f"<li class='fail'>{escape(f.metric)}: {f.value:g} &gt; {f.threshold:g} "
                             f"({escape(f.kind)}: {escape(f.detail)}); {len(f.scenarios)} scenario(s): "
                             f"{escape(_names(f.scenarios, 12))}</li>")
            parts.append("</ul>")
        picks = worst(ev, name)
        if picks:
            parts.append("<h3>worst scenarios</h3>")
            tables = ev.tables[name]
            by_id = {s.id: s for s in ev.scenarios}
            for sid in picks:
                res, sim = run_scenario(name, tables, by_id[sid], keep=True)
                frames = sim.frames if sim is not None else []  # type: ignore[attr-defined]
                marks = ev.marks.get((name, sid), [])
                judged = next(r for r in ev.results if r.animset == name and r.id == sid)
                title = f"{sid}: " + ", ".join(f"{m} {judged.metrics.get(m, '-')}" for m in marks)
                parts.append(_draw(res.path, [f.x for f in frames], [f.y for f in frames], title,
                                   hs=[f.heading for f in frames]))
        if name in ev.atlases:
            a = ev.atlases[name]
            parts.append("<h3>coverage atlas</h3>" + atlas_mod.svg(a))
            parts.append("<pre>" + escape("\n".join(atlas_mod.text(a))) + "</pre>")
    parts.append("</body></html>")
    return "".join(parts) + "\n"


RENDERERS = {"text": render_text, "json": render_json, "junit": render_junit, "html": render_html}

__all__ = ["RENDERERS", "as_json", "render_html", "render_json", "render_junit", "render_text", "worst"]


def _explanations(tables: Any, sc: Any, replay: Any) -> list[Any]:
    """Why each segment of a replayed scenario's plan won (``planning.explain``), for its page."""
    from ..planning.explain import explain_plan

    points = [(float(p[0]), float(p[1])) for p in replay.path.points]
    st = tables.state_index(sc.start_stance, "stance") if sc.start_stance else None
    plan, why = explain_plan(kept_planner(tables), points, list(replay.path.flags), start_state=st, facing=sc.facing,
                             room=replay.room)
    assert [sp.cost for sp in plan.segments] == [sp.cost for sp in replay.plan.segments], "the scenario's plan"
    return why


def view_document(ev: Evaluation, n: int = 8) -> dict[str, Any]:
    """The evaluation as a viewer page (``toolkit.view``): per set, each failure's worst scenario as a
    simulation page with its timeline (run again here: the same frames), the set's failures as the
    page's summary."""
    from ..navigation.plot import Floor
    from ..view import evaluate_document, scenario, simulation_document

    entries = []
    summary: dict[str, Any] = {}
    by_id = {s.id: s for s in ev.scenarios}
    for name in ev.animsets:
        fails = [f for f in ev.failures if f.animset == name]
        summary[name] = "; ".join(f"{f.metric} {f.value:g} > {f.threshold:g}" for f in fails) or "ok"
        for sid in worst(ev, name, n):
            res, replay = run_scenario(name, ev.tables[name], by_id[sid], keep=True)
            if replay is None:
                continue
            judged = next(r for r in ev.results if r.animset == name and r.id == sid)
            marks = ev.marks.get((name, sid), [])
            why = _explanations(ev.tables[name], by_id[sid], replay)
            floor = Floor.of(replay.route) if replay.route is not None else replay.level
            doc = simulation_document(ev.tables[name], floor, replay.path.points, replay.path.flags,
                                      replay.path.corridor, replay.plan, replay.sim, f"{name}: {sid}",
                                      explanations=why)
            entries.append(scenario(f"{name}: {sid}", {m: judged.metrics.get(m) for m in marks}, doc))
    return evaluate_document(entries, f"locomo evaluate: {len(ev.results)} scenarios, {len(ev.failures)} failure(s)",
                             summary)
