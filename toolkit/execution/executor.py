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
from ..kinds import ActionKind
from ..planning.model import Action, CharacterState, Plan, heading_of, wrap
from ..planning.planner import Planner
from .ik import two_bone_ik

Point = tuple[float, float]
HIP_HEIGHT = 0.85
LEG = (0.5, 0.5)
REACH = math.sqrt((LEG[0] + LEG[1]) ** 2 - HIP_HEIGHT ** 2)
"""How far (horizontally) a planted foot may be from its hip before the leg is straight."""
HIP_HALF_WIDTH = 0.1
BODY_RADIUS = 0.35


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


@dataclass
class Simulation:
    frames: list[Frame]
    actions: list[Action]
    events: list[dict[str, object]]
    metrics: dict[str, float]
    goal: Point
    path: list[Point] = field(default_factory=list)


def _smooth(u: float) -> float:
    return u * u * (3.0 - 2.0 * u)


def _planted(phase: float, interval: Sequence[float]) -> bool:
    a, b = float(interval[0]), float(interval[1])
    if a <= b:
        return a <= phase <= b
    return phase >= a or phase <= b


class Executor:
    """Plays plans made on one compiled animation set."""

    def __init__(self, tables: Tables, dt: float = 1.0 / 60.0, warp_cap: float = 0.5,
                 corridor_tolerance: float = 0.75, walkable: Callable[[Point, Point], bool] | None = None,
                 max_replans: int = 8) -> None:
        if not (0 < dt <= 0.5):
            raise ValueError("dt must be in (0, 0.5] seconds")
        self.t = tables
        self.planner = Planner(tables)
        self.dt = dt
        self.warp_cap = warp_cap
        self.corridor_tolerance = corridor_tolerance
        self.walkable = walkable
        self.max_replans = max_replans
        self.gait_of_loop = {name: int(tables.clips["from"][i]) for i, name in enumerate(tables.clip_names)
                             if tables.clips["kind"][i] == 1}
        self.clip_index = {name: i for i, name in enumerate(tables.clip_names)}

    # -- the run ---------------------------------------------------------------------------------
    def run(self, plan: Plan, points: Sequence[Point], flags: Sequence[frozenset[str]] | None = None,
            obstacles: Sequence[Obstacle] = (), start: Point | None = None,
            start_heading: float | None = None) -> Simulation:
        """Play ``plan`` (made for ``points``); ``start`` puts the character somewhere else than planned."""
        points = [(float(p[0]), float(p[1])) for p in points]
        flags = list(flags) if flags is not None else [frozenset()] * len(points)
        self.frames: list[Frame] = []
        self.events: list[dict[str, object]] = []
        self.played: list[Action] = []
        self.time = 0.0
        first = plan.actions[0]
        self.pos: Point = start if start is not None else first.start
        self.heading = start_heading if start_heading is not None else first.heading_in
        self.scale = 1.0
        self.rate = 1.0
        self.max_rate_change = 0.0
        self.phase = 0.0
        self.state = plan.segments[0].end.state if plan.segments else self.t.default_state
        self.feet: dict[str, np.ndarray | None] = {"left": None, "right": None}  # pinned while planted
        self.slide_raw = 0.0
        self.slide_ik = 0.0
        self.travelled = 0.0
        self.scales: list[float] = []
        self.path = list(points)
        self.obstacles = list(obstacles)
        self.hit: set[int] = set()
        replans = 0
        actions = list(plan.actions)
        remaining_points = list(points)
        i = 0
        while i < len(actions):
            action = actions[i]
            nxt = actions[i + 1] if i + 1 < len(actions) else None
            if action.kind == "transfer":
                outcome = self._transfer(action, nxt)
            else:
                outcome = self._clip(action)
            self.played.append(action)
            if outcome is not None and replans < self.max_replans:
                replans += 1
                new = self._replan(outcome, remaining_points, flags, action)
                if new is not None:
                    actions = actions[: i + 1] + new.actions
            i += 1
        goal = points[-1]
        final_heading = plan.actions[-1].heading_out
        return Simulation(self.frames, self.played, self.events, self._metrics(goal, final_heading, replans),
                          goal, self.path)

    # -- clips -------------------------------------------------------------------------------------
    def _clip(self, a: Action) -> str | None:
        """A non-transfer clip, warped from where the character is onto its planned end."""
        offset = (self.pos[0] - a.start[0], self.pos[1] - a.start[1])
        miss = math.hypot(*offset)
        event = None
        residual = (0.0, 0.0)
        if miss > self.warp_cap:  # warp only as far as the cap; the rest is left for a re-plan
            self.events.append({"t": round(self.time, 4), "event": "missed_start", "clip": a.clip,
                                "distance_m": round(miss, 4)})
            event = "missed_start"
            keep = 1.0 - self.warp_cap / miss
            residual = (offset[0] * keep, offset[1] * keep)
            miss = self.warp_cap
        heading_offset = wrap(self.heading - a.heading_in)
        rate_target = a.playback_rate
        duration = a.duration / max(rate_target, 1e-6)
        n = max(1, int(round(duration / self.dt)))
        dist = math.dist(a.start, a.end)
        control = self._control(a)
        gait = None
        if a.kind == "pretransfer":
            gait = self._gait_to(a)
        for k in range(1, n + 1):
            u = k / n
            f = self._progress(a, u, dist, duration)
            planned = self._along(a, f, control)
            g = _smooth(u)
            x = planned[0] + (1 - g) * (offset[0] - residual[0]) + residual[0]
            y = planned[1] + (1 - g) * (offset[1] - residual[1]) + residual[1]
            old = self.pos
            self.pos = (x, y)
            turned = wrap(a.heading_out - a.heading_in) * _smooth(u)
            self.heading = wrap(a.heading_in + turned + (1 - g) * heading_offset)
            self._ramp_rate(rate_target, 0.5)
            self.travelled += math.dist(old, self.pos)
            self._frame(a, True, True)
        # The clip's own feet do not slide; the warp drags whichever foot is planted by its length.
        # IK pins the foot while the drag stays within the leg's reach.
        self.slide_raw += miss
        self.slide_ik += max(0.0, miss - REACH)
        self.feet = {"left": None, "right": None}
        if a.kind in ("posttransfer", "direct", "stance", "extra", "failsafe"):
            self.phase = 0.0
        if gait is not None:
            self.phase = float(self.t.states["left_phase"][gait][0] if a.foot == "left"
                               else self.t.states["right_phase"][gait][0])
        return event

    def _gait_to(self, a: Action) -> int | None:
        i = self.t.clip_names.index(a.clip)
        return int(self.t.clips["to"][i])

    def _control(self, a: Action) -> Point | None:
        """The corner of a turning clip's arc (where its two heading lines meet)."""
        turn = wrap(a.heading_out - a.heading_in)
        if a.kind != "posttransfer" or abs(turn) < 1.0:
            return None
        h1, h2 = math.radians(a.heading_in), math.radians(a.heading_out)
        d1 = (math.cos(h1), math.sin(h1))
        d2 = (math.cos(h2), math.sin(h2))
        denom = d1[0] * d2[1] - d1[1] * d2[0]
        if abs(denom) < 1e-9:
            return None
        dx, dy = a.end[0] - a.start[0], a.end[1] - a.start[1]
        t = (dx * d2[1] - dy * d2[0]) / denom
        return (a.start[0] + d1[0] * t, a.start[1] + d1[1] * t)

    def _along(self, a: Action, f: float, control: Point | None) -> Point:
        if control is None:
            return (a.start[0] + (a.end[0] - a.start[0]) * f, a.start[1] + (a.end[1] - a.start[1]) * f)
        w0, w1, w2 = (1 - f) ** 2, 2 * (1 - f) * f, f * f
        return (w0 * a.start[0] + w1 * control[0] + w2 * a.end[0], w0 * a.start[1] + w1 * control[1] + w2 * a.end[1])

    def _progress(self, a: Action, u: float, dist: float, duration: float) -> float:
        """Fraction of the clip's path covered at normalised time u: the curve measured from its
        motion capture when the tables carry one, else the profile of its kind."""
        clip = self.clip_index.get(a.clip)
        if clip is not None and self.t.clips["has_curve"][clip]:
            curve = self.t.clips["progress"][clip]
            return float(np.interp(u, np.linspace(0.0, 1.0, len(curve)), curve))
        if a.kind == "pretransfer" or a.kind == "posttransfer":
            v = self._speed_near(a)
            if dist < 1e-9 or v <= 0:
                return _smooth(u)
            ratio = min(max(v * duration / dist, 0.0), 3.0)  # end (or start) speed in units of dist/duration
            ends_still = a.kind == "posttransfer" and "turn" not in a.note and a.note not in ("takeoff", "landing")
            if a.kind == "posttransfer" and not ends_still:
                return u
            def accel(x: float) -> float:  # 0 -> 1 starting at rest, ending at ``ratio`` times the mean speed
                return (3 - ratio) * x * x + (ratio - 2) * x ** 3

            value = accel(u) if a.kind == "pretransfer" else 1 - accel(1 - u)
            return min(max(value, 0.0), 1.0)
        return _smooth(u)

    def _speed_near(self, a: Action) -> float:
        i = self.t.clip_names.index(a.clip)
        c = self.t.clips
        gait = int(c["to"][i]) if a.kind == "pretransfer" else int(c["from"][i])
        return float(self.t.states["speed"][gait])

    # -- transfers ---------------------------------------------------------------------------------
    def _transfer(self, a: Action, nxt: Action | None) -> str | None:
        gait = self.gait_of_loop.get(a.clip, self.state)
        self.state = gait
        st = self.t.states
        v = float(st["speed"][gait])
        cycle = float(st["cycle_length"][gait]) or 1.0
        s_lo, s_hi = (float(x) for x in st["speed_scale"][gait])
        p_lo, p_hi = (float(x) for x in st["playback_rate"][gait])
        limit = float(st["rate_change_per_s"][gait]) or 0.5
        line_h = math.radians(heading_of(a.start, a.end)) if math.dist(a.start, a.end) > 1e-9 else \
            math.radians(a.heading_in)
        ux, uy = math.cos(line_h), math.sin(line_h)
        length = math.dist(a.start, a.end)
        target_phase = None
        if nxt is not None and nxt.foot is not None and nxt.kind == "posttransfer":
            target_phase = float(st["left_phase"][gait][0] if nxt.foot == "left" else st["right_phase"][gait][0])
        self.rate = min(max(self.rate, p_lo), p_hi)
        steps = 0
        while True:
            along = (self.pos[0] - a.start[0]) * ux + (self.pos[1] - a.start[1]) * uy
            remaining = length - along
            if remaining <= 1e-9 or steps > 100000:
                break
            wanted = a.speed_scale
            if target_phase is not None and remaining > 0.05:
                wanted = self._scale_for(remaining, v, cycle, target_phase, s_lo, s_hi, a.speed_scale)
            step_limit = limit * self.dt
            self.scale += max(-step_limit, min(step_limit, wanted - self.scale))
            self.scale = min(max(self.scale, s_lo), s_hi)
            self._ramp_rate(a.playback_rate, limit, (p_lo, p_hi))
            speed = v * self.scale
            move = min(speed * self.dt, remaining)
            # Steer toward a point ahead on the line.
            lateral = -(self.pos[0] - a.start[0]) * uy + (self.pos[1] - a.start[1]) * ux
            ahead = along + max(1.0, speed * 0.5)
            aim = (a.start[0] + ux * ahead, a.start[1] + uy * ahead)  # steer back onto the line
            h = math.atan2(aim[1] - self.pos[1], aim[0] - self.pos[0])
            self.pos = (self.pos[0] + math.cos(h) * move, self.pos[1] + math.sin(h) * move)
            self.heading = math.degrees(h)
            self.travelled += move
            self.phase = (self.phase + self.dt * self.rate / cycle) % 1.0
            left = _planted(self.phase, st["left_phase"][gait])
            right = _planted(self.phase, st["right_phase"][gait])
            slide_speed = abs(v * (self.scale - self.rate))
            for planted in (left, right):
                if planted:
                    self.slide_raw += slide_speed * self.dt
            contact_travel = speed * self._contact_time(gait)
            self._feet(left, right, ahead=contact_travel / 2.0)
            self.scales.append(self.scale)
            self._frame(a, left, right)
            steps += 1
            if abs(lateral) > self.corridor_tolerance:
                self.events.append({"t": round(self.time, 4), "event": "left_corridor", "clip": a.clip,
                                    "lateral_m": round(lateral, 4)})
                return "left_corridor"
            hit = self._obstacle_hit()
            if hit is not None:
                return self._evade(a, gait, hit)
        return None

    def _scale_for(self, remaining: float, v: float, cycle: float, target: float, lo: float, hi: float,
                   planned: float) -> float:
        """The speed scale (inside the limits, nearest the planned one) that plants the foot on time."""
        delta = (target - self.phase) % 1.0
        cycles = remaining * self.rate / (v * cycle)
        best, best_cost = planned, math.inf
        for k in range(max(0, int(cycles - delta) - 1), int(cycles - delta) + 3):
            n = k + delta
            if n <= 1e-6:
                continue
            s = cycles / n
            if lo - 1e-9 <= s <= hi + 1e-9 and abs(s - planned) < best_cost:
                best, best_cost = s, abs(s - planned)
        return best

    def _ramp_rate(self, target: float, limit: float, bounds: tuple[float, float] | None = None) -> None:
        step = limit * self.dt
        new = self.rate + max(-step, min(step, target - self.rate))
        if bounds is not None:
            new = min(max(new, bounds[0]), bounds[1])
        self.max_rate_change = max(self.max_rate_change, abs(new - self.rate) / self.dt)
        self.rate = new

    # -- feet --------------------------------------------------------------------------------------
    def _contact_time(self, gait: int) -> float:
        st = self.t.states
        a, b = (float(x) for x in st["left_phase"][gait])
        fraction = (b - a) % 1.0
        return fraction * float(st["cycle_length"][gait]) / max(self.rate, 1e-6)

    def _feet(self, left: bool, right: bool, ahead: float) -> None:
        """Pin planted feet where they strike (ahead of the hip by half the ground covered while
        planted); two-bone IK holds them there while the leg reaches, else they are dragged."""
        h = math.radians(self.heading)
        fwd = (math.cos(h), math.sin(h))
        side = (-fwd[1], fwd[0])
        for name, planted, sign in (("left", left, 1.0), ("right", right, -1.0)):
            hip = np.array([self.pos[0] + side[0] * HIP_HALF_WIDTH * sign,
                            self.pos[1] + side[1] * HIP_HALF_WIDTH * sign, HIP_HEIGHT])
            if not planted:
                self.feet[name] = None
                continue
            pinned = self.feet[name]
            if pinned is None:
                self.feet[name] = np.array([hip[0] + fwd[0] * ahead, hip[1] + fwd[1] * ahead, 0.0])
                continue
            result = two_bone_ik(hip, pinned, LEG[0], LEG[1], pole=np.array([fwd[0], fwd[1], 0.0]))
            if not result.reached:
                self.slide_ik += result.error
                self.feet[name] = np.array([result.foot[0], result.foot[1], 0.0])

    # -- obstacles and re-planning -----------------------------------------------------------------
    def _obstacle_hit(self) -> int | None:
        for k, o in enumerate(self.obstacles):
            if k not in self.hit and math.hypot(self.pos[0] - o.x, self.pos[1] - o.y) < o.r + BODY_RADIUS:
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
            evasive = Action(ActionKind.EXTRA, self.t.clip_names[clip], self.pos, self.pos, self.heading, self.heading,
                             0.0, 1.0, 1.0, float(c["duration"][clip]), a.segment, note="evasive")
            self._clip(evasive)
            self.played.append(evasive)
            self.state = int(c["to"][clip])
        return "obstacle"

    def _replan(self, reason: str, points: list[Point], flags: list[frozenset[str]], action: Action) -> Plan | None:
        """The rest of the path from the state reached (around a hit obstacle, with a detour point)."""
        seg = action.segment
        rest = [p for p in points[seg + 1:]]
        rest_flags = list(flags[seg + 1:])
        if not rest:
            return None
        start: list[Point] = [self.pos]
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
        moving = reason == "left_corridor" and self.t.states["kind"][self.state] == 1
        state = CharacterState(self.state, self.pos, self.heading, self.heading, bool(moving), self.phase, 0.0)
        plan = self.planner.plan(cleaned_p, cleaned_f, start=state if moving else None,
                                 start_state=None if moving else self._stance(), facing=self.heading)
        self.path = self.path[: seg + 1] + cleaned_p
        self.events.append({"t": round(self.time, 4), "event": "replan", "reason": reason,
                            "actions": len(plan.actions)})
        return plan

    def _stance(self) -> int:
        st = self.t.states
        return int(st["stance"][self.state]) if st["kind"][self.state] == 1 else int(self.state)

    def _detour(self, o: Obstacle, towards: Point) -> Point | None:
        h = math.atan2(towards[1] - self.pos[1], towards[0] - self.pos[0])
        side = (-math.sin(h), math.cos(h))
        rel = (self.pos[0] - o.x) * side[0] + (self.pos[1] - o.y) * side[1]
        sign = 1.0 if rel >= 0 else -1.0
        clearance = o.r + BODY_RADIUS + 0.6
        for s in (sign, -sign):
            p = (o.x + side[0] * clearance * s, o.y + side[1] * clearance * s)
            if self.walkable is None or (self.walkable(self.pos, p) and self.walkable(p, towards)):
                return p
        return None

    # -- output ------------------------------------------------------------------------------------
    def _frame(self, a: Action, left: bool, right: bool) -> None:
        self.time += self.dt
        self.frames.append(Frame(round(self.time, 6), a.clip, a.kind, self.pos[0], self.pos[1], self.heading,
                                 self.scale if a.kind == "transfer" else 1.0, self.rate, left, right))

    def _metrics(self, goal: Point, final_heading: float, replans: int) -> dict[str, float]:
        lateral = [self._distance_to_path(f.x, f.y) for f in self.frames] or [0.0]
        metres = max(self.travelled, 1e-9)
        scales = self.scales or [1.0]
        return {
            "final_position_error_m": round(math.dist(self.pos, goal), 6),
            "final_heading_error_deg": round(abs(wrap(self.heading - final_heading)), 4),
            "max_lateral_deviation_m": round(max(lateral), 4),
            "p95_lateral_deviation_m": round(float(np.percentile(lateral, 95)), 4),
            "foot_slide_cm_per_m": round(100 * self.slide_raw / metres, 4),
            "foot_slide_after_ik_cm_per_m": round(100 * self.slide_ik / metres, 4),
            "min_speed_scale": round(min(scales), 4),
            "max_speed_scale": round(max(scales), 4),
            "max_playback_rate_change_per_s": round(self.max_rate_change, 4),
            "replans": replans,
            "failsafes": sum(1 for a in self.played if a.kind == "failsafe"),
            "duration_s": round(self.time, 4),
            "distance_m": round(self.travelled, 4),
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
             walkable: Callable[[Point, Point], bool] | None = None) -> Simulation:
    return Executor(tables, dt=dt, walkable=walkable).run(plan, points, flags, obstacles)
