"""A batch's plans read back as arrays: every character's action stack and the state it ends in.

``BatchPlan.plans()`` makes the planner's objects (``SegmentPlan``, ``Action``), some 14 us a
character; a runtime that plans a thousand characters a frame reads ``BatchPlan.stacks()`` instead:
one ``Stacks`` of flat arrays, character k's actions at rows ``first[k]`` to ``first[k] + count[k] - 1``
with every field an ``Action`` has except the note for people (kinds as codes: ``ACTION_KINDS``,
``ends.KIND_OF_CODE``), and the end states and goals as arrays. The values are the objects' values,
float for float (a test holds them equal); ``Stacks.action(row)`` makes one row an ``Action``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..kinds import ActionKind, EndKind
from .ends import AFTER_OF_CODE, KIND_OF_CODE, STOP, After
from .model import Action, CharacterState
from .numeric import wrap_array

if TYPE_CHECKING:
    from .batch import BatchPlan

PLAN_MOVING, PLAN_DIRECT, PLAN_START, PLAN_FAILSAFE = 0, 1, 2, 3
"""What a vectorised plan is: the end of a transfer, a step from a stance, a start from a stance,
the fail-safe."""

ACTION_KINDS: tuple[ActionKind, ...] = tuple(ActionKind)
"""``Stacks.kind`` codes: the index of the ``ActionKind``."""
_KIND = {k: i for i, k in enumerate(ACTION_KINDS)}
_END = {k: i for i, k in enumerate(KIND_OF_CODE)}
_FOOT = {None: -1, "left": 0, "right": 1}
_AFTERS = list(After)
_AFTER_OF_CODE = np.array([_AFTERS.index(a) for a in AFTER_OF_CODE], dtype=np.int64)
_STANDING, _SAME_GAIT, _CLIP_GAIT, _TRAVERSAL = (_AFTERS.index(a) for a in (After.STANDING, After.SAME_GAIT,
                                                                              After.CLIP_GAIT, After.TRAVERSAL))
# (After.SLOWER_GAIT is never vectorised: a slowed-down segment is planned one at a time, read from its objects)
FIELDS = ("kind", "clip", "start_x", "start_y", "end_x", "end_y", "heading_in", "heading_out", "trigger_at",
          "speed_scale", "playback_rate", "duration", "segment", "foot", "end_kind", "turn_warp_deg",
          "start_correction_deg", "step_stretch")
_INT = {"kind", "clip", "segment", "foot", "end_kind"}
# where a character's actions come, in order: a stance change, up to three turns in place, the start,
# the transfer, the end clip, a not-final stop's follow-up (the fail-safe and the plans made one at a
# time are read from their objects)
ROUTE, TURN0, START, TRANSFER, END, THEN, STEP = 0, 1, 4, 5, 6, 7, 8


@dataclass(frozen=True)
class Stacks:
    """Every character's action stack (flat arrays, by ``FIELDS``) and end state."""

    first: np.ndarray
    count: np.ndarray
    columns: dict[str, np.ndarray]
    """The actions' fields: codes for kind (``ACTION_KINDS``), end kind (-1 none, else
    ``ends.KIND_OF_CODE``), foot (-1 none, 0 left, 1 right), clip (-1: a transfer's gait has no loop clip)."""
    end_state: np.ndarray
    end_x: np.ndarray
    end_y: np.ndarray
    end_heading: np.ndarray
    end_moving: np.ndarray
    end_phase: np.ndarray
    end_offset: np.ndarray
    goal: np.ndarray
    """By ``ends.KIND_OF_CODE``."""
    cost: np.ndarray
    names: list[str]
    """Clip names, by clip index."""
    loop_names: list[str]
    """A transfer's clip name by its gait (a gait with no loop clip: the gait's name)."""
    gait_of_row: np.ndarray
    """Transfers: their gait (else -1)."""

    def action(self, row: int) -> Action:
        """One row as an ``Action`` (no note)."""
        c = {name: a[row].item() for name, a in self.columns.items()}
        kind = ACTION_KINDS[c["kind"]]
        name = self.loop_names[int(self.gait_of_row[row])] if kind is ActionKind.TRANSFER else self.names[c["clip"]]
        return Action(kind, name, (c["start_x"], c["start_y"]), (c["end_x"], c["end_y"]), c["heading_in"],
                      c["heading_out"], c["trigger_at"], c["speed_scale"], c["playback_rate"], c["duration"],
                      c["segment"], "", (None, "left", "right")[c["foot"] + 1],
                      None if c["end_kind"] < 0 else KIND_OF_CODE[c["end_kind"]], c["turn_warp_deg"],
                      c["start_correction_deg"], c["step_stretch"])

    def end(self, k: int) -> CharacterState:
        return CharacterState(int(self.end_state[k]), (float(self.end_x[k]), float(self.end_y[k])),
                              float(self.end_heading[k]), float(self.end_heading[k]), bool(self.end_moving[k]),
                              float(self.end_phase[k]), float(self.end_offset[k]))


