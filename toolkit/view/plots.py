"""The pictures of plans, simulations, crowds and measured clips (matplotlib; svg, png or pdf).

Plans: each clip a thick stroke coloured by its role (stops red, turns purple, starts green, gaits
pale sage: none of them the path's blue or the walls' grey), its name beside it where it overprints nothing.
Simulations: the planned path blue, the executed root magenta, a zoomed inset where they are furthest
apart and a strip of the deviation over time with the events, so a 0.17 m deviation is visible.
Crowds: each agent's track in its own colour, its start (ring) and end (square). Measured clips: the
root track in the clip's initial facing frame with each foot's planted phases, and the speed profile
with the contacts under it.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..compile.tables import Tables
from ..execution.executor import Obstacle, Simulation, distance_to_path
from ..navigation.level import Level, Point
from ..navigation.plot import (
    FUNNEL,
    GOAL,
    PLANNED,
    START,
    Floor,
    draw_path,
    floor_of,
    frame_bounds,
    legend,
    new_figure,
    place_labels,
    save,
)
from ..planning.model import Plan
from .palette import agent_colour, agent_key
from .roles import COLOURS, EVENT_COLOURS, EXECUTED, FEET, LABEL_COLOURS, OBSTACLE, Role, role

_RANK = {Role.STOP: 0, Role.FAILSAFE: 0, Role.TURN: 1, Role.START: 2, Role.TAKEOFF: 2, Role.LANDING: 3,
         Role.TRAVERSAL: 3, Role.IN_PLACE: 2, Role.STANCE: 2, Role.EXTRA: 1, Role.GAIT: 9}
"""Which clip names claim space first when labels would collide."""


def _clip_strokes(ax: Any, tables: Tables, actions: Sequence[Any], labels: list[tuple[float, float, str, str, int]],
                  width: float = 6.0) -> None:
    seen: set[Role] = set()
    for a in actions:
        r = role(a, tables)
        colour = COLOURS[r]
        label = f"clip: {r}" if r not in seen else None
        seen.add(r)
        if math.dist(a.start, a.end) < 1e-6:  # in place: a ring where it plays
            ax.plot([a.start[0]], [a.start[1]], "o", ms=9, mfc="none", mec=colour, mew=2.2, label=label, zorder=5)
        else:
            ax.plot([a.start[0], a.end[0]], [a.start[1], a.end[1]], "-", lw=width, alpha=0.8, color=colour,
                    label=label, solid_capstyle="butt", zorder=3)
        mid = ((a.start[0] + a.end[0]) / 2, (a.start[1] + a.end[1]) / 2)
        labels.append((mid[0], mid[1], a.clip, LABEL_COLOURS[r], _RANK.get(r, 5)))


def _ends(ax: Any, points: Sequence[Point]) -> None:
    if points:
        ax.plot([points[0][0]], [points[0][1]], "s", color=START, ms=7, label="start", zorder=7)
        ax.plot([points[-1][0]], [points[-1][1]], "*", color=GOAL, ms=12, label="goal", zorder=7)


def plot_plan(level: Level | Floor, tables: Tables, raw: Sequence[Point], points: Sequence[Point],
              corridor: Sequence[int], plan: Plan, out: str | os.PathLike[str], title: str) -> None:
    """The plan on its level: path, every clip by role with its name, start and goal."""
    fig, ax = new_figure(level, title, corridor, focus=[*raw, *points])
    draw_path(ax, raw, "--", FUNNEL, "funnel path", 1.0)
    labels: list[tuple[float, float, str, str, int]] = []
    _clip_strokes(ax, tables, plan.actions, labels)
    draw_path(ax, points, "-", PLANNED, "planned path", 1.2, zorder=4)
    _ends(ax, points)
    hidden = place_labels(ax, labels)
    extra = []
    if hidden:
        from matplotlib.lines import Line2D

        extra.append(Line2D([], [], color="none", label=f"({hidden} clip names left out: no room)"))
    legend(ax, level, corridor, extra)
    save(fig, out)


def closest_to_a_wall(floor: Floor, xy: np.ndarray) -> tuple[int, float] | None:
    """(frame, how far the disc of ``floor.radius`` reaches past the nearest real wall: <= 0 clear)
    at the executed frame that comes nearest a wall of the level as loaded; None on a level with no
    walls of its own (a polyline) or no frames. The judge's clearance measure
    (``quality.clearance.LevelArea``), so the picture and ``clearance_violation_frames`` agree."""
    from ..quality.clearance import LevelArea

    if not len(xy) or floor.level.kind == "polyline":
        return None
    area = LevelArea(floor.level)
    judged = area.on_floor(floor.path) if floor.path is not None else area  # each frame on its path's floor
    reach = judged.penetration(xy, floor.radius)
    k = int(np.argmax(reach))
    return (k, float(reach[k])) if math.isfinite(float(reach[k])) else None


def plot_simulation(level: Level | Floor, tables: Tables, raw: Sequence[Point], points: Sequence[Point],
                    corridor: Sequence[int], sim: Simulation, obstacles: Sequence[Obstacle],
                    out: str | os.PathLike[str], title: str) -> None:
    """Planned against executed: the map with a zoomed inset at the largest deviation, the character's
    disc where it comes nearest a wall (with how much room it keeps, or how far it cuts in), and the
    deviation over time with the events under it."""
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle

    xy = np.array([(f.x, f.y) for f in sim.frames]) if sim.frames else np.zeros((0, 2))
    t = np.array([f.t for f in sim.frames])
    followed = sim.path or list(points)
    dev = np.array([distance_to_path(followed, f.x, f.y) for f in sim.frames])
    focus = [*points, *map(tuple, xy)]
    floor = floor_of(level)
    x0, y0, x1, y1 = frame_bounds(floor.level, focus)
    aspect = max(0.25, min(1.5, (y1 - y0 + 1e-9) / (x1 - x0 + 1e-9)))
    # map and deviation strip on the left; the legend and the zoom on the right, each in its own axes
    fig = plt.figure(figsize=(12.5, 9.0 * aspect + 2.6))
    grid = fig.add_gridspec(2, 2, height_ratios=[max(9.0 * aspect, 4.2), 1.6], width_ratios=[9.0, 3.3],
                            hspace=0.3, wspace=0.08)
    ax = fig.add_subplot(grid[0, 0])
    side = grid[0, 1].subgridspec(2, 1, height_ratios=[1.0, 1.0], hspace=0.25)
    key = fig.add_subplot(side[0])
    key.axis("off")
    new_figure(level, title, corridor, ax=ax, focus=focus)
    draw_path(ax, raw, "--", FUNNEL, "funnel path", 1.0)
    draw_path(ax, points, "-", PLANNED, "planned path", 1.8)
    if followed != list(points):
        draw_path(ax, followed, ":", PLANNED, "re-planned path", 1.4)
    if len(xy):
        ax.plot(xy[:, 0], xy[:, 1], "-", color=EXECUTED, lw=1.2, label="executed root path", zorder=5)
    near = closest_to_a_wall(floor, xy)
    if near is not None:
        k, reach = near
        cut = reach > 1e-9  # (clear: 0.0 - reach, never "-0.00")
        colour = "#c62828" if cut else "#37474f"
        words = (f"cuts a wall by {reach:.2f} m" if cut else f"{0.0 - reach:.2f} m clear") + \
            (f" (disc {floor.radius:g} m)" if floor.radius > 0 else " (root)")
        ax.add_patch(Circle((xy[k, 0], xy[k, 1]), max(floor.radius, 0.006 * (x1 - x0 + y1 - y0)), facecolor="none",
                            edgecolor=colour,
                            lw=1.4, zorder=6))
        ax.plot([], [], "o", mfc="none", mec=colour, ms=9, label=f"nearest a wall: {words}")
    for o in obstacles:
        ax.add_patch(Circle((o.x, o.y), o.r, facecolor=OBSTACLE, alpha=0.55, edgecolor="none", zorder=4))
    if obstacles:
        ax.plot([], [], "o", color=OBSTACLE, alpha=0.55, ms=9, label="obstacle")
    _ends(ax, points)
    labels: list[tuple[float, float, str, str, int]] = []
    event_names: set[str] = set()
    for e in sim.events:
        if not len(t):
            break
        k = int(np.argmin(np.abs(t - float(e["t"]))))  # type: ignore[arg-type]
        name = str(e["event"])
        colour = EVENT_COLOURS.get(name, "#c62828")
        ax.plot([xy[k, 0]], [xy[k, 1]], "X", color=colour, ms=8, mec="white", mew=0.8, zorder=7,
                label=f"event: {name.replace('_', ' ')}" if name not in event_names else None)
        event_names.add(name)
        labels.append((xy[k, 0], xy[k, 1], f"{name.replace('_', ' ')} {float(e['t']):.1f} s", colour,  # type: ignore[arg-type]
                       0))
    if len(dev):
        worst = int(np.argmax(dev))
        r = max(0.8, 4.0 * float(dev[worst]))
        cx, cy = xy[worst]
        inset = fig.add_subplot(side[1])
        new_figure(floor, "", corridor, ax=inset)
        draw_path(inset, followed, "-", PLANNED, "", 1.8)
        inset.plot(xy[:, 0], xy[:, 1], "-", color=EXECUTED, lw=1.4)
        inset.plot([cx], [cy], "o", ms=4, color=EXECUTED)
        inset.set_xlim(cx - r, cx + r)
        lo, hi = (cy + r, cy - r) if floor.level.kind == "grid" else (cy - r, cy + r)
        inset.set_ylim(lo, hi)
        inset.set_title(f"largest deviation {dev[worst]:.2f} m (zoom)", fontsize=8)
        inset.set_xlabel("")
        inset.set_ylabel("")
        inset.tick_params(labelsize=6)
        ax.indicate_inset_zoom(inset, edgecolor="#37474f")
    place_labels(ax, labels)
    legend(ax, level, corridor, target=key)
    strip = fig.add_subplot(grid[1, 0])
    if len(dev):
        strip.fill_between(t, 0, dev, color=EXECUTED, alpha=0.25, lw=0)
        strip.plot(t, dev, color=EXECUTED, lw=1.0)
        for e in sim.events:
            colour = EVENT_COLOURS.get(str(e["event"]), "#c62828")
            strip.axvline(float(e["t"]), color=colour, lw=1.0, ls="--")  # type: ignore[arg-type]
        strip.set_xlim(0, float(t[-1]))
        strip.set_ylim(0, max(0.05, float(dev.max()) * 1.15))
    strip.set_xlabel("time (s)")
    strip.set_ylabel("off path (m)", fontsize=8)
    strip.set_title("executed root's distance from the path it follows (dashed: events)", fontsize=8)
    strip.grid(alpha=0.3)
    save(fig, out)


def plot_crowd(level: Level, positions: Sequence[Sequence[Point]], out: str | os.PathLike[str], title: str) -> None:
    """Every agent's track in its colour (``palette.agent_colour``), its start and where it is at the end."""
    from matplotlib.lines import Line2D

    fig, ax = new_figure(level, title)
    agents = len(positions[0]) if positions else 0
    for k in range(agents):
        colour = agent_colour(k)
        track = np.array([frame[k] for frame in positions])
        ax.plot(track[:, 0], track[:, 1], "-", lw=0.9, alpha=0.75, color=colour, zorder=4)
        ax.plot([track[0, 0]], [track[0, 1]], "o", ms=5, mfc="white", mec=colour, mew=1.4, zorder=6)
        ax.plot([track[-1, 0]], [track[-1, 1]], "s", ms=5, color=colour, mec="white", mew=0.6, zorder=6)
    extra = [Line2D([], [], color=agent_colour(0), lw=1.2, label=agent_key(agents)),
             Line2D([], [], ls="none", marker="o", mfc="white", mec="#37474f", label="start"),
             Line2D([], [], ls="none", marker="s", color="#37474f", label="end (last frame)")]
    legend(ax, level, (), extra)
    save(fig, out)


