"""Execution traces as plain data: frames that can be saved, loaded and replayed without pymunk.

One reader and one writer serve every kitchen. A frame type is a frozen
dataclass that declares itself: ``TRACE_KIND`` names its kitchen (written in
the file as ``"kind"``), its ``bodies`` field is a ``tuple[Body, ...]`` of a
body dataclass whose ``TRACE_SIZE`` names the fields that are its size. The
fields' type hints say what each value in the file must be, so the checks
follow the dataclasses and cannot drift from them; the core imports no
kitchen: the caller passes the 2-D frame type in (the 1-D :class:`Frame` is the
default).

Every frame type has ``t`` (float), ``step`` (int), ``label`` (str),
``bodies`` and ``held`` (``str | None``, after ``bodies``); its other fields
are floats, ints, strings, booleans, points (``tuple[float, float]``) or point
lists (``tuple[tuple[float, float], ...]``). A field with a default may be
absent from a file.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, ClassVar, TypeVar, get_type_hints, overload

from hpn.errors import InvalidInput, InvalidTrace
from hpn.files import read_text_file, show_value, unique_keys
from hpn.numbers import is_finite

__all__ = ["MAX_FRAMES_BYTES", "BodyPose", "Frame", "load_frames", "read_text_file", "save_frames",
           "unique_keys"]

#: The largest frames file :func:`load_frames` reads (256 MiB; a long physics run writes a few MiB).
MAX_FRAMES_BYTES = 256 * 2**20


@dataclass(frozen=True, slots=True)
class BodyPose:
    """One object in one frame: its box (centre, size, angle) and attributes."""

    #: The fields that are the body's size (positive, the same in every frame).
    TRACE_SIZE: ClassVar[tuple[str, ...]] = ("width", "height")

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
    """The 1-D kitchen at simulated time ``t``.

    ``step`` is the number of the primitive running (1-based, 0 before the
    first), ``label`` what is running (the plan step and its level when the
    executive says so, else the command).
    """

    #: The kitchen written in a trace file of these frames.
    TRACE_KIND: ClassVar[str] = "kitchen_1d"

    t: float
    step: int
    label: str
    bodies: tuple[BodyPose, ...]
    gripper: tuple[float, float]
    held: str | None


F = TypeVar("F")

_POINT = tuple[float, float]
_POINTS = tuple[tuple[float, float], ...]
_SCALARS = (float, int, str, bool, _POINT, _POINTS)


@dataclass(frozen=True)
class _Schema:
    """What a frame type's frames look like in a file, read off its dataclass."""

    kind: str
    frame: type
    body: type
    fields: tuple[tuple[str, Any, bool], ...]  # (name, type hint, may be absent) in declaration order
    body_fields: tuple[tuple[str, Any], ...]
    size: tuple[str, ...]


@functools.cache
def _schema(frame_type: type) -> _Schema:
    """The schema of ``frame_type``; InvalidInput if it is not a frame type as the module docstring says."""
    def refuse(why: str) -> InvalidInput:
        return InvalidInput(f"frame_type {getattr(frame_type, '__qualname__', frame_type)!r} is not a "
                            f"trace frame type: {why}")

    if not (isinstance(frame_type, type) and dataclasses.is_dataclass(frame_type)):
        raise refuse("not a dataclass")
    kind = getattr(frame_type, "TRACE_KIND", None)
    if not isinstance(kind, str) or not kind:
        raise refuse("no TRACE_KIND string")
    hints = get_type_hints(frame_type)
    fields = tuple((f.name, hints[f.name], f.default is not dataclasses.MISSING)
                   for f in dataclasses.fields(frame_type))
    names = [f[0] for f in fields]
    protocol = {"t": float, "step": int, "label": str, "held": str | None}
    for name, hint in protocol.items():
        if hints.get(name) != hint:
            raise refuse(f"it needs a field {name}: {hint}")
    bodies = hints.get("bodies")
    body = getattr(bodies, "__args__", (None,))[0]
    if getattr(bodies, "__origin__", None) is not tuple or bodies != tuple[body, ...]:  # type: ignore[valid-type]
        raise refuse("it needs a field bodies: tuple[Body, ...]")
    if names.index("bodies") > names.index("held"):
        raise refuse("held must come after bodies (it names one of them)")
    for name, hint, _ in fields:
        if name not in protocol and name != "bodies" and hint not in _SCALARS:
            raise refuse(f"field {name} has a type a trace file cannot hold ({hint})")
    if not (isinstance(body, type) and dataclasses.is_dataclass(body)):
        raise refuse("its bodies are not dataclasses")
    body_hints = get_type_hints(body)
    body_fields = tuple((f.name, body_hints[f.name]) for f in dataclasses.fields(body))
    size = getattr(body, "TRACE_SIZE", None)
    if body_hints.get("name") is not str or any(h not in _SCALARS[:4] for _, h in body_fields):
        raise refuse("a body needs a name: str and only float, int, str and bool fields")
    if not isinstance(size, tuple) or not size or any(body_hints.get(s) is not float for s in size):
        raise refuse("its body type needs TRACE_SIZE, a tuple of its float fields")
    return _Schema(kind, frame_type, body, fields, body_fields, size)


