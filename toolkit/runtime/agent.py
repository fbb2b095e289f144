"""The locomotion interface of one character: the hub between AI / gameplay and animation.

It accepts requests (and refuses invalid ones with the reason, so it is clear which subsystem
failed), hands work to the scheduler (a navigation path, then an action stack per segment), plays
the stacks it gets, reports its status back (idle, planning, moving, arriving, arrived, waiting,
failed) and keeps a decision log.

Requests are handled patiently: a request within ``debounce_frames`` of the last one replaces it
instead of starting anew; while moving, a new goal keeps the stacks queued and the path they play,
and the new path goes on from where they leave the character (a stack that ends moving, past its
corner on the old path's next leg, keeps that leg to where the character has room to turn or stop);
clips already playing finish. A
moving character whose next stack is late plays its stop (on the spot) and waits idle rather than
freezing or running off its path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum

from ..errors import NavigationError
from ..execution import playback as pb
from ..execution.playback import ClipStart, Rules
from ..kinds import ActionKind, ClipKind, StateKind, TransferKind
from ..navigation import Extents, Level, Location, ProcessedPath, ProcessOptions, locate
from ..planning import Action, CharacterState, Planner, Segment, SegmentPlan
from .paths import PathCosts, PathJob, PathSearches
from .scheduler import Job, Priority, Scheduler
from .stacks import StackRequest

Point = tuple[float, float]
LOOKAHEAD_S = 0.5
"""Ask for the next segment's stack this long before the current one runs out."""
MIN_PIECE_M = 0.5
"""A re-targeted path leaves the old path's next leg at its end rather than this close to it."""
ARRIVAL_TOLERANCE_M = 0.02
"""A character whose plan has played out this far or further from its goal has not arrived (the
judge's arrival threshold): a clip begun beyond the playback's warp cap leaves the rest of its miss
to a re-plan, as the executor's ``missed_start`` does."""


class Status(str, Enum):
    IDLE = "idle"
    PLANNING = "planning"
    MOVING = "moving"
    ARRIVING = "arriving"
    ARRIVED = "arrived"
    WAITING = "waiting"
    FAILED = "failed"


@dataclass
class Playing:
    action: Action
    started: bool = False
    """Whether the player has begun it (``playback.Player.begin``)."""
    clip: ClipStart | None = None
    """How a non-transfer clip plays (``playback.Rules.start_clip``, from where the character was), once
    it has started."""