def plot_measure(results: Sequence[Any], out: str | os.PathLike[str]) -> None:
    """Measured clips: root tracks (initial facing frame, metres) with planted feet; the speed profile;
    under it each clip's left and right foot contacts, one labelled row each, on their own axis.

    ``Measurement`` carries no ground track, so each BVH is read again here and its root joint's track
    turned into the initial facing frame by the angle between its world displacement and the measured
    one (mocap's measure exposes neither the track nor the facing; when it does, this should take them).
    """
    import matplotlib.pyplot as plt

    from ..mocap.bvh import load_bvh
    from ..mocap.measure import to_ground_frame

    rows = 2 * len(results)
    fig = plt.figure(figsize=(12, 5 + 0.22 * rows), layout="constrained")  # room for the rows' names
    grid = fig.add_gridspec(2, 2, width_ratios=[1, 1.4], height_ratios=[4.2, 0.6 + 0.22 * rows])
    track_ax = fig.add_subplot(grid[:, 0])
    speed_ax = fig.add_subplot(grid[0, 1])
    feet_ax = fig.add_subplot(grid[1, 1], sharex=speed_ax)
    cmap = plt.get_cmap("tab10")
    bars = []
    names = []
    for n, r in enumerate(results):
        colour = cmap(n % 10)
        name = os.path.basename(str(r.file)).rsplit(".", 1)[0]
        names.append(name)
        motion = load_bvh(r.file)
        P = motion.world_positions() * r.unit_scale
        g = to_ground_frame(P[:, motion.index(r.root_joint)], r.up)[:, :2]  # the axes measure decided
        if r.mirrored:
            g[:, 0] *= -1.0
        g = g - g[0]
        # the measured displacement is (forward, left) of the initial facing: turn the track to match
        world = math.atan2(g[-1, 1], g[-1, 0])
        local = math.atan2(r.displacement_m[1], r.displacement_m[0])
        turn = local - world if math.hypot(*r.displacement_m) > 1e-3 else 0.0
        c, s = math.cos(turn), math.sin(turn)
        fwd, left = g[:, 0] * c - g[:, 1] * s, g[:, 0] * s + g[:, 1] * c
        # forward up the page, left to the left
        track_ax.plot(-left, fwd, "-", color=colour, lw=1.3, label=name, zorder=3)
        track_ax.plot([-left[0]], [fwd[0]], "o", color=colour, mfc="white", ms=6, zorder=5)
        track_ax.plot([-left[-1]], [fwd[-1]], "s", color=colour, ms=6, zorder=5)
        last = max(len(fwd) - 1, 1)
        for foot, side in (("left", -1.0), ("right", 1.0)):
            for u0, u1 in r.contacts.get(foot, []):  # fractions of the clip
                i0, i1 = int(round(u0 * last)), int(round(u1 * last)) + 1
                i0, i1 = max(0, i0), min(len(fwd), i1)
                t0, t1 = u0 * r.duration_s, u1 * r.duration_s
                if i1 - i0 < 1:
                    continue
                # planted phases drawn beside the track, on their own side
                track_ax.plot(-left[i0:i1] + side * 0.06, fwd[i0:i1], "-", color=FEET[foot], lw=3.5,
                              solid_capstyle="butt", alpha=0.85, zorder=4)
                bars.append((n, foot, t0, t1))
        times = np.arange(len(r.speed_profile)) / r.fps
        speed_ax.plot(times, r.speed_profile, color=colour, lw=1.2, label=name)
    for n, foot, t0, t1 in bars:  # row 2n: the clip's left foot, 2n + 1 its right, top down
        feet_ax.broken_barh([(t0, t1 - t0)], (2 * n + (foot == "right") - 0.35, 0.7), color=FEET[foot])
    feet_ax.set_yticks(range(rows), [f"{name} {foot}" for name in names for foot in ("L", "R")], fontsize=7)
    feet_ax.set_ylim(rows - 0.5, -0.5)
    feet_ax.set_xlabel("time (s)")
    feet_ax.set_title("foot planted (L blue, R orange), by clip", fontsize=8, loc="left")
    feet_ax.grid(alpha=0.3, axis="x")
    track_ax.plot([], [], "-", color=FEET["left"], lw=3.5, label="left foot planted")
    track_ax.plot([], [], "-", color=FEET["right"], lw=3.5, label="right foot planted")
    track_ax.plot([], [], "o", mfc="white", mec="#37474f", ls="none", label="start")
    track_ax.plot([], [], "s", color="#37474f", ls="none", label="end")
    track_ax.set_aspect("equal", adjustable="datalim")
    track_ax.set_xlabel("right of the initial facing (m)")
    track_ax.set_ylabel("forward (m)")
    track_ax.set_title("root track on the ground")
    track_ax.grid(alpha=0.3)
    track_ax.legend(fontsize=7, loc="best")
    speed_ax.set_ylim(bottom=0)
    speed_ax.tick_params(labelbottom=False)
    speed_ax.set_ylabel("ground speed (m/s)")
    speed_ax.set_title("ground speed of the root")
    speed_ax.grid(alpha=0.3)
    speed_ax.legend(fontsize=7, loc="upper right")
    save(fig, out)
