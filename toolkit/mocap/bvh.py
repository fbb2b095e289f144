"""BVH import: the hierarchy, its channels in any rotation order, and forward kinematics.

A small numpy importer rather than a library: on PyPI, ``bvh`` only parses (no forward kinematics),
``bvhio`` builds a tree of per-joint transform objects instead of arrays over frames, and the
pandas-based PyMO is not published there. This one reads a 1,000-frame, 30-joint clip and computes
every joint's world position for every frame in milliseconds, and reports malformed files with
their line.

Position channels replace a joint's OFFSET (real files repeat frame 0's position in the root's
OFFSET, or carry 6 channels on every joint with positions equal to their offsets). Rotations are
applied in the order the CHANNELS line lists them (intrinsic), degrees.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError

MAX_BVH_BYTES = 128 * 1024 * 1024
"""Largest BVH file read: ~12 minutes of a 30-joint skeleton at 120 fps (clips last seconds); a 142 MB
file measures in 7 s of CPU and 0.8 GB, so 512 MiB took ~25 s and ~3 GB."""
MIN_FRAME_TIME = 1e-4
MAX_FRAME_TIME = 10.0
_AXES = {"X": 0, "Y": 1, "Z": 2}


class BvhError(InputError):
    """A BVH file that cannot be read (with its line)."""


@dataclass
class Joint:
    name: str
    parent: int
    offset: np.ndarray
    channels: list[str]
    end_site: bool = False
    children: list[int] = field(default_factory=list)


@dataclass
class Motion:
    """A parsed BVH clip: joints (end sites included, as channel-less joints) and channel data."""

    file: str
    joints: list[Joint]
    frame_time: float
    data: np.ndarray
    """(frames, channels) as written."""
    channel_index: list[list[int]]
    """Per joint: the columns of ``data`` holding its channels."""

    @property
    def frames(self) -> int:
        return int(self.data.shape[0])

    @property
    def fps(self) -> float:
        return 1.0 / self.frame_time

    def index(self, name: str) -> int:
        for i, j in enumerate(self.joints):
            if j.name == name:
                return i
        raise KeyError(name)

    def world_positions(self) -> np.ndarray:
        """(frames, joints, 3) world positions in file units, vectorised over frames.

        Rotations compose as quaternions (element-wise on arrays of frames): on stacks of 3 x 3
        matrices numpy's batched matmul is several times slower.
        """
        n = self.frames
        count = len(self.joints)
        quat = np.empty((count, 4, n))
        pos = np.empty((count, 3, n))
        for j, joint in enumerate(self.joints):
            cols = self.channel_index[j]
            local_t = np.repeat(joint.offset[:, None], n, axis=1)
            local_q: np.ndarray | None = None  # None: no rotation yet (identity)
            for name, col in zip(joint.channels, cols, strict=True):
                axis = _AXES[name[0].upper()]
                values = self.data[:, col]
                if name.lower().endswith("position"):
                    local_t[axis] = values
                else:
                    half = np.radians(values) * 0.5
                    c, s = np.cos(half), np.sin(half)
                    if local_q is None:
                        local_q = np.zeros((4, n))
                        local_q[0], local_q[1 + axis] = c, s
                    else:
                        local_q = _qmul_axis(local_q, c, s, axis)
            if joint.parent < 0:
                if local_q is None:
                    quat[j] = 0.0
                    quat[j, 0] = 1.0
                else:
                    quat[j] = local_q
                pos[j] = local_t
            else:
                p = joint.parent
                quat[j] = quat[p] if local_q is None else _qmul(quat[p], local_q)
                pos[j] = pos[p] + _qrotate(quat[p], local_t)
        return pos.transpose(2, 0, 1)


def _qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    out = np.empty_like(a)
    out[0] = w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2
    out[1] = w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2
    out[2] = w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2
    out[3] = w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2
    return out


def _qmul_axis(a: np.ndarray, c: np.ndarray, s: np.ndarray, axis: int) -> np.ndarray:
    """``a`` times the rotation (c, s along one axis): the general product with its zero terms dropped."""
    w, x, y, z = a
    out = np.empty_like(a)
    if axis == 0:
        out[0], out[1], out[2], out[3] = w * c - x * s, w * s + x * c, y * c + z * s, z * c - y * s
    elif axis == 1:
        out[0], out[1], out[2], out[3] = w * c - y * s, x * c - z * s, w * s + y * c, z * c + x * s
    else:
        out[0], out[1], out[2], out[3] = w * c - z * s, x * c + y * s, y * c - x * s, w * s + z * c
    return out


def _qrotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors ``v`` (3, n) by unit quaternions ``q`` (4, n): v + w t + u x t with t = 2 u x v."""
    w, ux, uy, uz = q
    vx, vy, vz = v
    tx = 2.0 * (uy * vz - uz * vy)
    ty = 2.0 * (uz * vx - ux * vz)
    tz = 2.0 * (ux * vy - uy * vx)
    out = np.empty_like(v)
    out[0] = vx + w * tx + (uy * tz - uz * ty)
    out[1] = vy + w * ty + (uz * tx - ux * tz)
    out[2] = vz + w * tz + (ux * ty - uy * tx)
    return out


def read_bvh_bytes(path: str | Path) -> bytes:
    """A BVH file's bytes: regular files only, the size checked before anything is read."""
    from ..io import read_input

    return read_input(path, "BVH file", MAX_BVH_BYTES, BvhError)


def load_bvh(path: str | Path) -> Motion:
    return decode_bvh(read_bvh_bytes(path), str(path))


def decode_bvh(raw: bytes, path: str) -> Motion:
    if b"\x00" in raw[:4096]:
        raise BvhError(f"{path}: binary file, not BVH text")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    return parse_bvh(text, str(path))