@dataclass
class Agent:
    """One character's locomotion interface."""

    id: int
    level: Level
    planner: Planner
    options: ProcessOptions
    scheduler: Scheduler
    position: Point
    heading: float = 0.0
    debounce_frames: int = 10
    status: Status = Status.IDLE
    reason: str = ""
    log: list[tuple[int, str]] = field(default_factory=list)
    forced_stops: int = 0
    arrivals: int = 0
    off_goal_replans: int = 0
    """Plans that played out more than ``ARRIVAL_TOLERANCE_M`` from the goal, re-planned from there to it."""
    request_frames: list[int] = field(default_factory=list)
    latencies: list[int] = field(default_factory=list)
    """Frames from a request to the first clip of its plan."""
    path_latencies: list[int] = field(default_factory=list)
    """Frames from a request to its path (the path taken; a moving character's first clip of it
    may be planned later, when its look-ahead reaches the new path)."""
    paths: int = 0
    """Paths found (and taken)."""
    path_restarts: int = 0
    """Paths searched again because the plan had moved past their origin when they arrived."""
    path_costs: PathCosts = field(default_factory=PathCosts)
    """What path slices cost on this level (shared by a crowd's agents)."""
    path_searches: PathSearches | None = None
    """The level's batched path searches (shared by a crowd's agents: one compiled call answers
    several agents' searches); None: each path searches by a ``Query`` of its own (the same paths)."""
    extents: Extents | None = None
    """Half-extents path ends are located with (``PathQuery``; None: the default)."""
    rules: Rules | None = None
    """The playback rules the clips move by (shared by a crowd's agents; made from the planner's
    tables when not given)."""
    feet: bool = True
    """Whether playback pins the planted feet by IK each frame (``playback.Player``'s ``feet``): a crowd
    whose feet nothing reads leaves it off (the same positions and headings, a quarter of a transfer
    frame's cost less)."""

    def __post_init__(self) -> None:
        if self.rules is None:
            self.rules = Rules(self.planner.t)
        self.state = CharacterState(self.planner.t.default_state, self.position, self.heading, self.heading, False)
        self.goal: Point | None = None
        self.off_goal_for: Point | None = None
        """The goal a played-out plan was last re-planned to (``_played_out``: once a goal)."""
        self.goal_at: tuple[Point, Location] | None = None
        """The goal and where it lies on the level, located when the request was accepted (Detour's
        ``requestMoveTarget`` takes the target's polygon too): the path job does not locate it again."""
        self.standing_at: tuple[Point, Location] | None = self._locate(self.position, "start")
        """Where the agent stands and where that lies on the level, located when it was placed
        (Detour's ``addAgent``); None once it has moved (its path's first slice locates the origin)."""
        self.points: list[Point] = []
        self.flags: list[frozenset[str]] = []
        self.segments: list[Segment] = []
        self.next_segment = 0
        self.queue: list[Playing] = []
        self.stack_asked: StackRequest | None = None
        self.path_job: Job | None = None
        self.path_work: PathJob | None = None
        self.searched_from: Point | None = None
        """Where the last path search began (``_origin`` when its ends were read)."""
        self.pending_since: int | None = None
        self.answered_by_stack = False
        self.frame = 0
        self.player = pb.Player(self.rules, self.position, self.heading, self.state.state, self.feet)
        """What moves the character, frame by frame: the executor's playback (``playback.Player``)."""
        self.step: pb.Step | None = None
        """The last frame played (position, heading, feet)."""
        self.previous: Action | None = None
        """The action played before the queue's head (a transfer reads the corner it starts at)."""
        self.clock = 0.0
        """Time given to ``update`` not yet played as a frame of the rules' ``dt``."""

    # -- requests ---------------------------------------------------------------------------------
    def request(self, goal: Point, frame: int) -> tuple[bool, str]:
        """Ask to go to ``goal`` (plan coordinates). Returns (accepted, reason)."""
        self.frame = frame
        if not self.level.polygons_at(goal):
            reason = f"navigation: the goal ({goal[0]:.2f}, {goal[1]:.2f}) is off the walkable area"
            self._say(f"rejected request: {reason}")
            return False, reason
        self.goal_at = self._locate(goal, "goal")
        if self.path_job is not None and self.pending_since is not None and \
                (frame - self.pending_since <= self.debounce_frames or
                 (self.path_work is not None and not self.path_work.started)):
            # Within the debounce window, or while the pending search has not begun: the pending
            # job keeps its place in the queue and searches for the new goal (it reads the goal
            # when it starts); the wait is counted from the first request still unanswered.
            self.goal = goal
            self._say(f"debounced: the pending request now goes to ({goal[0]:.2f}, {goal[1]:.2f})")
            if self.path_work is not None and self.path_work.started:  # its search began: begin again
                self.scheduler.cancel(self.id, Priority.PATH)
                self._submit_path()
            return True, "debounced"
        self.goal = goal
        self.pending_since = frame
        self.request_frames.append(frame)
        moving = self.state.moving or bool(self.queue)
        if moving and self.segments:
            # Keep what plays now and the path to the current segment's end; replace the tail.
            self._say("new goal while moving: keeping the current stack, replacing the path after it")
        else:
            self._set_status(Status.PLANNING)
        self.scheduler.cancel(self.id, Priority.PATH)
        self._submit_path()
        return True, "accepted"

    def _submit_path(self) -> None:
        self.path_work = PathJob(self.level, self._ends, self.options, self.path_costs, deliver=self._path_found,
                                 fail=self._path_failed, extents=self.extents, searches=self.path_searches)
        self.path_job = Job(Priority.PATH, self.id, self.path_work.run, units=1.0, label="path",
                            cost_ms=self.path_work.cost_ms)
        self.path_work.entry = self.path_job
        self.scheduler.submit(self.path_job)

    def _locate(self, point: Point, what: str) -> tuple[Point, Location] | None:
        """``point`` and its location, found as a path job locates its ends (None where that fails:
        the job will locate it again and fail with the reason)."""
        try:
            return point, locate(self.level, (float(point[0]), float(point[1])), None, what, self.extents)
        except NavigationError:
            return None

    def _ends(self) -> tuple[Point | Location, Point | Location, int]:
        """A path's ends when its search starts, located where the agent already knows them."""
        origin, kept = self._origin()
        self.searched_from = origin
        assert self.goal is not None
        start: Point | Location = origin
        if self.standing_at is not None and kept < 0 and self.standing_at[0] == origin:
            start = self.standing_at[1]
        goal: Point | Location = self.goal
        if self.goal_at is not None and self.goal_at[0] == goal:
            goal = self.goal_at[1]
        return start, goal, kept

    def _origin(self) -> tuple[Point, int]:
        """Where a new path starts, and how many segments are kept (-1: none): where the agent stands,
        or, while moving, where the kept plan (the stacks queued) really leaves the character. A kept
        plan that ends standing leaves it at the end of its segment (the corner); one that ends moving
        (a turning clip, a corner passed along an arc, any end with ``offset > 0``) has committed the
        character to the next leg of the old path, at its heading: the new path starts further along
        that leg (``_leave_point``), so that the first new stack goes on from where the kept one ends
        and turns (or stops and turns) into the new path at a corner it has room for."""
        if self.segments and self.next_segment > 0 and self.queue:
            k = self.next_segment
            if self.state.moving and k < len(self.segments):
                return self._leave_point(self.segments[k]), k
            return self.segments[k - 1].end, k
        return self.position, -1

    def _leave_point(self, leg: Segment) -> Point:
        """Where a character the kept plan leaves moving on ``leg`` (``state.offset`` into it, at its
        heading) can leave it: past that offset by the room the gait's widest stop or turning clip
        takes and one foot cycle (its phase), or the leg's end where less than ``MIN_PIECE_M`` of it
        would be left; the leg's end for a traversal (a jump: its landing commits to the leg)."""
        core = self.planner.core
        g = self.state.state
        if core.skind[g] != StateKind.TRANSFER or core.tkind[g] != TransferKind.GAIT:
            return leg.end
        room = max([c.before for c in core.stop_columns[g]] + [p.half for p in core.turn_posts[g]], default=math.inf)
        at = self.state.offset + room + float(core.cycle_array[g])
        if not math.isfinite(at) or at >= leg.length - MIN_PIECE_M:
            return leg.end
        return (leg.start[0] + leg.ux * at, leg.start[1] + leg.uy * at)

    def _path_failed(self, reason: str) -> None:
        self.path_job = self.path_work = None
        self._fail(reason)

    def _path_found(self, tail: ProcessedPath, kept: int) -> None:
        """A path job's result: the new path after what is kept (what plays now, to its segment's end)."""
        self.path_job = self.path_work = None
        origin, now = self._origin()
        if now != kept or origin != self.searched_from:  # planned past (or stopped short of) where it starts
            self.path_restarts += 1
            self._say("path arrived after the plan moved on: searching again from the new origin")
            self._submit_path()
            return
        self.paths += 1
        if self.pending_since is not None:
            self.path_latencies.append(self.scheduler.frame - self.pending_since)
        self.answered_by_stack = True  # the request is answered when this path's first stack is planned
        keep_until = self.next_segment
        if kept >= 0 and origin != self.points[keep_until]:
            # The kept plan leaves the character on the old path's next leg: the leg's covered part,
            # to where the new path starts, is a segment of the path (the first new stack's).
            self.points = self.points[:keep_until + 1] + [origin] + tail.points[1:]
            self.flags = self.flags[:keep_until + 1] + tail.flags
        elif kept >= 0:
            self.points = self.points[:keep_until + 1] + tail.points[1:]
            self.flags = self.flags[:keep_until + 1] + tail.flags[1:]
        else:
            self.points, self.flags = list(tail.points), list(tail.flags)
            self.next_segment = 0
        if self.stack_asked is not None:  # asked for the old path's segments
            self.scheduler.cancel(self.id, Priority.MOVING_STACK)
            self.scheduler.cancel(self.id, Priority.IDLE_STACK)
            self.stack_asked = None
        if len(self.points) < 2:
            self.segments = []
            self._set_status(Status.ARRIVED)
            return
        if kept >= 0:  # the kept segments are the same tuples (their points and flags did not change)
            self.segments = self.segments[:keep_until] + Segment.chain(self.points, self.flags, keep_until)
        else:
            self.segments = Segment.chain(self.points, self.flags)
        self._say(f"path of {len(self.points)} points ({len(tail.points)} new)")
        if not self.queue or self._queued_s() < LOOKAHEAD_S:
            self._ask_stack()

    def _ask_stack(self) -> None:
        if self.next_segment >= len(self.segments) or self.stack_asked is not None:
            return
        self.stack_asked = StackRequest(self.id, self.state, self.segments, self.next_segment, self._stack_done,
                                        moving=bool(self.state.moving))
        self.scheduler.request_stack(self.stack_asked)

    def _stack_done(self, plan: SegmentPlan) -> None:
        self.stack_asked = None
        self.queue += [Playing(a) for a in plan.actions]
        if self.queue and self.queue[0].started and self.queue[0].action.kind == ActionKind.TRANSFER:
            self.player.ahead(*self._ahead())  # a transfer playing now reads the actions after it again
        self.state = plan.end
        self.next_segment += 1
        if self.answered_by_stack and self.pending_since is not None and self.path_job is None:
            self.latencies.append(self.scheduler.frame - self.pending_since)
            self.pending_since = None
        self.answered_by_stack = False
        last = self.next_segment >= len(self.segments)
        self._set_status(Status.ARRIVING if last else Status.MOVING)

    def _queued_s(self) -> float:
        if not self.queue:
            return 0.0
        head = self.queue[0]
        rest = sum(p.action.duration for p in self.queue[1:])
        return rest + (self.player.left_s() if head.started else head.action.duration)

    # -- playing ------------------------------------------------------------------------------------
    def update(self, frame: int, dt: float) -> None:
        """Advance the clips by ``dt`` (frames of the rules' ``dt``: the executor's playback); ask for
        the next stack ahead of time; stop if it is late."""
        self.frame = frame
        if self.queue:
            assert self.rules is not None
            self.clock += dt
            while self.queue and self.clock >= self.rules.dt * (1.0 - 1e-9):
                self.clock -= self.rules.dt
                self._play_frame()
            if self._queued_s() < LOOKAHEAD_S and self.next_segment < len(self.segments):
                self._ask_stack()
            if not self.queue:
                self.clock = 0.0
                if self.next_segment >= len(self.segments):
                    self._played_out()
                elif self.state.moving:
                    self._forced_stop()
        elif self.status is Status.WAITING and self.stack_asked is None and self.next_segment < len(self.segments):
            self._ask_stack()

    def _played_out(self) -> None:
        """The last stack has played: arrived where the character stands within ``ARRIVAL_TOLERANCE_M``
        of the goal; further off (a clip begun beyond the warp cap, the rest of its miss kept), the
        rest is planned from where it stands, once a goal (then it is arrived, the miss said)."""
        off = math.dist(self.position, self.goal) if self.goal is not None else 0.0
        if off <= ARRIVAL_TOLERANCE_M or self.off_goal_for == self.goal:
            self._set_status(Status.ARRIVED, f"{off:.2f} m off the goal" if off > ARRIVAL_TOLERANCE_M else "")
            return
        assert self.goal is not None
        self.off_goal_replans += 1
        self.off_goal_for = self.goal
        self._say(f"played out {off:.2f} m off the goal: planning the rest from here")
        self.request(self.goal, self.frame)

    def _ahead(self) -> tuple[list[Action], int]:
        """The actions from the one played before the queue's head on, and the head's index in them."""
        actions = [p.action for p in self.queue]
        if self.previous is None:
            return actions, 0
        return [self.previous, *actions], 1

    def _play_frame(self) -> None:
        """One frame of the queue's head (``playback.Player``, as the executor plays it): an action
        begins from where the character is when the one before it has played out."""
        p = self.player
        while self.queue:
            head = self.queue[0]
            if not head.started:
                head.clip = p.begin(*self._ahead())
                head.started = True
            if not p.done():
                break
            self._finish()
        if not self.queue:
            return
        self.step = p.step()
        self.position, self.heading = p.pos, p.heading
        self.standing_at = None
        if p.done():
            self._finish()

    def _finish(self) -> None:
        self.player.end()
        self.previous = self.queue.pop(0).action

    def _forced_stop(self) -> None:
        """The next stack is late: stop on the spot and wait idle (the late job is re-planned from idle)."""
        self.forced_stops += 1
        t = self.planner.t
        c = t.clips
        gait = self.state.state
        stops = [i for i in range(len(t.clip_names)) if c["kind"][i] == ClipKind.POSTTRANSFER and c["from"][i] == gait
                 and t.states["kind"][int(c["to"][i])] == StateKind.STANCE]
        stance = int(c["to"][min(stops, key=lambda i: float(c["space"][i]))]) if stops else t.default_state
        self.scheduler.cancel(self.id, Priority.MOVING_STACK)
        self.stack_asked = None
        seg = self.segments[self.next_segment]
        # where it is: at the segment's start, or past it when the last stack ended in a clip that
        # carries into the segment (a turning clip); it was moved back to the start, up to metres
        here = self.position
        dx, dy = seg.end[0] - seg.start[0], seg.end[1] - seg.start[1]
        length = math.hypot(dx, dy)
        offset = 0.0 if length <= 0 else \
            min(max(((here[0] - seg.start[0]) * dx + (here[1] - seg.start[1]) * dy) / length, 0.0), length)
        self.standing_at = None
        self.state = CharacterState(stance, here, self.heading, self.heading, False, 0.0, offset)
        assert self.rules is not None
        self.player = pb.Player(self.rules, here, self.heading, stance, self.feet)  # standing: all anew
        self.previous = None
        self._say("next stack late: stopped on the spot, waiting idle")
        self._set_status(Status.WAITING)
        self._ask_stack()

    # -- status -------------------------------------------------------------------------------------
    def _set_status(self, status: Status, reason: str = "") -> None:
        if status is Status.ARRIVED and self.status is not Status.ARRIVED:
            self.arrivals += 1
        if status is not self.status:
            self._say(f"status {self.status.value} -> {status.value}" + (f" ({reason})" if reason else ""))
        self.status, self.reason = status, reason

    def _fail(self, reason: str) -> None:
        self._set_status(Status.FAILED, reason)

    def _say(self, message: str) -> None:
        self.log.append((self.frame, message))

    def distance_to_goal(self) -> float:
        return math.dist(self.position, self.goal) if self.goal is not None else 0.0
