"""Execution traces as plain data: frames that can be saved, loaded and replayed without pymunk."""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from hpn.errors import InvalidTrace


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
    """Write frames (and optional metadata, e.g. the counter and regions) as JSON.

    Raises :class:`~hpn.errors.InvalidTrace` (writing nothing) if a number is not
    finite or the metadata is not JSON data: :func:`load_frames` would refuse the file.
    """
    doc = {"meta": meta or {}, "frames": [asdict(f) for f in frames]}
    try:
        text = json.dumps(doc, allow_nan=False)
    except (TypeError, ValueError) as e:
        raise InvalidTrace(f"{path}: cannot save these frames: {e}") from None
    Path(path).write_text(text)


#: The fields of a frame and of a body in a frames file, in the order save_frames writes them.
_FRAME_KEYS = ("t", "step", "label", "bodies", "gripper", "held")
_BODY_KEYS = ("name", "x", "y", "angle", "width", "height", "clean", "cooked")


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


class _Checker:
    """Validates a decoded frames document; every error names the file and the field."""

    def __init__(self, path: str | Path) -> None:
        self.path = path

    def fail(self, where: str, message: str) -> InvalidTrace:
        return InvalidTrace(f"{self.path}: {where}: {message}")

    def mapping(self, where: str, value: Any, keys: tuple[str, ...]) -> dict:
        if not isinstance(value, dict):
            raise self.fail(where, f"expected an object with keys {', '.join(keys)}, got {_show(value)}")
        for k in keys:
            if k not in value:
                raise self.fail(where, f"missing key {k!r}")
        extra = sorted(set(value) - set(keys))
        if extra:
            raise self.fail(where, f"unexpected key {extra[0]!r}")
        return value

    def finite(self, where: str, value: Any) -> None:
        """Refuse NaN and infinities anywhere inside free-form JSON data (save_frames never writes them)."""
        stack = [(where, value)]
        while stack:
            at, v = stack.pop()
            if isinstance(v, float) and not math.isfinite(v):
                raise self.fail(at, f"expected a finite number, got {v!r}")
            if isinstance(v, dict):
                stack.extend((f"{at}.{k}", x) for k, x in v.items())
            elif isinstance(v, list):
                stack.extend((f"{at}[{i}]", x) for i, x in enumerate(v))

    def number(self, where: str, value: Any, *, positive: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise self.fail(where, f"expected a finite number, got {_show(value)}")
        if positive and value <= 0:
            raise self.fail(where, f"expected a positive number, got {_show(value)}")
        return float(value)

    def list_(self, where: str, value: Any) -> list:
        if not isinstance(value, list):
            raise self.fail(where, f"expected a list, got {_show(value)}")
        return value

    def string(self, where: str, value: Any, *, empty: bool = True) -> str:
        if not isinstance(value, str) or (not empty and not value):
            raise self.fail(where, f"expected a {'' if empty else 'non-empty '}string, got {_show(value)}")
        return value

    def boolean(self, where: str, value: Any) -> bool:
        if not isinstance(value, bool):
            raise self.fail(where, f"expected true or false, got {_show(value)}")
        return value

    def body(self, where: str, value: Any) -> BodyPose:
        b = self.mapping(where, value, _BODY_KEYS)
        return BodyPose(
            self.string(f"{where}.name", b["name"], empty=False),
            self.number(f"{where}.x", b["x"]),
            self.number(f"{where}.y", b["y"]),
            self.number(f"{where}.angle", b["angle"]),
            self.number(f"{where}.width", b["width"], positive=True),
            self.number(f"{where}.height", b["height"], positive=True),
            self.boolean(f"{where}.clean", b["clean"]),
            self.boolean(f"{where}.cooked", b["cooked"]),
        )

    def frame(self, where: str, value: Any) -> Frame:
        f = self.mapping(where, value, _FRAME_KEYS)
        t = self.number(f"{where}.t", f["t"])
        step = f["step"]
        if isinstance(step, bool) or not isinstance(step, int) or step < 0:
            raise self.fail(f"{where}.step", f"expected a non-negative integer, got {_show(step)}")
        label = self.string(f"{where}.label", f["label"])
        bodies = tuple(self.body(f"{where}.bodies[{j}]", b)
                       for j, b in enumerate(self.list_(f"{where}.bodies", f["bodies"])))
        names = [b.name for b in bodies]
        if len(set(names)) != len(names):
            dup = next(n for n in names if names.count(n) > 1)
            raise self.fail(f"{where}.bodies", f"two bodies are named {dup!r}")
        g = self.list_(f"{where}.gripper", f["gripper"])
        if len(g) != 2:
            raise self.fail(f"{where}.gripper", f"expected [x, y], got {_show(g)}")
        gripper = (self.number(f"{where}.gripper[0]", g[0]), self.number(f"{where}.gripper[1]", g[1]))
        held = f["held"]
        if held is not None and (not isinstance(held, str) or held not in names):
            raise self.fail(f"{where}.held", f"expected null or the name of one of its bodies, got {_show(held)}")
        return Frame(t, step, label, bodies, gripper, held)

    def document(self, doc: Any) -> tuple[list[Frame], dict]:
        if not isinstance(doc, dict):
            raise InvalidTrace(f"{self.path}: expected a JSON object with keys meta and frames, got {_show(doc)}")
        self.mapping("document", doc, ("meta", "frames"))
        meta = doc["meta"]
        if not isinstance(meta, dict):
            raise self.fail("meta", f"expected an object, got {_show(meta)}")
        self.finite("meta", meta)
        frames: list[Frame] = []
        for i, value in enumerate(self.list_("frames", doc["frames"])):
            f = self.frame(f"frames[{i}]", value)
            if frames:
                prev = frames[-1]
                if f.t < prev.t:
                    raise self.fail(f"frames[{i}].t", f"time goes backwards ({f.t:g} after {prev.t:g})")
                if f.step < prev.step:
                    raise self.fail(f"frames[{i}].step", f"step goes backwards ({f.step} after {prev.step})")
                if {b.name for b in f.bodies} != {b.name for b in frames[0].bodies}:
                    raise self.fail(f"frames[{i}].bodies", "the bodies differ from those of frames[0]")
            frames.append(f)
        return frames, meta


def load_frames(path: str | Path) -> tuple[list[Frame], dict]:
    """Read frames written by :func:`save_frames`; returns (frames, metadata).

    Anything else raises :class:`~hpn.errors.InvalidTrace` naming the file and
    the field (``frames[3].bodies[0].x: expected a finite number, got 'abc'``):
    a missing or unreadable file, text that is not JSON (or is nested too
    deeply, or holds ``NaN``/``Infinity``), missing or unexpected keys, wrong
    types, non-finite numbers, time or step numbers going backwards, bodies
    that change between frames, a held object that is not a body.
    """
    if not isinstance(path, (str, Path)):
        raise InvalidTrace(f"load_frames wants a file path, got {_show(path)}")
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InvalidTrace(f"{path}: no such frames file") from None
    except UnicodeDecodeError:
        raise InvalidTrace(f"{path}: not a frames file (not UTF-8 text)") from None
    except OSError as e:
        raise InvalidTrace(f"{path}: cannot read the frames file ({e.strerror or e})") from None
    try:
        doc = json.loads(text)  # NaN and Infinity load as floats: the field checks name where they are
    except json.JSONDecodeError as e:
        raise InvalidTrace(f"{path}: not a frames file: invalid JSON ({e.msg} at line {e.lineno}, "
                           f"column {e.colno})") from None
    except RecursionError:
        raise InvalidTrace(f"{path}: not a frames file: JSON nested too deeply") from None
    except ValueError as e:  # e.g. an integer with too many digits
        raise InvalidTrace(f"{path}: not a frames file: {e}") from None
    try:
        return _Checker(path).document(doc)
    except RecursionError:  # repr of a deeply nested value
        raise InvalidTrace(f"{path}: not a frames file: JSON nested too deeply") from None
