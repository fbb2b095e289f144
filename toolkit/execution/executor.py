"""The executor: play an action stack frame by frame, adjusting it so that it lands where planned.

Root motion comes from each clip's data in the compiled tables: loops move at the transfer's speed
times its speed scale; a clip whose tables carry a progress curve measured from its motion capture
follows that curve; otherwise starts accelerate from rest to the transfer's speed over their space,
stops decelerate to rest, turning clips follow the arc between their headings, direct transitions
ease in and out. One mechanism adjusts every non-transfer clip: a *warp* blends the difference between
where the clip was planned to start and where the character really is out over the clip (capped, as
engines cap warped speed), so that it ends exactly on its planned end and heading. Transfers steer
toward their line, end when the character reaches the next clip's trigger point, and change speed
scale *gradually* (the transfer's declared rate limit) toward the scale that brings the next clip's
entry foot down on time; the playback rate is carried across clip switches.

Leaving the corridor or starting a clip too far from its planned start re-plans the rest of the path
from the state reached; a dynamic obstacle that the character runs into plays an evasive clip (the
transfer's shortest stop, on the spot) and re-plans around it. Pre- and posttransfer clips are never
interrupted. Feet follow the transfer's cycle phases; the slide of planted feet (speed scale against
playback rate, warps) is measured before and after two-bone IK pins them.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..compile.tables import Tables
from ..errors import OptionError
from ..kinds import ActionKind
from ..planning.model import Action, CharacterState, Plan, wrap
from ..planning.planner import Planner
from . import playback as pb
from .playback import BODY_RADIUS, Leg

Point = tuple[float, float]


@dataclass(frozen=True)
class Obstacle:
    x: float
    y: float
    r: float


@dataclass
class Frame:
    t: float
    clip: str
    kind: str
    x: float
    y: float
    heading: float
    speed_scale: float
    playback_rate: float
    left: bool
    right: bool
    left_foot: Point | None = None
    """Where the planted left foot is (after IK), while a transfer pins it; None otherwise."""
    right_foot: Point | None = None
    action: int = -1
    """The index in ``Simulation.actions`` of the action this frame plays (stamped when it is listed)."""
    phase: float | None = None
    """The foot-cycle phase of the gait after this frame: a transfer's (``left``/``right`` are read
    from it: a foot is planted inside its gait's contact phases), and on the last frame of a clip
    into a gait (a start, a turning clip) the phase it leaves the gait in; None on other frames
    (clips play their own feet)."""


@dataclass
class Simulation:
    frames: list[Frame]
    actions: list[Action]
    events: list[dict[str, object]]
    metrics: dict[str, float]
    goal: Point
    path: list[Point] = field(default_factory=list)


MIN_DT = 1e-4
"""Shortest frame time the executor plays, in seconds (10,000 frames a second): below it a run of a
few seconds takes millions of frames, and a typo (``1e-300``) would never end."""
MAX_DT = 0.5
"""Longest frame time, in seconds: past it a frame skips whole clips and the feet cannot be followed."""


def check_dt(dt: float) -> None:
    """Refuse a frame time outside [MIN_DT, MAX_DT] (``OptionError``, exit 2 on the command line)."""
    if not (MIN_DT <= dt <= MAX_DT):  # false for NaN too
        raise OptionError(f"{{dt}} must be in [{MIN_DT:g}, {MAX_DT:g}] seconds, not {dt:g}", "dt")


MAX_FRAMES = 300_000
"""Most frames one simulation plays (83 minutes at 60 frames a second; about 10 s of CPU): a plan
longer than that is refused before playing, not cut short with a wrong final error."""


def check_frames(duration: float, dt: float) -> None:
    """Refuse a plan of ``duration`` seconds that takes more than MAX_FRAMES frames of ``dt``."""
    if duration / dt > MAX_FRAMES:
        raise OptionError(f"the plan lasts {duration:,.0f} s: {duration / dt:,.0f} frames of {{dt}} {dt:g} s, more "
                          f"than the {MAX_FRAMES:,} a simulation plays; simulate a shorter path or a longer {{dt}}",
                          "dt")


class Executor:
    """Plays plans made on one compiled animation set."""

    def __init__(self, tables: Tables, dt: float = 1.0 / 60.0, warp_cap: float = 0.5,
                 corridor_tolerance: float = 0.75, walkable: Callable[[Point, Point], bool] | None = None,
                 max_replans: int = 8, leg: Leg = Leg(),
                 room: Callable[[Sequence[Point]], Sequence[float] | None] | None = None) -> None:
        """``room``: a re-plan's path -> per point, the room its corners leave (``Planner.plan``'s
        ``room``; ``routing.Route.room_for``), as the first plan was given; None: open ground."""
        check_dt(dt)
        self.t = tables
        self.planner = Planner(tables)
        self.dt = dt
        self.warp_cap = warp_cap
        self.corridor_tolerance = corridor_tolerance
        self.walkable = walkable
        self.room = room
        self.max_replans = max_replans
        self.rules = pb.Rules(tables, dt=dt, warp_cap=warp_cap, leg=leg)
        self.leg = leg
        self.gait_of_loop = self.rules.gait_of_loop
        self.clip_index = self.rules.clip_index

    # -- the run ---------------------------------------------------------------------------------
    def run(self, plan: Plan, points: Sequence[Point], flags: Sequence[frozenset[str]] | None = None,
            obstacles: Sequence[Obstacle] = (), start: Point | None = None,
            start_heading: float | None = None) -> Simulation:
        """Play ``plan`` (made for ``points``); ``start`` puts the character somewhere else than planned."""
        check_frames(plan.duration, self.dt)
        points = [(float(p[0]), float(p[1])) for p in points]
        flags = list(flags) if flags is not None else [frozenset()] * len(points)
        self.frames: list[Frame] = []
        self.events: list[dict[str, object]] = []
        self.played: list[Action] = []
        self.time = 0.0
        self.end_state = plan.end_state  # a re-plan ends in the stance the plan was asked to end in
        # (a plan of no actions, at the goal already: the character stands where the plan leaves it)
        first = plan.actions[0] if plan.actions else None
        self.player = pb.Player(self.rules, start if start is not None else
                                first.start if first is not None else plan.final.position,
                                start_heading if start_heading is not None else
                                first.heading_in if first is not None else plan.final.heading,
                                plan.segments[0].end.state if plan.segments else plan.final.state)
        self.scales: list[float] = []
        self.path = list(points)
        self.path_base = 0  # where the points being played (the last re-plan's) start in self.path
        self.obstacles = list(obstacles)
        self.hit: set[int] = set()
        replans = 0
        actions = list(plan.actions)
        remaining_points = list(points)
        remaining_flags = list(flags)
        i = 0
        while i < len(actions):
            action = actions[i]
            since = len(self.frames)
            if action.kind == "transfer":
                outcome = self._transfer(actions, i)
            else:
                outcome = self._clip(action)
            self._played(action, since)
            if outcome is not None and replans < self.max_replans:
                replans += 1
                replanned = self._replan(outcome, remaining_points, remaining_flags, action)
                if replanned is not None:
                    # the new plan's segments count from its own points: later re-plans read those
                    new, remaining_points, remaining_flags = replanned
                    actions = actions[: i + 1] + new.actions
            i += 1
        goal = points[-1]
        # the plan played (a re-plan's, after one), as the judge reads it
        final_heading = self.played[-1].heading_out if self.played else plan.final.heading
        return Simulation(self.frames, self.played, self.events, self._metrics(goal, final_heading, replans),
                          goal, self.path)

    # -- clips -------------------------------------------------------------------------------------
    def _clip(self, a: Action) -> str | None:
        """A non-transfer clip, warped from where the character is onto its planned end."""
        c = self.player.begin([a], 0)
        assert c is not None
        event = None
        if c.missed:
            self.events.append({"t": round(self.time, 4), "event": "missed_start", "clip": a.clip,
                                "distance_m": round(c.missed, 4)})
            event = "missed_start"
        while not self.player.done():
            self.player.step()
            self._frame(a, True, True)
        self.player.end()
        if self.rules.into_gait(a) and self.frames:  # the phase the clip leaves its gait in
            self.frames[-1].phase = self.player.phase
        return event

    # -- transfers ---------------------------------------------------------------------------------
    def _transfer(self, actions: Sequence[Action], i: int) -> str | None:
        """Play transfer ``actions[i]`` to its end, its speed scale aimed at the foot of the end clip
        after it (``Rules.aim_target``) over the route still to go."""
        a = actions[i]
        player = self.player
        player.begin(actions, i)
        while not player.done():
            f = player.step()
            self.scales.append(player.scale)
            self._frame(a, f.left, f.right, feet=True, phase=f.phase)
            if abs(f.lateral) > self.corridor_tolerance:
                self.events.append({"t": round(self.time, 4), "event": "left_corridor", "clip": a.clip,
                                    "lateral_m": round(f.lateral, 4)})
                return "left_corridor"
            hit = self._obstacle_hit()
            if hit is not None:
                return self._evade(a, player.state, hit)
        return None

    # -- obstacles and re-planning -----------------------------------------------------------------
    def _obstacle_hit(self) -> int | None:
        for k, o in enumerate(self.obstacles):
            if k not in self.hit and math.hypot(self.player.pos[0] - o.x, self.player.pos[1] - o.y) < o.r + BODY_RADIUS:
                return k
        return None

    def _evade(self, a: Action, gait: int, k: int) -> str:
        """Run into an obstacle: play the transfer's shortest stop on the spot, then re-plan around it."""
        self.hit.add(k)
        c = self.t.clips
        stops = [i for i in range(len(self.t.clip_names)) if c["kind"][i] == 3 and c["from"][i] == gait
                 and self.t.states["kind"][int(c["to"][i])] == 0]
        clip = min(stops, key=lambda i: float(c["space"][i])) if stops else None
        self.events.append({"t": round(self.time, 4), "event": "obstacle_hit", "obstacle": k,
                            "evasive_clip": self.t.clip_names[clip] if clip is not None else None})
        if clip is not None:
            p = self.player
            evasive = Action(ActionKind.EXTRA, self.t.clip_names[clip], p.pos, p.pos, p.heading, p.heading,
                             0.0, 1.0, 1.0, float(c["duration"][clip]), a.segment, note="evasive")
            since = len(self.frames)
            self._clip(evasive)
            self._played(evasive, since)
            self.player.state = int(c["to"][clip])
        return "obstacle"

    def _replan(self, reason: str, points: list[Point], flags: list[frozenset[str]],
                action: Action) -> tuple[Plan, list[Point], list[frozenset[str]]] | None:
        """The rest of the path from the state reached (around a hit obstacle, with a detour point):
        the new plan, and the points and flags its segments count along."""
        seg = action.segment
        rest = [p for p in points[seg + 1:]]
        rest_flags = list(flags[seg + 1:])
        if not rest:
            return None
        start: list[Point] = [self.player.pos]
        start_flags: list[frozenset[str]] = [frozenset()]
        if reason == "obstacle":
            o = self.obstacles[max(self.hit)]
            detour = self._detour(o, rest[0])
            if detour is not None:
                start.append(detour)
                start_flags.append(frozenset())
        new_points = start + rest
        new_flags = start_flags + rest_flags
        cleaned_p, cleaned_f = [new_points[0]], [new_flags[0]]
        for p, f in zip(new_points[1:], new_flags[1:], strict=True):
            if math.dist(p, cleaned_p[-1]) > 0.05:
                cleaned_p.append(p)
                cleaned_f.append(f)
        if len(cleaned_p) < 2:
            return None
        moving = reason == "left_corridor" and self.t.states["kind"][self.player.state] == 1
        me = self.player
        state = CharacterState(me.state, me.pos, me.heading, me.heading, bool(moving), me.phase, 0.0)
        plan = self.planner.plan(cleaned_p, cleaned_f, start=state if moving else None,
                                 start_state=None if moving else self._stance(), facing=self.player.heading,
                                 room=self.room(cleaned_p) if self.room is not None else None,
                                 end_state=self.end_state)
        # ``seg`` counts segments of the points being played, which start at ``path_base`` of the
        # whole path once a re-plan has replaced its tail
        self.path_base += seg + 1
        self.path = self.path[: self.path_base] + cleaned_p
        self.events.append({"t": round(self.time, 4), "event": "replan", "reason": reason,
                            "actions": len(plan.actions)})
        return plan, cleaned_p, cleaned_f

    def _stance(self) -> int:
        st = self.t.states
        return int(st["stance"][self.player.state]) if st["kind"][self.player.state] == 1 else int(self.player.state)

    def _detour(self, o: Obstacle, towards: Point) -> Point | None:
        h = math.atan2(towards[1] - self.player.pos[1], towards[0] - self.player.pos[0])
        side = (-math.sin(h), math.cos(h))
        rel = (self.player.pos[0] - o.x) * side[0] + (self.player.pos[1] - o.y) * side[1]
        sign = 1.0 if rel >= 0 else -1.0
        clearance = o.r + BODY_RADIUS + 0.6
        for s in (sign, -sign):
            p = (o.x + side[0] * clearance * s, o.y + side[1] * clearance * s)
            if self.walkable is None or (self.walkable(self.player.pos, p) and self.walkable(p, towards)):
                return p
        return None

    # -- output ------------------------------------------------------------------------------------
    def _played(self, a: Action, since: int) -> None:
        """List ``a`` as played, and stamp its index on the frames it played from ``since`` on
        (an evasive clip played inside a transfer is listed, and stamps its frames, first)."""
        index = len(self.played)
        self.played.append(a)
        for f in self.frames[since:]:
            if f.action < 0:
                f.action = index

    def _frame(self, a: Action, left: bool, right: bool, feet: bool = False, phase: float | None = None) -> None:
        self.time += self.dt
        p = self.player
        lf = p.pinned[0] if feet and left else None
        rf = p.pinned[1] if feet and right else None
        self.frames.append(Frame(round(self.time, 6), a.clip, a.kind, p.pos[0], p.pos[1], p.heading,
                                 p.scale if a.kind == "transfer" else 1.0, p.rate, bool(left), bool(right),
                                 lf, rf, phase=None if phase is None else float(phase)))

    def _metrics(self, goal: Point, final_heading: float, replans: int) -> dict[str, float]:
        lateral = [self._distance_to_path(f.x, f.y) for f in self.frames] or [0.0]
        metres = max(self.player.travelled, 1e-9)
        scales = self.scales or [1.0]
        return {
            "final_position_error_m": round(math.dist(self.player.pos, goal), 6),
            "final_heading_error_deg": round(abs(wrap(self.player.heading - final_heading)), 4),
            "max_lateral_deviation_m": round(max(lateral), 4),
            "p95_lateral_deviation_m": round(float(np.percentile(lateral, 95)), 4),
            "foot_slide_cm_per_m": round(100 * self.player.slide_raw / metres, 4),
            "foot_slide_after_ik_cm_per_m": round(100 * self.player.slide_ik / metres, 4),
            "min_speed_scale": round(min(scales), 4),
            "max_speed_scale": round(max(scales), 4),
            "max_playback_rate_change_per_s": round(self.player.max_rate_change, 4),
            "replans": replans,
            "failsafes": sum(1 for a in self.played if a.kind == "failsafe"),
            "duration_s": round(self.time, 4),
            "distance_m": round(self.player.travelled, 4),
        }

    def _distance_to_path(self, x: float, y: float) -> float:
        return distance_to_path(self.path, x, y)


def distance_to_path(path: Sequence[Point], x: float, y: float) -> float:
    """Distance of ``(x, y)`` to the polyline ``path`` (0 for a path of fewer than two points): the
    lateral deviation the metrics report, and the pictures draw."""
    best = math.inf
    for a, b in zip(path, path[1:], strict=False):
        dx, dy = b[0] - a[0], b[1] - a[1]
        l2 = dx * dx + dy * dy
        t = 0.0 if l2 < 1e-12 else min(1.0, max(0.0, ((x - a[0]) * dx + (y - a[1]) * dy) / l2))
        best = min(best, math.hypot(x - a[0] - dx * t, y - a[1] - dy * t))
    return 0.0 if best == math.inf else best


def simulate(tables: Tables, plan: Plan, points: Sequence[Point], flags: Sequence[frozenset[str]] | None = None,
             dt: float = 1.0 / 60.0, obstacles: Sequence[Obstacle] = (),
             walkable: Callable[[Point, Point], bool] | None = None,
             room: Callable[[Sequence[Point]], Sequence[float] | None] | None = None) -> Simulation:
    return Executor(tables, dt=dt, walkable=walkable, room=room).run(plan, points, flags, obstacles)