def parse_bvh(text: str, file: str = "<bvh>") -> Motion:
    lines = text.splitlines()
    joints: list[Joint] = []
    channel_index: list[list[int]] = []
    stack: list[int] = []
    n_channels = 0
    i = 0

    def err(line_no: int, message: str) -> BvhError:
        return BvhError(f"{file}:{line_no}: {message}")

    while i < len(lines) and not lines[i].strip():
        i += 1
    if i >= len(lines) or lines[i].strip() != "HIERARCHY":
        raise err(i + 1, "expected HIERARCHY on the first line")
    i += 1
    pending: Joint | None = None
    while i < len(lines):
        words = lines[i].split()
        ln = i + 1
        i += 1
        if not words:
            continue
        head = words[0]
        if head in ("ROOT", "JOINT", "End"):
            if head == "ROOT" and joints:
                raise err(ln, "only one ROOT is supported")
            name = " ".join(words[1:]) if head != "End" else f"{joints[stack[-1]].name}_end" if stack else "end"
            if head != "ROOT" and not stack:
                raise err(ln, f"{head} outside a joint")
            pending = Joint(name=name or f"joint{len(joints)}", parent=stack[-1] if stack else -1,
                            offset=np.zeros(3), channels=[], end_site=head == "End")
        elif head == "{":
            if pending is None:
                raise err(ln, "'{' without a joint")
            joints.append(pending)
            channel_index.append([])
            if pending.parent >= 0:
                joints[pending.parent].children.append(len(joints) - 1)
            stack.append(len(joints) - 1)
            pending = None
        elif head == "}":
            if not stack:
                raise err(ln, "unbalanced '}'")
            stack.pop()
        elif head == "OFFSET":
            if not stack:
                raise err(ln, "OFFSET outside a joint")
            try:
                offset = [float(v) for v in words[1:4]]
            except ValueError:
                raise err(ln, f"OFFSET needs three numbers: {lines[ln - 1].strip()!r}") from None
            if len(offset) != 3 or not np.isfinite(offset).all():
                raise err(ln, "OFFSET needs three finite numbers")
            joints[stack[-1]].offset = np.array(offset)
        elif head == "CHANNELS":
            if not stack:
                raise err(ln, "CHANNELS outside a joint")
            try:
                count = int(words[1])
            except (IndexError, ValueError):
                raise err(ln, "CHANNELS needs a count") from None
            names = words[2:]
            if len(names) != count:
                raise err(ln, f"CHANNELS says {count} but names {len(names)}")
            for name in names:
                if name[:1].upper() not in _AXES or not name.lower().endswith(("position", "rotation")):
                    raise err(ln, f"unknown channel {name!r}")
            joints[stack[-1]].channels = names
            channel_index[stack[-1]] = list(range(n_channels, n_channels + count))
            n_channels += count
        elif head == "MOTION":
            break
        else:
            raise err(ln, f"unexpected {head!r} in the hierarchy")
    else:
        raise err(len(lines), "no MOTION section (file cut short?)")
    if stack:
        raise err(i, "the hierarchy is not closed ('}' missing)")
    if not joints:
        raise err(i, "no joints")
    frames = frame_time = None
    while i < len(lines) and (frames is None or frame_time is None):
        words = lines[i].replace(":", " : ").split()
        ln = i + 1
        i += 1
        if not words:
            continue
        try:
            if words[0] == "Frames":
                frames = int(words[-1])
            elif words[0] == "Frame" and words[1] == "Time":
                frame_time = float(words[-1])
            else:
                raise err(ln, f"expected 'Frames:' and 'Frame Time:', got {lines[ln - 1].strip()!r}")
        except (ValueError, IndexError):
            raise err(ln, f"bad number in {lines[ln - 1].strip()!r}") from None
    if frames is None or frame_time is None:
        raise err(i, "'Frames:' or 'Frame Time:' missing")
    if frames <= 0:
        raise err(i, f"{frames} frames is not a clip")
    if not (MIN_FRAME_TIME <= frame_time <= MAX_FRAME_TIME):
        raise err(i, f"Frame Time {frame_time:g} s is not a clip's (expected {MIN_FRAME_TIME:g} to "
                     f"{MAX_FRAME_TIME:g} s: 10,000 to 0.1 frames per second)")
    rows = [(n + 1, line) for n, line in enumerate(lines[i:], start=i) if line.strip()]
    if len(rows) < frames:
        raise err(len(lines), f"the header says {frames} frames but the file has {len(rows)} (cut short?)")
    body = " ".join(line for _, line in rows[:frames])
    with warnings.catch_warnings():
        # fromstring parses in C; on a bad token it stops early (and warns): the size check catches it.
        warnings.simplefilter("ignore")
        try:
            values = np.fromstring(body, dtype=np.float64, sep=" ")
        except ValueError:  # newer numpy raises instead of stopping early
            values = np.zeros(0)
    if values.size != frames * n_channels:
        # Slow path only to say where the problem is.
        for k, (ln, line) in enumerate(rows[:frames]):
            parts = line.split()
            if len(parts) != n_channels:
                raise err(ln, f"frame {k} has {len(parts)} values, the hierarchy has {n_channels} channels")
            try:
                [float(v) for v in parts]
            except ValueError:
                raise err(ln, f"frame {k} has a value that is not a number") from None
        raise err(len(lines), "motion data does not match the hierarchy")
    data = values.reshape(frames, n_channels)
    if not np.isfinite(data).all():
        raise err(i, "motion data holds NaN or infinity")
    return Motion(file, joints, frame_time, data, channel_index)