def _direct_rows(t, clip: np.ndarray, x: np.ndarray, y: np.ndarray, facing: np.ndarray,  # type: ignore[no-untyped-def]
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Where direct clips played from (x, y, facing) end, and the facing after: ``actions.direct_action``'s
    arithmetic (math's cos and sin, element by element, where a clip moves at all)."""
    disp = t.disp_array[clip]
    ex, ey = x.copy(), y.copy()
    moves = ((disp[:, 0] != 0.0) | (disp[:, 1] != 0.0)).nonzero()[0]
    for j in moves.tolist():  # (turns in place move nothing: x + 0.0 is x, whatever the angle)
        fwd, left = t.disp[int(clip[j])]
        r = math.radians(float(facing[j]))
        cos, sin = math.cos(r), math.sin(r)
        ex[j] = float(x[j]) + fwd * cos - left * sin
        ey[j] = float(y[j]) + fwd * sin + left * cos
    return ex, ey, wrap_array(facing + t.turn_array[clip]), moves


def read_stacks(plan: BatchPlan) -> Stacks:  # noqa: PLR0915 - one slot after another, in order
    t = plan.core
    chars, paths, a = plan.chars, plan.paths, plan.arrays
    n = len(plan)
    zeros_i = np.zeros(0, dtype=np.int64)
    kind = a.get("kind", zeros_i)
    vec = plan.vectorised & (kind != PLAN_FAILSAFE) if len(kind) else np.zeros(n, dtype=bool)
    rows: list[tuple[int, np.ndarray, dict[str, np.ndarray | float | int]]] = []  # (slot, owner, fields)

    def add(slot: int, owner: np.ndarray, **fields: np.ndarray | float | int) -> None:
        if len(owner):
            rows.append((slot, owner, fields))  # type: ignore[arg-type]

    seg = paths.first[chars.path] + chars.segment
    heading = paths.heading[seg]
    index = paths.index[seg] if paths.index is not None else chars.segment  # ``Action.segment``
    # the state each vectorised plan starts from: after its stance change, if any
    x, y = chars.position[:, 0].copy(), chars.position[:, 1].copy()
    facing, offset = chars.facing.copy(), chars.offset.copy()
    route = a.get("route_clip")
    if route is not None:
        r = (vec & (route >= 0)).nonzero()[0]
        rc = route[r]
        ex, ey, out, _ = _direct_rows(t, rc, x[r], y[r], facing[r])
        add(ROUTE, r, kind=_KIND[ActionKind.STANCE], clip=rc, start_x=x[r], start_y=y[r], end_x=ex, end_y=ey,
            heading_in=facing[r], heading_out=out, trigger_at=offset[r], speed_scale=1.0, playback_rate=1.0,
            duration=t.duration[rc], segment=index[r], foot=-1, end_kind=-1, turn_warp_deg=0.0,
            start_correction_deg=0.0, step_stretch=1.0)
        hyp = np.array([math.hypot(*t.disp[c]) for c in rc.tolist()])
        x[r], y[r], facing[r], offset[r] = ex, ey, out, offset[r] + hyp
    ux, uy = paths.ux[seg], paths.uy[seg]
    at_x, at_y = paths.start_x[seg] + ux * offset, paths.start_y[seg] + uy * offset
    # a step (after turns in place, if any: the turn slots)
    d = (vec & (kind == PLAN_DIRECT)).nonzero()[0] if len(kind) else zeros_i
    if len(d):
        clip = a["clip"][d]
        sf = facing[d].copy()
        seq = a["turn_seq"][d]
        for j in range(seq.shape[1]):
            q = (seq[:, j] >= 0).nonzero()[0]
            if not len(q):
                continue
            tc = seq[q, j]
            ex, ey, out, _ = _direct_rows(t, tc, at_x[d[q]], at_y[d[q]], sf[q])
            add(TURN0 + j, d[q], kind=_KIND[ActionKind.EXTRA], clip=tc, start_x=at_x[d[q]], start_y=at_y[d[q]],
                end_x=ex, end_y=ey, heading_in=sf[q], heading_out=out, trigger_at=offset[d[q]], speed_scale=1.0,
                playback_rate=1.0, duration=t.duration[tc], segment=index[d[q]], foot=-1, end_kind=-1,
                turn_warp_deg=0.0, start_correction_deg=0.0, step_stretch=1.0)
            sf[q] = out
        stretch = (paths.length[seg[d]] - offset[d]) / np.array([t.step_lengths[c] for c in clip.tolist()])
        add(STEP, d, kind=_KIND[ActionKind.DIRECT], clip=clip, start_x=at_x[d], start_y=at_y[d],
            end_x=paths.end_x[seg[d]], end_y=paths.end_y[seg[d]], heading_in=sf, heading_out=sf,
            trigger_at=offset[d], speed_scale=stretch, playback_rate=1.0, duration=t.duration[clip],
            segment=index[d], foot=-1, end_kind=-1, turn_warp_deg=0.0, start_correction_deg=0.0,
            step_stretch=stretch)
    # starts: the turns in place, then the start clip
    s = (vec & (kind == PLAN_START)).nonzero()[0] if len(kind) else zeros_i
    if len(s):
        sx, sy, sf = at_x[s], at_y[s], facing[s]
        seq = a["turn_seq"][s]
        for j in range(seq.shape[1]):
            q = (seq[:, j] >= 0).nonzero()[0]
            if not len(q):
                continue
            tc = seq[q, j]
            ex, ey, out, _ = _direct_rows(t, tc, sx[q], sy[q], sf[q])
            add(TURN0 + j, s[q], kind=_KIND[ActionKind.EXTRA], clip=tc, start_x=sx[q], start_y=sy[q], end_x=ex,
                end_y=ey, heading_in=sf[q], heading_out=out, trigger_at=offset[s[q]], speed_scale=1.0,
                playback_rate=1.0, duration=t.duration[tc], segment=index[s[q]], foot=-1, end_kind=-1,
                turn_warp_deg=0.0, start_correction_deg=0.0, step_stretch=1.0)
            sx[q], sy[q], sf[q] = ex, ey, out
        first = a["start_clip"][s]
        s_pre = t.space_array[first]
        h = heading[s]
        add(START, s, kind=_KIND[ActionKind.PRETRANSFER], clip=first, start_x=at_x[s], start_y=at_y[s],
            end_x=at_x[s] + ux[s] * s_pre, end_y=at_y[s] + uy[s] * s_pre, heading_in=sf, heading_out=h,
            trigger_at=offset[s], speed_scale=1.0, playback_rate=1.0, duration=t.duration[first],
            segment=index[s], foot=t.exit_array[first], end_kind=-1, turn_warp_deg=0.0,
            start_correction_deg=wrap_array((h - sf) - t.direction[first]), step_stretch=1.0)
    # the transfer and the end clip (moving characters and starts)
    m = (vec & ((kind == PLAN_MOVING) | (kind == PLAN_START))).nonzero()[0] if len(kind) else zeros_i
    gait_of: dict[int, np.ndarray] = {}
    if len(m):
        g = chars.state[m].copy()
        started = kind[m] == PLAN_START
        if started.any():  # (a batch of moving characters alone has no start clips)
            g[started] = t.dst_array[a["start_clip"][m[started]]]
        goal = a["goal"][m]
        after = _AFTER_OF_CODE[goal]
        has = a["has_transfer"][m]
        tr = has.nonzero()[0]
        loop_ids = np.array(t.loop_clip + [-1], dtype=np.int64)
        add(TRANSFER, m[tr], kind=_KIND[ActionKind.TRANSFER], clip=loop_ids[g[tr]], start_x=a["tr_start_x"][m[tr]],
            start_y=a["tr_start_y"][m[tr]], end_x=a["tr_end_x"][m[tr]], end_y=a["tr_end_y"][m[tr]],
            heading_in=heading[m[tr]], heading_out=heading[m[tr]], trigger_at=a["tr_at"][m[tr]],
            speed_scale=a["speed_scale"][m[tr]], playback_rate=a["playback_rate"][m[tr]],
            duration=a["tr_duration"][m[tr]], segment=index[m[tr]], foot=-1,
            end_kind=np.where(after[tr] == _SAME_GAIT, goal[tr], -1), turn_warp_deg=0.0, start_correction_deg=0.0,
            step_stretch=1.0)
        gait_of[TRANSFER] = g[tr]
        e = (after != _SAME_GAIT).nonzero()[0]
        me = m[e]
        clip = a["clip"][me]
        ge, ae = goal[e], after[e]
        px = np.where(has[e], a["tr_end_x"][me], a["tr_start_x"][me])
        py = np.where(has[e], a["tr_end_y"][me], a["tr_start_y"][me])
        jump = ae == _TRAVERSAL
        ex = np.where(jump, paths.end_x[seg[me]], a["post_end_x"][me])
        ey = np.where(jump, paths.end_y[seg[me]], a["post_end_y"][me])
        add(END, me, kind=_KIND[ActionKind.POSTTRANSFER], clip=clip, start_x=px, start_y=py, end_x=ex, end_y=ey,
            heading_in=heading[me], heading_out=np.where(jump, heading[me], a["post_heading_out"][me]),
            trigger_at=a["trigger"][me], speed_scale=1.0, playback_rate=a["playback_rate"][me],
            duration=t.duration[clip], segment=index[me], foot=t.entry_array[clip], end_kind=ge,
            turn_warp_deg=np.where(ae == _CLIP_GAIT, a["warp"][me], 0.0), start_correction_deg=0.0,
            step_stretch=np.where(ae == _STANDING, a["stretch"][me], 1.0))
        f = ((ae == _STANDING) & (a["then_clip"][me] >= 0)).nonzero()[0]
        if len(f):
            mf, fc = me[f], a["then_clip"][me[f]]
            ex, ey, out, _ = _direct_rows(t, fc, a["post_end_x"][mf], a["post_end_y"][mf], heading[mf])
            then_len = np.array([t.then_len[c] for c in clip[f].tolist()])
            add(THEN, mf, kind=_KIND[ActionKind.DIRECT], clip=fc, start_x=a["post_end_x"][mf],
                start_y=a["post_end_y"][mf], end_x=ex, end_y=ey, heading_in=heading[mf], heading_out=out,
                trigger_at=paths.length[seg[mf]] - then_len, speed_scale=1.0, playback_rate=1.0,
                duration=t.duration[fc], segment=index[mf], foot=-1, end_kind=-1, turn_warp_deg=0.0,
                start_correction_deg=0.0, step_stretch=1.0)
    # the rest from their objects: the fail-safe, and the characters planned one at a time
    end = {name: np.zeros(n, dtype=dt) for name, dt in (("end_state", np.int64), ("end_x", float),
                                                         ("end_y", float), ("end_heading", float),
                                                         ("end_moving", bool), ("end_phase", float),
                                                         ("end_offset", float))}
    goals, costs = np.zeros(n, dtype=np.int64), np.zeros(n)
    if len(kind):
        for name in end:
            end[name][vec] = a[name][vec]
        goals[vec] = np.where(kind[vec] == PLAN_DIRECT, STOP, a.get("goal", np.zeros(n, dtype=np.int64))[vec])
        costs[vec] = a["cost"][vec]
    objects = (~vec).nonzero()[0].tolist()
    extra_rows: list[tuple[int, int, Action]] = []
    for k in objects:
        sp = plan.segment_plan(k)
        e_ = sp.end
        end["end_state"][k], end["end_x"][k], end["end_y"][k] = e_.state, e_.position[0], e_.position[1]
        end["end_heading"][k], end["end_moving"][k] = e_.facing, e_.moving
        end["end_phase"][k], end["end_offset"][k] = e_.phase, e_.offset
        goals[k], costs[k] = _END[EndKind(sp.goal)], sp.cost
        extra_rows += [(k, j, act) for j, act in enumerate(sp.actions)]
    # every row at its place: a character's rows come slot by slot (at most one row per character in
    # each slot, added in the actions' order), its objects' rows in their order
    count = np.zeros(n, dtype=np.int64)
    for _slot, who, _fields in rows:
        count[who] += 1
    if extra_rows:
        np.add.at(count, np.array([k for k, _j, _a in extra_rows], dtype=np.int64), 1)
    first = np.zeros(n, dtype=np.int64)
    if n > 1:
        np.cumsum(count[:-1], out=first[1:])
    total = int(count.sum())
    columns = {f: np.empty(total, dtype=np.int64 if f in _INT else np.float64) for f in FIELDS}
    gait_of_row = np.full(total, -1, dtype=np.int64)
    filled = first.copy()
    for slot, who, fields in rows:
        at = filled[who]
        filled[who] += 1
        if slot == TRANSFER:
            gait_of_row[at] = gait_of[TRANSFER]
        for f in FIELDS:
            columns[f][at] = fields[f]
    if extra_rows:
        names = {name: i for i, name in enumerate(t.names)}
        at = np.array([int(first[k]) + j for k, j, _a in extra_rows], dtype=np.int64)
        gait_of_row[at] = [t.loop_names.index(act.clip) if act.kind is ActionKind.TRANSFER
                           and act.clip in t.loop_names else -1 for _k, _j, act in extra_rows]
        values: dict[str, list] = {f: [] for f in FIELDS}
        for _k, _j, act in extra_rows:
            values["kind"].append(_KIND[ActionKind(act.kind)])
            values["clip"].append(names.get(act.clip, -1))
            values["start_x"].append(act.start[0])
            values["start_y"].append(act.start[1])
            values["end_x"].append(act.end[0])
            values["end_y"].append(act.end[1])
            for f in ("heading_in", "heading_out", "trigger_at", "speed_scale", "playback_rate", "duration",
                      "segment", "turn_warp_deg", "start_correction_deg", "step_stretch"):
                values[f].append(getattr(act, f))
            values["foot"].append(_FOOT[act.foot])
            values["end_kind"].append(-1 if act.end_kind is None else _END[EndKind(act.end_kind)])
        for f in FIELDS:
            columns[f][at] = values[f]
    return Stacks(first, count, columns, end["end_state"], end["end_x"], end["end_y"], end["end_heading"],
                  end["end_moving"], end["end_phase"], end["end_offset"], goals, costs, list(t.names),
                  list(t.loop_names), gait_of_row)


__all__ = ["ACTION_KINDS", "FIELDS", "Stacks", "read_stacks"]
