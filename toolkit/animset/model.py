"""The animation-set model: plain frozen data, built from a schema-valid document.

The chapter's three data groups: stance information (idle clips, starts, stance changes,
fail-safes), transfer information (loops, speed, foot cycle, limits, posttransfer clips) and
direct transitions; execution-only clip details live apart in ``clips``. Every entry keeps the
data ``path`` it came from, so that a finding about it can name its line.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal, NamedTuple

from ..findings import Path

StateKind = Literal["stance", "transfer"]
Foot = Literal["left", "right"]


class StateRef(NamedTuple):
    """A state of the character: idle in a stance, or moving in a transfer.

    A named tuple rather than a dataclass: states are graph nodes, hashed and compared often.
    """

    kind: StateKind
    name: str

    def __str__(self) -> str:
        return f"{self.kind}:{self.name}"


@dataclass(frozen=True, slots=True)
class Start:
    """A pretransfer clip: idle in ``stance`` to moving in ``transfer``."""

    clip: str
    stance: str
    transfer: str
    direction: float
    space: float
    exit_foot: Foot
    path: Path
    suppress: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class StanceChange:
    clip: str
    stance: str
    to: str
    turn: float
    space: float
    path: Path
    suppress: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class Post:
    """A posttransfer clip: a stop, a turn while moving, or a not-final clip."""

    clip: str
    transfer: str
    to: StateRef
    turn: float
    space: float
    entry_foot: Foot
    final: bool
    then: tuple[str, ...]
    path: Path
    suppress: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class Direct:
    clip: str
    source: StateRef
    to: StateRef
    displacement: tuple[float, float]
    turn: float
    space: float
    path: Path
    suppress: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class Cycle:
    length: float
    left: tuple[float, float]
    right: tuple[float, float]


@dataclass(frozen=True, slots=True)
class Limits:
    speed_scale: tuple[float, float] = (0.9, 1.1)
    playback_rate: tuple[float, float] = (0.9, 1.1)
    rate_change_per_s: float = 0.5
    turn_rate_deg_s: float | None = None
    """Declared turn-rate limit of the loop (None: the planner's default from the speed)."""


@dataclass(frozen=True, slots=True)
class Stance:
    name: str
    idle: tuple[str, ...]
    starts: tuple[Start, ...]
    changes: tuple[StanceChange, ...]
    failsafe_turn: tuple[str, ...]
    failsafe_step: tuple[str, ...]
    path: Path
    suppress: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class Transfer:
    name: str
    stance: str
    kind: Literal["gait", "traversal"]
    loop: tuple[str, ...]
    speed: float
    cycle: Cycle
    limits: Limits
    posts: tuple[Post, ...]
    path: Path
    flag: str | None = None
    distance: float | None = None
    suppress: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class ClipInfo:
    """Execution-only details of one clip."""

    name: str
    duration: float
    loop: bool
    source: str | None
    path: Path
    suppress: tuple[str, ...] = ()
    up: str | None = None
    """Measuring overrides of the source: up axis, metres per unit, root-motion joint."""
    unit_scale: float | None = None
    root: str | None = None


@dataclass(frozen=True, slots=True)
class Settings:
    failsafe_turn_tolerance_deg: float = 30.0
    turn_warp_deg: float = 15.0
    character_radius_m: float = 0.3
    stop_warp: float = 0.2
    failsafe_max_turns: int = 3
    failsafe_step_max_m: float = 1.0
    start_direction_gap_deg: float = 90.0
    turn_angle_gap_deg: float = 90.0
    max_space_m: float = 12.0
    max_accel_mps2: float = 10.0
    min_segment_m: float | None = None
    measure_tolerance: float = 0.25
    measure_turn_tolerance_deg: float = 20.0


Action = Start | StanceChange | Post | Direct


@dataclass(frozen=True, slots=True)
class AnimSet:
    name: str
    default_stance: str
    stances: Mapping[str, Stance]
    transfers: Mapping[str, Transfer]
    direct: tuple[Direct, ...]
    clips: Mapping[str, ClipInfo]
    settings: Settings = field(default_factory=Settings)
    description: str = ""
    file: str = ""

    def actions(self) -> Iterator[Action]:
        """Every entry that plays a clip to move between states, in file order."""
        for stance in self.stances.values():
            yield from stance.starts
            yield from stance.changes
        for transfer in self.transfers.values():
            yield from transfer.posts
        yield from self.direct

    def states(self) -> list[StateRef]:
        return [StateRef("stance", s) for s in self.stances] + [
            StateRef("transfer", t) for t in self.transfers
        ]


def action_source(action: Action) -> StateRef:
    if isinstance(action, Start):
        return StateRef("stance", action.stance)
    if isinstance(action, StanceChange):
        return StateRef("stance", action.stance)
    if isinstance(action, Post):
        return StateRef("transfer", action.transfer)
    return action.source


def action_target(action: Action) -> StateRef:
    if isinstance(action, Start):
        return StateRef("transfer", action.transfer)
    if isinstance(action, StanceChange):
        return StateRef("stance", action.to)
    return action.to


def _pair(value: Any, default: tuple[float, float]) -> tuple[float, float]:
    if isinstance(value, list) and len(value) == 2:
        return (float(value[0]), float(value[1]))
    return default


def _state(value: dict[str, str]) -> StateRef:
    (kind, name), = value.items()
    return StateRef("stance" if kind == "stance" else "transfer", name)


def _rules(entry: Mapping[str, Any]) -> tuple[str, ...]:
    return tuple(entry.get("suppress", ()))


def build(data: Mapping[str, Any], file: str = "", default_name: str = "animset") -> AnimSet:
    """Build the model from data that passed the schema check."""
    stances: dict[str, Stance] = {}
    for sname, s in data["stances"].items():
        base: Path = ("stances", sname)
        starts = tuple(
            Start(clip=e["clip"], stance=sname, transfer=e["transfer"],
                  direction=float(e.get("direction", 0)), space=float(e["space"]),
                  exit_foot=e["exit_foot"], path=(*base, "pretransfer", i), suppress=_rules(e))
            for i, e in enumerate(s.get("pretransfer", ()))
        )
        changes = tuple(
            StanceChange(clip=e["clip"], stance=sname, to=e["to"], turn=float(e.get("turn", 0)),
                         space=float(e["space"]), path=(*base, "changes", i), suppress=_rules(e))
            for i, e in enumerate(s.get("changes", ()))
        )
        fs = s.get("failsafe", {})
        stances[sname] = Stance(name=sname, idle=tuple(s["idle"]), starts=starts, changes=changes,
                                failsafe_turn=tuple(fs.get("turn", ())),
                                failsafe_step=tuple(fs.get("step", ())), path=base,
                                suppress=_rules(s))
    transfers: dict[str, Transfer] = {}
    for tname, t in data.get("transfers", {}).items():
        base = ("transfers", tname)
        posts = tuple(
            Post(clip=e["clip"], transfer=tname, to=_state(e["to"]), turn=float(e.get("turn", 0)),
                 space=float(e["space"]), entry_foot=e["entry_foot"],
                 final=bool(e.get("final", True)), then=tuple(e.get("then", ())),
                 path=(*base, "posttransfer", i), suppress=_rules(e))
            for i, e in enumerate(t.get("posttransfer", ()))
        )
        c = t["cycle"]
        lim = t.get("limits", {})
        limits = Limits(speed_scale=_pair(lim.get("speed_scale"), (0.9, 1.1)),
                        playback_rate=_pair(lim.get("playback_rate"), (0.9, 1.1)),
                        rate_change_per_s=float(lim.get("rate_change_per_s", 0.5)),
                        turn_rate_deg_s=float(lim["turn_rate_deg_s"]) if "turn_rate_deg_s" in lim else None)
        transfers[tname] = Transfer(
            name=tname, stance=t["stance"], kind=t.get("kind", "gait"), loop=tuple(t["loop"]),
            speed=float(t["speed"]),
            cycle=Cycle(length=float(c["length"]), left=_pair(c["left"], (0, 0)),
                        right=_pair(c["right"], (0, 0))),
            limits=limits, posts=posts, path=base, flag=t.get("flag"),
            distance=float(t["distance"]) if "distance" in t else None, suppress=_rules(t))
    direct = tuple(
        Direct(clip=e["clip"], source=_state(e["from"]), to=_state(e["to"]),
               displacement=_pair(e.get("displacement"), (0.0, 0.0)), turn=float(e.get("turn", 0)),
               space=float(e["space"]), path=("direct", i), suppress=_rules(e))
        for i, e in enumerate(data.get("direct", ()))
    )
    clips = {
        name: ClipInfo(name=name, duration=float(c["duration"]), loop=bool(c.get("loop", False)),
                       source=c.get("source"), path=("clips", name), suppress=_rules(c), up=c.get("up"),
                       unit_scale=c.get("unit_scale"), root=c.get("root"))
        for name, c in data["clips"].items()
    }
    settings_data = data.get("settings", {})
    settings = Settings(**{k: v for k, v in settings_data.items()})
    return AnimSet(name=data.get("name", default_name), default_stance=data["default_stance"],
                   stances=stances, transfers=transfers, direct=direct, clips=clips,
                   settings=settings, description=data.get("description", ""), file=file)