def save_frames(path: str | Path, frames: Sequence[Any], meta: dict | None = None, *,
                frame_type: type | None = None) -> None:
    """Write frames (and optional metadata, e.g. the counter and regions) as JSON.

    ``frame_type`` is the frames' type (:class:`Frame` for the 1-D kitchen,
    ``hpn.world.kitchen_2d.state.Frame`` for the 2-D one); None means the
    type of ``frames[0]`` (:class:`Frame` when there are none). The file
    records its kind. Raises :class:`~hpn.errors.InvalidTrace` (writing
    nothing) if :func:`load_frames` would refuse the file: a frame of another
    type, a number that is not finite, time going backwards, bodies changing,
    metadata that is not JSON data.
    """
    schema = _schema(frame_type or (type(frames[0]) if frames else Frame))
    for i, f in enumerate(frames):
        if type(f) is not schema.frame:
            raise InvalidTrace(f"{path}: cannot save these frames: frames[{i}] is a {type(f).__qualname__}, "
                               f"not a {schema.kind} frame")
    doc = {"kind": schema.kind, "meta": meta or {}, "frames": [asdict(f) for f in frames]}
    try:
        text = json.dumps(doc, allow_nan=False)
    except (TypeError, ValueError) as e:
        raise InvalidTrace(f"{path}: cannot save these frames: {e}") from None
    # The loader's checks, run on what would be written: save never writes a file load refuses.
    _Checker(f"{path}: cannot save these frames", schema).document(json.loads(text))
    Path(path).write_text(text)


class _Checker:
    """Validates a decoded frames document against a schema; every error names the file and the field."""

    def __init__(self, path: str | Path, schema: _Schema) -> None:
        self.path = path
        self.schema = schema

    def fail(self, where: str, message: str) -> InvalidTrace:
        return InvalidTrace(f"{self.path}: {where}: {message}")

    def mapping(self, where: str, value: Any, keys: tuple[str, ...], optional: tuple[str, ...] = ()) -> dict:
        if not isinstance(value, dict):
            raise self.fail(where, f"expected an object with keys {', '.join(keys)}, got {show_value(value)}")
        for k in keys:
            if k not in value:
                raise self.fail(where, f"missing key {k!r}")
        extra = sorted(set(value) - set(keys) - set(optional))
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
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not is_finite(value):
            raise self.fail(where, f"expected a finite number, got {show_value(value)}")
        if positive and value <= 0:
            raise self.fail(where, f"expected a positive number, got {show_value(value)}")
        return float(value)

    def integer(self, where: str, value: Any) -> int:
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise self.fail(where, f"expected a non-negative integer, got {show_value(value)}")
        return value

    def list_(self, where: str, value: Any) -> list:
        if not isinstance(value, list):
            raise self.fail(where, f"expected a list, got {show_value(value)}")
        return value

    def string(self, where: str, value: Any, *, empty: bool = True) -> str:
        if not isinstance(value, str) or (not empty and not value):
            raise self.fail(where, f"expected a {'' if empty else 'non-empty '}string, got {show_value(value)}")
        return value

    def boolean(self, where: str, value: Any) -> bool:
        if not isinstance(value, bool):
            raise self.fail(where, f"expected true or false, got {show_value(value)}")
        return value

    def point(self, where: str, value: Any) -> tuple[float, float]:
        p = self.list_(where, value)
        if len(p) != 2:
            raise self.fail(where, f"expected [x, y], got {show_value(p)}")
        return (self.number(f"{where}[0]", p[0]), self.number(f"{where}[1]", p[1]))

    def value(self, where: str, hint: Any, value: Any, *, positive: bool = False) -> Any:
        """``value`` as the type ``hint`` (one of the scalar types of a frame or body field)."""
        if hint is float:
            return self.number(where, value, positive=positive)
        if hint is int:
            return self.integer(where, value)
        if hint is str:
            return self.string(where, value)
        if hint is bool:
            return self.boolean(where, value)
        if hint == _POINT:
            return self.point(where, value)
        return tuple(self.point(f"{where}[{k}]", p) for k, p in enumerate(self.list_(where, value)))

    def body(self, where: str, value: Any) -> Any:
        s = self.schema
        b = self.mapping(where, value, tuple(name for name, _ in s.body_fields))
        return s.body(**{name: self.string(f"{where}.name", b["name"], empty=False) if name == "name" else
                         self.value(f"{where}.{name}", hint, b[name], positive=name in s.size)
                         for name, hint in s.body_fields})

    def frame(self, where: str, value: Any) -> Any:
        s = self.schema
        f = self.mapping(where, value, tuple(name for name, _, absent in s.fields if not absent),
                         tuple(name for name, _, absent in s.fields if absent))
        out: dict[str, Any] = {}
        names: list[str] = []
        for name, hint, _ in s.fields:
            if name not in f:
                continue  # a field with a default, absent from the file
            at, v = f"{where}.{name}", f[name]
            if name == "bodies":
                out[name] = tuple(self.body(f"{at}[{j}]", b) for j, b in enumerate(self.list_(at, v)))
                names = [b.name for b in out[name]]
                if len(set(names)) != len(names):
                    dup = next(n for n in names if names.count(n) > 1)
                    raise self.fail(at, f"two bodies are named {dup!r}")
            elif name == "held":
                if v is not None and (not isinstance(v, str) or v not in names):
                    raise self.fail(at, f"expected null or the name of one of its bodies, got {show_value(v)}")
                out[name] = v
            else:
                out[name] = self.value(at, hint, v)
        return s.frame(**out)

    def same_bodies(self, where: str, first: Any, f: Any) -> None:
        """Refuse a frame whose bodies are not those of the first frame, with the same sizes."""
        sizes = {b.name: b for b in first.bodies}
        if {b.name for b in f.bodies} != set(sizes):
            raise self.fail(f"{where}.bodies", "the bodies differ from those of frames[0]")
        for j, b in enumerate(f.bodies):
            for k in self.schema.size:
                now, then = getattr(b, k), getattr(sizes[b.name], k)
                if now != then:
                    raise self.fail(f"{where}.bodies[{j}].{k}",
                                    f"body {b.name!r} changes size ({now:g} here, {then:g} in frames[0])")

    def document(self, doc: Any) -> tuple[list[Any], dict]:
        if not isinstance(doc, dict):
            raise InvalidTrace(f"{self.path}: expected a JSON object with keys meta and frames, got {show_value(doc)}")
        self.mapping("document", doc, ("meta", "frames"), ("kind",))
        # Files written before traces recorded their kind have none: they are read as the kind asked for.
        kind = doc.get("kind", self.schema.kind)
        if kind != self.schema.kind:
            raise self.fail("kind", f"expected a {self.schema.kind} trace, got one of kind {show_value(kind)} "
                                    "(load it with that kitchen's frame type)")
        meta = doc["meta"]
        if not isinstance(meta, dict):
            raise self.fail("meta", f"expected an object, got {show_value(meta)}")
        self.finite("meta", meta)
        frames: list[Any] = []
        for i, value in enumerate(self.list_("frames", doc["frames"])):
            f = self.frame(f"frames[{i}]", value)
            if frames:
                prev = frames[-1]
                if f.t < prev.t:
                    raise self.fail(f"frames[{i}].t", f"time goes backwards ({f.t:g} after {prev.t:g})")
                if f.step < prev.step:
                    raise self.fail(f"frames[{i}].step", f"step goes backwards ({f.step} after {prev.step})")
                self.same_bodies(f"frames[{i}]", frames[0], f)
            frames.append(f)
        return frames, meta


