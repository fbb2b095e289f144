"""A played plan's frames as a CSV trace (``locomo simulate --trace``): one row a frame, in the level's
units, for spreadsheets and plotting tools."""

from __future__ import annotations

import csv
import io
from collections.abc import Iterable

from .executor import Frame

TRACE_COLUMNS = ("time_s", "clip", "kind", "x", "y", "heading_deg", "speed_scale", "playback_rate",
                 "left_foot_planted", "right_foot_planted", "foot_phase")


def trace_csv(frames: Iterable[Frame], scale: float = 1.0) -> str:
    """The frames as CSV text with a header of TRACE_COLUMNS: time (s, 4 places), clip and kind,
    position divided by the level's ``scale`` (4 places), heading (degrees, 3 places), speed scale and
    playback rate (4 places), each foot planted as 1 or 0, and the gait's foot-cycle phase
    (``Frame.phase``, 6 places; empty where a clip plays its own feet)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(TRACE_COLUMNS)
    for f in frames:
        writer.writerow([f"{f.t:.4f}", f.clip, f.kind, f"{f.x / scale:.4f}", f"{f.y / scale:.4f}",
                         f"{f.heading:.3f}", f"{f.speed_scale:.4f}", f"{f.playback_rate:.4f}", int(f.left),
                         int(f.right), "" if f.phase is None else f"{f.phase:.6f}"])
    return buffer.getvalue()
