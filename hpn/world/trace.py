"""Execution traces as plain data: frames that can be saved, loaded and replayed without pymunk."""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path


@dataclass(frozen=True, slots=True)
class BodyPose:
    """One object in one frame: its box (centre, size, angle) and attributes."""

    name: str
    x: float
    y: float
    angle: float
    width: float
    height: float
    clean: bool
    cooked: bool


@dataclass(frozen=True, slots=True)
class Frame:
    """The kitchen at simulated time ``t``.

    ``step`` is the number of the primitive running (1-based, 0 before the
    first), ``label`` what is running (the plan step and its level when the
    executive says so, else the command).
    """

    t: float
    step: int
    label: str
    bodies: tuple[BodyPose, ...]
    gripper: tuple[float, float]
    held: str | None


def save_frames(path: str | Path, frames: list[Frame], meta: dict | None = None) -> None:
    """Write frames (and optional metadata, e.g. the counter and regions) as JSON."""
    doc = {"meta": meta or {}, "frames": [asdict(f) for f in frames]}
    Path(path).write_text(json.dumps(doc))


def load_frames(path: str | Path) -> tuple[list[Frame], dict]:
    """Read frames written by :func:`save_frames`; returns (frames, metadata)."""
    doc = json.loads(Path(path).read_text())
    frames = [
        Frame(f["t"], f["step"], f["label"], tuple(BodyPose(**b) for b in f["bodies"]),
              (f["gripper"][0], f["gripper"][1]), f["held"])
        for f in doc["frames"]
    ]
    return frames, doc["meta"]