@overload
def load_frames(path: str | Path) -> tuple[list[Frame], dict]: ...
@overload
def load_frames(path: str | Path, frame_type: type[F]) -> tuple[list[F], dict]: ...


def load_frames(path: str | Path, frame_type: type = Frame) -> tuple[list[Any], dict]:
    """Read frames written by :func:`save_frames`; returns (frames, metadata).

    ``frame_type`` is the kitchen's frame type: :class:`Frame` (the 1-D
    kitchen, the default) or ``hpn.world.kitchen_2d.state.Frame``. Anything
    but such a file raises :class:`~hpn.errors.InvalidTrace` naming the file
    and the first bad field (``frames[3].bodies[0].x: expected a finite
    number, got 'abc'``): a missing or unreadable file, one that is not a
    regular file (a FIFO, a device, a folder) or is larger than
    :data:`MAX_FRAMES_BYTES` (256 MiB), text that is not UTF-8 or not JSON
    (or is nested too deeply, holds a key twice, or holds ``NaN``/``Infinity``), another
    kitchen's trace, missing or unexpected keys, wrong types, non-finite
    numbers, time or step numbers going backwards, bodies that change name or
    size between frames, a held object that is not a body.
    """
    schema = _schema(frame_type)
    if not isinstance(path, (str, Path)):
        raise InvalidTrace(f"load_frames wants a file path, got {show_value(path)}")
    text = read_text_file(path, limit=MAX_FRAMES_BYTES, what="frames file", error=InvalidTrace)
    try:
        # NaN and Infinity load as floats: the field checks name where they are
        doc = json.loads(text, object_pairs_hook=unique_keys)
    except InvalidInput as e:  # a duplicate key
        raise InvalidTrace(f"{path}: not a frames file: {e}") from None
    except json.JSONDecodeError as e:
        raise InvalidTrace(f"{path}: not a frames file: invalid JSON ({e.msg} at line {e.lineno}, "
                           f"column {e.colno})") from None
    except RecursionError:
        raise InvalidTrace(f"{path}: not a frames file: JSON nested too deeply") from None
    except ValueError as e:  # e.g. an integer with too many digits
        raise InvalidTrace(f"{path}: not a frames file: {e}") from None
    try:
        return _Checker(path, schema).document(doc)
    except RecursionError:  # repr of a deeply nested value
        raise InvalidTrace(f"{path}: not a frames file: JSON nested too deeply") from None
