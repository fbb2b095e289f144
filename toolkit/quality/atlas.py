"""The coverage atlas: which clips serve which distances, facings and corners, and the shot list.

Built from the ``straight`` and ``corners`` sweeps of one set. Each distance (facing along the path)
and each corner angle on either side gets a class — how the set serves it — and the clips that did;
gaps (fail-safes, stops where the path goes on, turning clips warped past the limit, distances that
take longer than slightly longer ones, ending in another stance, turns in place before a start) are
merged into ranges, each with the clip that would close it. ``svg`` draws it (self-contained).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from html import escape

from .corpora import STRAIGHT_FACINGS
from .run import ScenarioResult

TURN_WARP_LIMIT_DEG = 10.0
REGRET_LIMIT_S = 0.25
COLOURS = {"turn": "#2e7d32", "warped turn": "#f9a825", "passed": "#1565c0", "stop": "#c62828",
           "fail-safe": "#6a1b9a", "step": "#00838f", "start-stop": "#66bb6a", "slow": "#8d6e63",
           "other stance": "#ef6c00", "error": "#000000"}


@dataclass
class Cell:
    key: float
    cls: str
    clips: list[str]
    value: float = 0.0


@dataclass
class Gap:
    what: str
    lo: float
    hi: float
    suggestion: str


@dataclass
class Atlas:
    animset: str
    distances: list[Cell] = field(default_factory=list)
    corners: dict[str, list[Cell]] = field(default_factory=dict)
    facings: list[Cell] = field(default_factory=list)
    gaps: list[Gap] = field(default_factory=list)

    def as_dict(self) -> dict[str, object]:
        return {"animset": self.animset,
                "distances": [{"distance_m": c.key, "class": c.cls, "clips": c.clips} for c in self.distances],
                "corners": {side: [{"angle_deg": c.key, "class": c.cls, "clips": c.clips, "turn_warp_deg": c.value}
                                   for c in cells] for side, cells in self.corners.items()},
                "facings": [{"facing_deg": c.key, "class": c.cls, "clips": c.clips} for c in self.facings],
                "gaps": [{"what": g.what, "from": g.lo, "to": g.hi, "suggestion": g.suggestion} for g in self.gaps]}


def _moves(r: ScenarioResult) -> list[str]:
    return [c.split(":", 1)[1] for c in r.clips if not c.startswith("transfer:")]


def _distance_class(r: ScenarioResult) -> str:
    m = r.metrics
    if r.error:
        return "error"
    if m.get("failsafe_clips", 0) > 0:
        return "fail-safe"
    if m.get("ends_in_other_stance", 0) > 0:
        return "other stance"
    if m.get("duration_regret_s", 0.0) > REGRET_LIMIT_S:
        return "slow"
    if any(c.startswith("pretransfer:") for c in r.clips):
        return "start-stop"
    return "step"


def _corner_class(r: ScenarioResult) -> str:
    m = r.metrics
    if r.error:
        return "error"
    if m.get("failsafe_clips", 0) > 0:
        return "fail-safe"
    if m.get("stops_where_path_goes_on", 0) > 0:
        return "stop"
    if m.get("turn_warp_deg", 0.0) > TURN_WARP_LIMIT_DEG:
        return "warped turn"
    return "turn" if _corner_clips(r) else "passed"


def _corner_clips(r: ScenarioResult) -> list[str]:
    """The clips played at the corner: once the character has started (after its first start clip:
    an in-place turn before it faces the first leg, not the corner), every posttransfer but the
    final stop, and clips in place."""
    kinds = [c.split(":", 1)[0] for c in r.clips]
    begin = kinds.index("pretransfer") + 1 if "pretransfer" in kinds else 0
    return [c.split(":", 1)[1] for c, k in zip(r.clips[begin:-1], kinds[begin:-1], strict=True)
            if k in ("posttransfer", "extra", "failsafe")]


def _ranges(cells: Sequence[Cell], bad: set[str]) -> list[tuple[float, float, str]]:
    out: list[tuple[float, float, str]] = []
    for c in cells:
        if c.cls not in bad:
            continue
        if out and out[-1][2] == c.cls and _adjacent(cells, out[-1][1], c.key):
            out[-1] = (out[-1][0], c.key, c.cls)
        else:
            out.append((c.key, c.key, c.cls))
    return out


def _adjacent(cells: Sequence[Cell], a: float, b: float) -> bool:
    keys = [c.key for c in cells]
    return a in keys and b in keys and keys.index(b) == keys.index(a) + 1


def build_atlas(animset: str, results: Sequence[ScenarioResult]) -> Atlas:
    atlas = Atlas(animset)
    rs = [r for r in results if r.animset == animset]
    straight = [r for r in rs if r.corpus == "straight"]
    for r in straight:
        _, dist, facing = r.id.split("/")
        if float(facing[2:]) == 0:
            atlas.distances.append(Cell(float(dist[2:]), _distance_class(r), _moves(r)))
    gait = _main_gait(straight + [r for r in rs if r.corpus == "corners"])
    for lo, hi, cls in _ranges(atlas.distances, {"fail-safe", "slow", "other stance", "error"}):
        span = f"{lo:g}-{hi:g} m" if hi > lo else f"{lo:g} m"
        if cls == "fail-safe":
            s = f"add a step (direct transition) of about {(lo + hi) / 2:.2g} m" if hi <= 1.5 else \
                f"add a short start and stop that fit {lo:g} m"
        elif cls == "slow":
            s = f"add a quicker start and stop for {span} (they take over {REGRET_LIMIT_S:g} s longer than " \
                "a slightly longer distance)"
        elif cls == "other stance":
            s = f"add a standing step or start and stop for {span} (today it changes stance and stays there)"
        else:
            s = f"{span}: scenarios failed to run; see their errors"
        atlas.gaps.append(Gap(f"distance {span}: {cls}", lo, hi, s))
    # Facings: the start needed to go off at each offset (at the longest distance, where starts are used).
    for f in STRAIGHT_FACINGS:
        pick = [r for r in straight if r.id.endswith(f"/f={f:g}")]
        if not pick:
            continue
        r = pick[-1]
        cls = "turn in place" if r.metrics.get("turns_in_place_before_start", 0) > 0 else "start"
        atlas.facings.append(Cell(float(f), cls, _moves(r)))
        if cls == "turn in place":
            g = r.gaits[0] if r.gaits else gait
            atlas.gaps.append(Gap(f"facing {f:+g} deg: turns in place first", f, f,
                                  f"add a start at {-f:+g} degrees into {g}"))
    for side in ("L", "R"):
        cells = []
        for r in rs:
            if r.corpus == "corners" and r.id.endswith("/" + side):
                angle = float(r.id.split("/")[1][2:])
                cells.append(Cell(angle, _corner_class(r), _corner_clips(r) or _moves(r),
                                  float(r.metrics.get("turn_warp_deg", 0.0))))
        cells.sort(key=lambda c: c.key)
        if not cells:
            continue
        atlas.corners[side] = cells
        sign = 1 if side == "L" else -1
        for lo, hi, cls in _ranges(cells, {"stop", "fail-safe", "warped turn", "error"}):
            mid = 5 * round((lo + hi) / 2 / 5)
            span = f"{sign * lo:+g} to {sign * hi:+g} deg" if hi > lo else f"{sign * lo:+g} deg"
            atlas.gaps.append(Gap(f"corners {span}: {cls}", sign * lo, sign * hi,
                                  f"add a {gait} turn near {sign * mid:+d} degrees"))
    return atlas


def _main_gait(rs: Sequence[ScenarioResult]) -> str:
    count: dict[str, int] = {}
    for r in rs:
        for g in r.gaits:
            count[g] = count.get(g, 0) + 1
    return max(count, key=lambda g: (count[g], g)) if count else "moving"


def text(atlas: Atlas) -> list[str]:
    lines = [f"coverage atlas of {atlas.animset}"]
    groups: list[tuple[float, float, str, str]] = []
    for c in atlas.distances:
        sig = ", ".join(dict.fromkeys(c.clips))
        if groups and groups[-1][2] == c.cls and groups[-1][3] == sig:
            groups[-1] = (groups[-1][0], c.key, c.cls, sig)
        else:
            groups.append((c.key, c.key, c.cls, sig))
    if groups:
        lines.append("  distances (facing along the path):")
    for lo, hi, cls, sig in groups:
        span = f"{lo:g}-{hi:g} m" if hi > lo else f"{lo:g} m"
        lines.append(f"    {span:<14} {cls:<13} {sig}")
    if atlas.facings:
        lines.append("  facings (start turned away from the path):")
        for c in atlas.facings:
            lines.append(f"    {c.key:+5g} deg     {c.cls:<13} {', '.join(dict.fromkeys(c.clips))}")
    for side, cells in atlas.corners.items():
        lines.append(f"  corners to the {'left' if side == 'L' else 'right'}:")
        groups2: list[tuple[float, float, str, str]] = []
        for c in cells:
            sig = ", ".join(dict.fromkeys(c.clips))
            if groups2 and groups2[-1][2] == c.cls and groups2[-1][3] == sig:
                groups2[-1] = (groups2[-1][0], c.key, c.cls, sig)
            else:
                groups2.append((c.key, c.key, c.cls, sig))
        for lo, hi, cls, sig in groups2:
            span = f"{lo:g}-{hi:g} deg" if hi > lo else f"{lo:g} deg"
            lines.append(f"    {span:<14} {cls:<13} {sig}")
    lines.append("  shot list:" if atlas.gaps else "  shot list: nothing to add")
    for g in atlas.gaps:
        lines.append(f"    - {g.suggestion}  ({g.what})")
    return lines


ATLAS_HEIGHT = 330


def svg(atlas: Atlas, width: int = 720) -> str:
    """The atlas as one SVG: the distance strip, and a fan of corner angles (left up, right down)."""
    import math

    h = ATLAS_HEIGHT
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{h}" viewBox="0 0 {width} {h}" '
           f'font-family="sans-serif" font-size="11">',
           f'<text x="10" y="16" font-size="13" font-weight="bold">coverage atlas: {escape(atlas.animset)}</text>']
    x0, x1, y = 40.0, width - 20.0, 40.0
    out.append(f'<text x="10" y="{y - 6}">distances 0-25 m, facing along the path</text>')
    if atlas.distances:
        top = max(c.key for c in atlas.distances)
        step = (x1 - x0) / len(atlas.distances)
        for n, c in enumerate(atlas.distances):
            out.append(f'<rect x="{x0 + n * step:.1f}" y="{y}" width="{step + 0.3:.1f}" height="18" '
                       f'fill="{COLOURS.get(c.cls, "#9e9e9e")}"><title>{c.key:g} m: {escape(c.cls)}: '
                       f'{escape(", ".join(c.clips))}</title></rect>')
        for d in range(0, int(top) + 1, 5):
            px = x0 + (d / top) * (x1 - x0) if top else x0
            out.append(f'<text x="{px:.1f}" y="{y + 32}" text-anchor="middle">{d} m</text>')
    cx, cy, radius = 200.0, 200.0, 110.0
    out.append(f'<text x="10" y="{cy - radius - 8}">corner angles (left up, right down)</text>')
    for side, cells in atlas.corners.items():
        sign = 1 if side == "L" else -1
        for c in cells:
            a = math.radians(c.key) * sign
            ex, ey = cx + radius * math.cos(a), cy - radius * math.sin(a)
            colour = COLOURS.get(c.cls, "#9e9e9e")
            out.append(f'<line x1="{cx}" y1="{cy}" x2="{ex:.1f}" y2="{ey:.1f}" stroke="{colour}" '
                       f'stroke-width="4"><title>{sign * c.key:+g} deg: {escape(c.cls)} (turn warp {c.value:g} deg): '
                       f'{escape(", ".join(c.clips))}</title></line>')
    out.append(f'<text x="{cx + radius + 10}" y="{cy + 4}">0 deg</text>')
    ly = 95.0
    for name, colour in COLOURS.items():
        out.append(f'<rect x="{width - 200}" y="{ly}" width="12" height="12" fill="{colour}"/>'
                   f'<text x="{width - 182}" y="{ly + 10}">{escape(name)}</text>')
        ly += 17
    out.append("</svg>")
    return "\n".join(out)


def svg_all(atlases: Sequence[Atlas], width: int = 720) -> str:
    """Every set's atlas in one SVG document, one below the other (one set: its own ``svg``)."""
    if len(atlases) == 1:
        return svg(atlases[0], width) + "\n"
    h = ATLAS_HEIGHT * len(atlases)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{h}" viewBox="0 0 {width} {h}">']
    for n, a in enumerate(atlases):
        out.append(svg(a, width).replace("<svg ", f'<svg y="{n * ATLAS_HEIGHT}" ', 1))
    out.append("</svg>")
    return "\n".join(out) + "\n"


__all__ = ["ATLAS_HEIGHT", "Atlas", "Cell", "Gap", "build_atlas", "svg", "svg_all", "text"]
