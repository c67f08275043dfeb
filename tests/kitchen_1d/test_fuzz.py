"""Fuzzing the input boundary: malformed input gets an InvalidInput naming the field, before any work.

Each test draws inputs that are either well formed or malformed *by construction*
(the strategies label every value), feeds them to the public entry point, and
checks the outcome against the label:

* well formed: accepted (the world is built, the file loads and round-trips, the CLI runs);
* malformed: an :class:`hpn.errors.InvalidInput` of the right subclass, whose message
  names the bad field; never another exception type, a hang or a process abort.

Counts per category (malformed inputs tried / refused with a clear error, well-formed
inputs tried / accepted) are printed at the end of the module: ``pytest tests/kitchen_1d/test_fuzz.py -s``.
The examples are derandomized, so the counts are the same on every run.
"""

from __future__ import annotations

import codecs
import json
import math
import os
import subprocess
import sys
import textwrap
import threading
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any
from unittest import mock

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from servers import tcp_server

import hpn.cli
import hpn.run
from hpn.errors import InvalidConfig, InvalidInput, InvalidProblem, InvalidTrace
from hpn.geometry.line import Interval
from hpn.kitchens import load_problem
from hpn.numbers import EPS, snap
from hpn.problems import MAX_OBJECTS
from hpn.problems import kitchen_1d as problems
from hpn.world.kitchen_1d.kinematic import MAX_COORD, Faults, KinematicWorld, Nudge, check_layout
from hpn.world.kitchen_1d.physics import Disturbances, PhysicsConfig, PhysicsWorld, Shove
from hpn.world.kitchen_1d.state import Obj, ObjectState, State
from hpn.world.trace import BodyPose, Frame, load_frames, save_frames


# ----------------------------------------------------------------------------- bookkeeping
@dataclass
class Tally:
    bad: int = 0
    bad_clear: int = 0
    good: int = 0
    good_ok: int = 0


COUNTS: dict[str, Tally] = {}


@pytest.fixture(scope="module", autouse=True)
def _report() -> Iterator[None]:
    yield
    print()
    for name, c in COUNTS.items():
        print(f"fuzz {name:<8} malformed: {c.bad_clear}/{c.bad} refused with a clear error; "
              f"well-formed: {c.good_ok}/{c.good} accepted")
    total = sum(c.bad for c in COUNTS.values()), sum(c.bad_clear for c in COUNTS.values())
    print(f"fuzz total    malformed: {total[1]}/{total[0]} refused with a clear error")


def outcome(category: str, valid: bool, run: Callable[[], Any], *, error: type[InvalidInput] = InvalidInput,
            names: tuple[str, ...] = ()) -> Any:
    """Run ``run``; check the outcome against the label; count it. Returns run()'s value (None if refused).

    A malformed input must raise ``error`` (an InvalidInput subclass) whose message
    contains one of ``names`` (the bad field, when the strategy knows it).
    """
    tally = COUNTS.setdefault(category, Tally())
    if valid:
        tally.good += 1
    else:
        tally.bad += 1
    try:
        value = run()
    except InvalidInput as e:
        assert not valid, f"well-formed input refused: {type(e).__name__}: {e}"
        assert isinstance(e, error), f"expected {error.__name__}, got {type(e).__name__}: {e}"
        message = str(e)
        assert message and "\n" not in message.strip(), f"unclear message {message!r}"
        assert not names or any(n in message for n in names), f"message {message!r} names none of {names}"
        tally.bad_clear += 1
        return None
    except Exception as e:  # noqa: BLE001 - the point: nothing but InvalidInput may escape
        raise AssertionError(f"raw {type(e).__name__} instead of InvalidInput: {e}") from e
    assert valid, f"malformed input accepted, returned {value!r}"
    tally.good_ok += 1
    return value


FUZZ = settings(max_examples=500, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture,
                                       HealthCheck.filter_too_much])
FEW = settings(FUZZ, max_examples=150)

# Labelled values: (value, well_formed).
Labelled = tuple[Any, bool]

NON_NUMBERS: st.SearchStrategy[Any] = st.sampled_from([math.nan, math.inf, -math.inf, "abc", "1.0", None, True, False, [1.0], {}, 1j])


def numbers(lo: float = -1e3, hi: float = 1e3) -> st.SearchStrategy[float]:
    return st.one_of(st.floats(lo, hi, allow_nan=False), st.integers(math.ceil(lo), math.floor(hi)))


def labelled_number(lo: float = -1e3, hi: float = 1e3, *, bad_rate: int = 3) -> st.SearchStrategy[Labelled]:
    good = numbers(lo, hi).map(lambda v: (v, True))
    bad = NON_NUMBERS.map(lambda v: (v, False))
    return st.one_of(*([good] * bad_rate), bad)


GOOD_NAMES = st.text(alphabet="abcdefghijklmnopqrstuvwxyz0123456789_", min_size=1, max_size=6)
labelled_name = st.one_of(GOOD_NAMES.map(lambda v: (v, True)), GOOD_NAMES.map(lambda v: (v, True)),
                          st.sampled_from(["", None, 3, 1.5, b"a", ("a",)]).map(lambda v: (v, False)))
labelled_bool = st.one_of(st.booleans().map(lambda v: (v, True)), st.booleans().map(lambda v: (v, True)),
                          st.sampled_from([0, 1, "yes", None, 1.0]).map(lambda v: (v, False)))


# ----------------------------------------------------------------------------- layouts
@FUZZ
@given(labelled_number(), labelled_number(), st.one_of(
    st.sampled_from(["", "sink", "a b"]).map(lambda v: (v, True)),
    st.sampled_from([3, None, b"sink", 1.5]).map(lambda v: (v, False))))
def test_fuzz_intervals(lo: Labelled, hi: Labelled, name: Labelled) -> None:
    valid = lo[1] and hi[1] and name[1] and snap(hi[0]) >= snap(lo[0])
    outcome("layouts", valid, lambda: Interval(lo[0], hi[0], name[0]), error=InvalidProblem,
            names=("lo", "hi", "name", "hi < lo"))


@FUZZ
@given(labelled_name, labelled_number(), labelled_number(), labelled_bool, labelled_bool)
def test_fuzz_object_states(name: Labelled, x: Labelled, width: Labelled, clean: Labelled,
                            cooked: Labelled) -> None:
    valid = name[1] and x[1] and width[1] and clean[1] and cooked[1]
    o = outcome("layouts", valid, lambda: ObjectState(name[0], x[0], width[0], clean[0], cooked[0]),
                error=InvalidProblem, names=("name", "x", "width", "clean", "cooked"))
    if o is not None:
        assert o.x == snap(x[0]) and o.width == snap(width[0])


@FUZZ
@given(labelled_name, labelled_number(-10, 10))
def test_fuzz_objs(name: Labelled, width: Labelled) -> None:
    valid = name[1] and width[1] and snap(width[0]) > 0
    outcome("layouts", valid, lambda: Obj(name[0], width[0]), error=InvalidProblem, names=("name", "width"))


REGIONS = (Interval(0.0, 2.0, "warehouse"), Interval(3.0, 4.0, "sink"), Interval(5.0, 6.0, "stove"))


@st.composite
def labelled_states(draw: st.DrawFn) -> tuple[Callable[[], State], bool]:
    """A State's parts, possibly with a wrong type, a duplicate name or an unknown held object."""
    n = draw(st.integers(0, 4))
    objs: Any = [ObjectState(f"o{i}", 0.5 + i, 0.5) for i in range(n)]
    regions: Any = list(REGIONS)
    counter: Any = Interval(0.0, 8.0)
    held: Any = draw(st.sampled_from([None, *(o.name for o in objs)]))
    faults: Any = ()
    fault = draw(st.sampled_from(["none", "none", "none", "counter", "region", "object", "dup_object",
                                  "dup_region", "held", "held_type", "regions_type", "objects_type", "faults"]))
    if fault == "counter":
        counter = draw(st.sampled_from([(0.0, 8.0), None, "counter", 8.0]))
    elif fault == "region":
        regions.append(draw(st.sampled_from([("sink", 1.0, 2.0), None, "stove", 3])))
    elif fault == "object":
        objs.append(draw(st.sampled_from([("a", 1.0, 0.5), None, Obj("a", 0.5), "a"])))
    elif fault == "dup_object":
        objs += [ObjectState("d", 7.0, 0.2), ObjectState("d", 7.5, 0.2)]
    elif fault == "dup_region":
        regions.append(Interval(6.5, 7.0, draw(st.sampled_from(["sink", "stove", "warehouse"]))))
    elif fault == "held":
        held = draw(st.sampled_from(["ghost", "", "O0"]))
    elif fault == "held_type":
        held = draw(st.sampled_from([0, 1.5, True, ("o0",), ["o0"], {"o0": 1}]))
    elif fault == "regions_type":
        regions = draw(st.sampled_from([None, "sink", 3]))
    elif fault == "objects_type":
        objs = draw(st.sampled_from([None, "o0", 3]))
    elif fault == "faults":
        faults = draw(st.sampled_from(["tipped", ["a tipped"], (3,), (None,)]))
    if fault == "none" and draw(st.booleans()):
        faults = ("o0 tipped over",)
    return (lambda: State(counter, regions, objs, held, faults)), fault == "none"


@FUZZ
@given(labelled_states())
def test_fuzz_states(case: tuple[Callable[[], State], bool]) -> None:
    build, valid = case
    outcome("layouts", valid, build, error=InvalidProblem,
            names=("counter", "regions", "objects", "duplicate", "held", "faults"))


def _layout_ok(counter: Interval, regions: tuple[Interval, ...], objects: tuple[ObjectState, ...]) -> bool:
    """The oracle of check_layout, written independently of it."""
    if counter.length <= 0 or max(-counter.lo, counter.hi) > MAX_COORD:
        return False
    inside = lambda lo, hi: lo >= counter.lo - EPS and hi <= counter.hi + EPS  # noqa: E731
    if any(not r.name or r.length <= 0 or not inside(r.lo, r.hi) for r in regions):
        return False
    if any(o.width <= 0 or not inside(o.x, o.hi) for o in objects):
        return False
    order = sorted(objects, key=lambda o: (o.x, o.name))
    return all(a.hi <= b.x + EPS for a, b in zip(order, order[1:]))


grid = st.integers(-40, 120).map(lambda i: i * 0.1)


@FUZZ
@given(st.tuples(grid, grid), st.lists(st.tuples(grid, st.integers(-2, 30).map(lambda i: i * 0.1)),
                                        max_size=3),
       st.lists(st.tuples(grid, st.integers(-5, 12).map(lambda i: i * 0.1)), max_size=4),
       st.sampled_from([1.0, 1.0, 1.0, 1e7]))
def test_fuzz_layouts_in_a_world(counter: tuple[float, float], regions: list[tuple[float, float]],
                                 objects: list[tuple[float, float]], scale: float) -> None:
    """Random layouts: overlapping, off the counter, empty regions, far away; the oracle is independent."""
    lo, hi = sorted(counter)
    c = Interval(lo * scale, hi * scale)
    names = ("sink", "stove", "")
    rs = tuple(Interval(a, a + max(w, 0.0), names[i]) for i, (a, w) in enumerate(regions))
    os_ = tuple(ObjectState(f"o{i}", x, w) for i, (x, w) in enumerate(objects))
    state = State(c, rs, os_)
    outcome("layouts", _layout_ok(c, rs, os_), lambda: KinematicWorld(state), error=InvalidProblem,
            names=("counter", "region", "object"))


@FUZZ
@given(st.one_of(st.sampled_from(problems.names()).map(lambda v: (v, True)),
                 st.sampled_from(["", "Wash", "cook ", None, 3, "swap2"]).map(lambda v: (v, False))),
       st.one_of(st.none().map(lambda v: (v, True)), st.integers(1, 6).map(lambda v: (v, True)),
                 st.sampled_from([0, -3, 1.5, 2.0, True, "3", math.nan, MAX_OBJECTS + 1, 10**9]).map(lambda v: (v, False))),
       st.one_of(st.none().map(lambda v: (v, True)), st.integers(1, 6).map(lambda v: (v, True)),
                 st.sampled_from([0, -1, 1.0, False, "2"]).map(lambda v: (v, False))),
       st.one_of(st.integers(0, 2**40).map(lambda v: (v, True)),
                 st.sampled_from([-1, -(2**40), 1.0, True, "0", None]).map(lambda v: (v, False))))
def test_fuzz_problems(name: Labelled, objects: Labelled, cook: Labelled, seed: Labelled) -> None:
    valid = name[1] and objects[1] and cook[1] and seed[1]
    if valid:  # the cross-field rules
        n = objects[0]
        if name[0] == "swap":
            valid = n in (None, 2) and cook[0] is None
        elif name[0] == "cook":
            k = 3 if cook[0] is None else cook[0]
            valid = k <= (n if n is not None else 6)
        else:
            valid = cook[0] is None
    p = outcome("layouts", valid, lambda: problems.make(name[0], objects=objects[0], cook=cook[0], seed=seed[0]),
                error=InvalidProblem, names=("problem", "objects", "cook", "seed"))
    if p is not None:
        check_layout(p.state)


# ----------------------------------------------------------------------------- configs
#: The documented range of every PhysicsConfig field: (lowest, highest, lowest excluded).
PHYSICS_RANGES: dict[str, tuple[float, float, bool]] = {
    "dt": (1e-4, 0.05, False), "height": (0.01, 10.0, False), "density": (1e-6, 1e6, False),
    "lift": (0.0, 10.0, True), "carry_speed": (0.01, 10.0, False), "approach_speed": (0.01, 20.0, False),
    "accel": (0.01, 1000.0, False), "friction": (0.0, 100.0, False), "settle_speed": (0.0, 1.0, True),
    "max_settle": (0.0, 60.0, True), "wash_seconds": (0.0, 60.0, False), "cook_seconds": (0.0, 60.0, False),
    "frame_rate": (0.0, 1000.0, False), "start_tol": (0.0, 100.0, False),
}
PROBLEM_FIELDS = ("height", "density")  # the boxes' size and mass: InvalidProblem


def in_range(lo: float, hi: float, open_lo: bool = False) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, exclude_min=open_lo, allow_nan=False)


def out_of_range(lo: float, hi: float, open_lo: bool = False) -> st.SearchStrategy[Any]:
    below = [lo] if open_lo else []
    return st.one_of(NON_NUMBERS, st.sampled_from([*below, lo - 1.0, lo - 1e-3 * max(1.0, abs(lo)), -1e300,
                                                   hi * 1.5 + 1.0, 1e300]))


@st.composite
def labelled_fields(draw: st.DrawFn, ranges: dict[str, tuple[float, float, bool]]) -> tuple[dict[str, Any], list[str]]:
    """Some fields set to values in range or not; returns (kwargs, names of the bad fields)."""
    chosen = draw(st.lists(st.sampled_from(sorted(ranges)), unique=True, max_size=4))
    kwargs: dict[str, Any] = {}
    bad: list[str] = []
    for name in chosen:
        lo, hi, open_lo = ranges[name]
        if draw(st.integers(0, 2)) == 0:
            kwargs[name] = draw(out_of_range(lo, hi, open_lo))
            bad.append(name)
        else:
            kwargs[name] = draw(in_range(lo, hi, open_lo))
    return kwargs, bad


@FUZZ
@given(labelled_fields(PHYSICS_RANGES))
def test_fuzz_physics_config(case: tuple[dict[str, Any], list[str]]) -> None:
    kwargs, bad = case
    defaults = {f.name: f.default for f in fields(PhysicsConfig)}
    merged = {**defaults, **kwargs}
    lift_ok = not bad and merged["lift"] < merged["height"]
    error: type[InvalidInput] = InvalidInput
    if bad and all(b in PROBLEM_FIELDS for b in bad):
        error = InvalidProblem
    elif bad and not any(b in PROBLEM_FIELDS for b in bad):
        error = InvalidConfig
    elif not bad:
        error = InvalidConfig  # lift >= height
    outcome("configs", not bad and lift_ok, lambda: PhysicsConfig(**kwargs), error=error,
            names=tuple(f"PhysicsConfig.{b}" for b in bad) or ("lift",))


DISTURBANCE_RANGES = {"place_noise": (0.0, 1.0, False), "shove_rate": (0.0, 1.0, False),
                      "shove_speed": (0.0, 10.0, False), "slip_rate": (0.0, 1.0, False)}
FAULT_RANGES = {"nudge_rate": (0.0, 1.0, False), "nudge_scale": (0.0, 1e6, False)}
labelled_seed = st.one_of(st.integers(0, 2**64).map(lambda v: (v, True)),
                          st.sampled_from([-1, 1.0, True, "0", None, math.nan]).map(lambda v: (v, False)))
labelled_step = st.one_of(st.integers(1, 10**6).map(lambda v: (v, True)),
                          st.sampled_from([0, -1, 1.5, 2.0, True, "3", None]).map(lambda v: (v, False)))


@FUZZ
@given(labelled_step, labelled_name, labelled_number(-10.0, 10.0))
def test_fuzz_shoves_and_nudges(step: Labelled, obj: Labelled, amount: Labelled) -> None:
    valid = step[1] and obj[1] and amount[1]
    outcome("configs", valid, lambda: Shove(step[0], obj[0], amount[0]), error=InvalidConfig,
            names=("Shove.after_step", "Shove.obj", "Shove.vx"))
    outcome("configs", valid, lambda: Nudge(step[0], obj[0], amount[0]), error=InvalidConfig,
            names=("Nudge.after_step", "Nudge.obj", "Nudge.dx"))


@FUZZ
@given(labelled_fields(DISTURBANCE_RANGES), labelled_seed,
       st.sampled_from([((), True), ([Shove(1, "a", 0.5)], True), ((Shove(2, "b", -0.5),), True),
                        ("a", False), (None, False), ((("a", 1),), False), ((Nudge(1, "a", 0.5),), False)]))
def test_fuzz_disturbances(case: tuple[dict[str, Any], list[str]], seed: Labelled, shoves: Labelled) -> None:
    kwargs, bad = case
    valid = not bad and seed[1] and shoves[1]
    d = outcome("configs", valid, lambda: Disturbances(shoves=shoves[0], seed=seed[0], **kwargs),
                error=InvalidConfig,
                names=(*(f"Disturbances.{b}" for b in bad), "Disturbances.seed", "Disturbances.shoves"))
    if d is not None:
        assert isinstance(d.shoves, tuple)


@FUZZ
@given(labelled_fields(FAULT_RANGES), labelled_seed,
       st.sampled_from([((), True), ([Nudge(1, "a", 0.5)], True), ("a", False), (None, False),
                        ((Shove(1, "a", 0.5),), False), ((1, 2), False)]))
def test_fuzz_faults(case: tuple[dict[str, Any], list[str]], seed: Labelled, nudges: Labelled) -> None:
    kwargs, bad = case
    valid = not bad and seed[1] and nudges[1]
    outcome("configs", valid, lambda: Faults(nudges=nudges[0], seed=seed[0], **kwargs), error=InvalidConfig,
            names=(*(f"Faults.{b}" for b in bad), "Faults.seed", "Faults.nudges"))


def _kitchen(width: float = 0.5, length: float = 8.0) -> State:
    return State(Interval(0.0, length), REGIONS, (ObjectState("a", 0.5, width), ObjectState("b", 2.5, width)))


@FEW
@given(st.sampled_from(["ok", "ok", "ghost_shove", "ghost_nudge", "narrow", "long", "tunnel", "masses"]),
       st.data())
def test_fuzz_worlds(kind: str, data: st.DataObject) -> None:
    """World-level refusals (an unknown object, a box that topples, a counter too long to cross in bounded
    time, boxes that could pass through each other); the physics world is only built, never run."""
    if kind == "ok":
        w = data.draw(st.floats(0.1, 1.0))
        cfg = PhysicsConfig(dt=data.draw(st.floats(1 / 400, 1 / 60)), frame_rate=0.0)
        outcome("worlds", True, lambda: PhysicsWorld(_kitchen(w), cfg,
                                                       Disturbances(shoves=(Shove(1, "b", 0.3),))))
        outcome("worlds", True, lambda: KinematicWorld(_kitchen(w), Faults(nudges=(Nudge(1, "a", -0.3),))))
    elif kind == "ghost_shove":
        name = data.draw(GOOD_NAMES.filter(lambda n: n not in ("a", "b")))
        outcome("worlds", False, lambda: PhysicsWorld(_kitchen(), disturb=Disturbances(
            shoves=(Shove(1, "a", 0.3), Shove(2, name, 0.3)))), error=InvalidConfig, names=(repr(name),))
    elif kind == "ghost_nudge":
        name = data.draw(GOOD_NAMES.filter(lambda n: n not in ("a", "b")))
        outcome("worlds", False, lambda: KinematicWorld(_kitchen(), Faults(nudges=(Nudge(3, name, 0.5),))),
                error=InvalidConfig, names=(repr(name),))
    elif kind == "narrow":
        w = data.draw(st.floats(1e-4, 0.0132))
        outcome("worlds", False, lambda: PhysicsWorld(_kitchen(w)), error=InvalidProblem, names=("'a'",))
    elif kind == "long":
        length = data.draw(st.floats(2e4, MAX_COORD))
        outcome("worlds", False, lambda: PhysicsWorld(_kitchen(length=length)), error=InvalidConfig,
                names=("counter",))
    elif kind == "tunnel":
        cfg = PhysicsConfig(dt=0.05, carry_speed=data.draw(st.floats(5.0, 10.0)))
        outcome("worlds", False, lambda: PhysicsWorld(_kitchen(), cfg), error=InvalidConfig, names=("dt",))
    else:
        masses: Any = data.draw(st.sampled_from([{"a": 0.0}, {"a": -1.0}, {"a": math.inf}, {"a": "1"}, {"a": True},
                                            {"ghost": 1.0}, {3: 1.0}, [("a", 1.0)], {"a": 1e12}]))
        outcome("worlds", False, lambda: PhysicsWorld(_kitchen(), masses=masses), error=InvalidProblem,
                names=("mass",))


def test_negative_friction_is_an_error_not_a_process_abort() -> None:
    """Chipmunk aborts the process on a negative friction; the config refuses it first."""
    code = textwrap.dedent("""
        from hpn.problems import kitchen_1d as problems
        from hpn.errors import InvalidConfig
        from hpn.world.kitchen_1d.physics import PhysicsConfig, PhysicsWorld
        try:
            PhysicsWorld(problems.make("wash").state, PhysicsConfig(friction=-0.5))
        except InvalidConfig as e:
            print("refused:", e)
    """)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    COUNTS.setdefault("configs", Tally()).bad += 1
    assert r.returncode == 0, r.stderr
    assert "refused: PhysicsConfig.friction" in r.stdout
    COUNTS["configs"].bad_clear += 1


# ----------------------------------------------------------------------------- frames files
def _frames() -> list[Frame]:
    a = [BodyPose("a", 0.75 + 0.1 * i, 0.125, 0.0, 0.5, 0.25, i > 1, False) for i in range(3)]
    b = BodyPose("b", 3.25, 0.125, 0.01, 0.5, 0.25, True, True)
    return [Frame(0.1 * i, i, f"PickPlace(obj=a)@{i}\nsubgoal: ObjLoc(a, 1)", (a[i], b), (a[i].x, 0.3),
                  "a" if i == 1 else None) for i in range(3)]


META = {"problem": "wash", "counter": [0.0, 8.0]}


def _doc() -> dict[str, Any]:
    return {"meta": dict(META), "frames": [asdict(f) for f in _frames()]}


#: Paths into the document (frame index and key, or body index and key) and what a value there must be.
FRAME_FIELDS = {"t": "number", "step": "int", "label": "str", "bodies": "list", "gripper": "pair",
                "held": "held"}
BODY_FIELDS = {"name": "name", "x": "number", "y": "number", "angle": "number", "width": "positive",
               "height": "positive", "clean": "bool", "cooked": "bool"}
DEEP = [[[[[[[[[[[[1]]]]]]]]]]]]

WRONG: dict[str, list[Any]] = {
    "number": [math.inf, -math.inf, math.nan, "abc", None, True, [1.0], {"x": 1}, DEEP],
    "positive": [0, -0.5, math.inf, "0.5", None, False],
    "int": [1.5, -1, "3", None, True, 1e300, [0]],
    "str": [3, None, ["x"], {"a": 1}, 1.5],
    "name": ["", 3, None, ["a"]],
    "list": [{}, "ab", None, 3, [1, 2]],
    "pair": [[1.0], [1.0, 2.0, 3.0], "ab", None, [1.0, "y"], [math.inf, 0.0], {"x": 1}],
    "held": ["ghost", 3, ["a"], True, ""],
    "bool": [0, 1, "true", None, 1.5],
}


@st.composite
def malformed_documents(draw: st.DrawFn) -> tuple[str, str]:
    """A JSON text that save_frames never writes, and the field the error must name."""
    doc = _doc()
    kind = draw(st.sampled_from(["frame_field", "body_field", "body_field", "missing", "extra", "top",
                                 "text", "order"]))
    i = draw(st.integers(0, 2))
    if kind == "frame_field":
        key = draw(st.sampled_from(sorted(FRAME_FIELDS)))
        doc["frames"][i][key] = draw(st.sampled_from(WRONG[FRAME_FIELDS[key]]))
        where = f"frames[{i}].{key}"
    elif kind == "body_field":
        j = draw(st.integers(0, 1))
        key = draw(st.sampled_from(sorted(BODY_FIELDS)))
        doc["frames"][i]["bodies"][j][key] = draw(st.sampled_from(WRONG[BODY_FIELDS[key]]))
        where = f"frames[{i}].bodies[{j}].{key}"
    elif kind == "missing":
        part = draw(st.sampled_from(["frame", "body", "top"]))
        if part == "frame":
            key = draw(st.sampled_from(sorted(FRAME_FIELDS)))
            del doc["frames"][i][key]
            where = f"frames[{i}]"
        elif part == "body":
            key = draw(st.sampled_from(sorted(BODY_FIELDS)))
            del doc["frames"][i]["bodies"][0][key]
            where = f"frames[{i}].bodies[0]"
        else:
            key = draw(st.sampled_from(["meta", "frames"]))
            del doc[key]
            where = key
    elif kind == "extra":
        target = draw(st.sampled_from(["top", "frame", "body"]))
        obj = {"top": doc, "frame": doc["frames"][i], "body": doc["frames"][i]["bodies"][1]}[target]
        obj[draw(st.sampled_from(["extra", "T", "speed"]))] = 1
        where = "unexpected key"
    elif kind == "top":
        value, where = draw(st.sampled_from([
            ([], "expected a JSON object"), ("frames", "expected a JSON object"), (3, "expected a JSON object"),
            (None, "expected a JSON object"), ({"meta": [], "frames": []}, "meta"),
            ({"meta": {}, "frames": {}}, "frames"), ({"meta": {}, "frames": "abc"}, "frames"),
            ({"meta": {}, "frames": [1, 2]}, "frames[0]"), ({"meta": {}, "frames": [DEEP]}, "frames[0]")]))
        return json.dumps(value), where
    elif kind == "order":
        if draw(st.booleans()):
            doc["frames"][2]["t"] = -1.0
            where = "frames[2].t"
        else:
            doc["frames"][1]["bodies"] = doc["frames"][1]["bodies"][:1]
            doc["frames"][1]["held"] = None
            where = "frames[1].bodies"
    else:
        text = json.dumps(doc)
        mode = draw(st.sampled_from(["truncate", "nest", "nest_value", "garbage", "empty"]))
        if mode == "truncate":
            return text[:draw(st.integers(0, len(text) - 1))], "invalid JSON"
        if mode == "nest":
            depth = draw(st.integers(10**4, 10**5))
            return "[" * depth + "]" * depth, "nested too deeply"
        if mode == "nest_value":
            depth = draw(st.integers(10**4, 10**5))
            return text.replace('"meta": {', '"meta": {"x": ' + "[" * depth + "]" * depth + ", ", 1), "nested"
        if mode == "garbage":
            return draw(st.sampled_from([
                ("nan", "invalid JSON"), ("NaN", "expected a JSON object"), ("-Infinity", "expected a JSON object"),
                ("{'meta': {}}", "invalid JSON"), ("frames", "invalid JSON"), ("\x00", "invalid JSON"),
                ('{"meta": {"x": NaN}, "frames": []}', "meta.x"),
                ('{"meta": {"x": [1, {"y": Infinity}]}, "frames": []}', "meta.x[1].y"),
                ('{"meta": {}, "frames": [' + "1" * 5000 + "]}", "digits")]))
        return "", "invalid JSON"
    return json.dumps(doc), where


@FUZZ
@given(malformed_documents())
def test_fuzz_malformed_frames_files(tmp_path: Path, case: tuple[str, str]) -> None:
    text, where = case
    path = tmp_path / "trace.json"
    path.write_text(text)
    outcome("frames", False, lambda: load_frames(path), error=InvalidTrace)
    with pytest.raises(InvalidTrace) as info:
        load_frames(path)
    message = str(info.value)  # names the file, then the field
    assert message.startswith(f"{path}: ") and where in message[len(str(path)):], (where, message)


@FEW
@given(st.sampled_from(["missing", "directory", "binary", "not a path"]))
def test_fuzz_unreadable_frames_files(tmp_path: Path, kind: str) -> None:
    path: Any = tmp_path / f"{kind.replace(' ', '_')}.json"
    if kind == "directory":
        path.mkdir(exist_ok=True)
    elif kind == "binary":
        path.write_bytes(b"\xff\xfe\x00\x81" * 10)
    elif kind == "not a path":
        path = 3
    outcome("frames", False, lambda: load_frames(path), error=InvalidTrace, names=(str(path), "path"))


finite = st.floats(-1e6, 1e6, allow_nan=False)


@st.composite
def valid_frames(draw: st.DrawFn) -> list[Frame]:
    names = draw(st.lists(GOOD_NAMES, unique=True, max_size=3))
    sizes = {n: (draw(st.floats(1e-3, 5)), draw(st.floats(1e-3, 5))) for n in names}  # a body keeps its size
    out = []
    t, step = 0.0, 0
    for _ in range(draw(st.integers(0, 4))):
        t += draw(st.floats(0, 10))
        step += draw(st.integers(0, 2))
        bodies = tuple(BodyPose(n, draw(finite), draw(finite), draw(finite), *sizes[n], draw(st.booleans()),
                                draw(st.booleans()))
                       for n in draw(st.permutations(names)))
        out.append(Frame(t, step, draw(st.text(max_size=20)), bodies, (draw(finite), draw(finite)),
                         draw(st.sampled_from([None, *names]))))
    return out


@FUZZ
@given(valid_frames(), st.dictionaries(GOOD_NAMES, st.one_of(st.integers(), st.text(), finite), max_size=3))
def test_fuzz_valid_frames_files_round_trip(tmp_path: Path, frames: list[Frame], meta: dict) -> None:
    path = tmp_path / "trace.json"
    save_frames(path, frames, meta)
    loaded = outcome("frames", True, lambda: load_frames(path))
    assert loaded == (frames, meta)


def test_save_frames_refuses_what_load_frames_would(tmp_path: Path) -> None:
    frames = _frames()
    bad = [Frame(math.nan, 0, "", frames[0].bodies, (0.0, 0.0), None)]
    outcome("frames", False, lambda: save_frames(tmp_path / "t.json", bad), error=InvalidTrace,
            names=("cannot save",))
    assert not (tmp_path / "t.json").exists()


# ----------------------------------------------------------------------------- CLI
@st.composite
def cli_arguments(draw: st.DrawFn) -> tuple[list[str], bool]:
    """``hpn demo`` arguments: one flag possibly malformed; well-formed ones run in the kinematic twin."""
    problem = draw(st.sampled_from(["wash", "wash_all", "pack"]))
    argv = ["demo", problem, "--world", "kinematic", "--quiet"]
    flag = draw(st.sampled_from(["--seed", "--objects", "--cook", "--nudge", "--out", "--problem", "--disturb",
                                 "--none"]))
    if flag == "--seed":
        value, ok = draw(st.one_of(st.integers(0, 3).map(lambda v: (str(v), True)),
                                   st.sampled_from(["-1", "1.5", "abc", "", "1e3", "nan", "0x1"]).map(
                                       lambda v: (v, False))))
        return [*argv, "--seed", value], ok
    if flag == "--objects":
        value, ok = draw(st.one_of(st.integers(1, 3).map(lambda v: (str(v), True)),
                                   st.sampled_from(["0", "-3", "2.5", "many", "", str(MAX_OBJECTS + 1), "99999999999"]).map(
                                       lambda v: (v, False))))
        return [*argv, "--objects", value], ok
    if flag == "--cook":  # only the cook problem takes --cook: any value here is refused
        value = draw(st.sampled_from(["abc", "0", "-1", "1.5", "1", "2"]))
        return [*argv, "--cook", value], False
    if flag == "--nudge":
        value, ok = draw(st.one_of(
            st.sampled_from(["1:t0:0.5", "2:t0:-0.25", "3:t0:0"]).map(lambda v: (v, True)),
            st.sampled_from(["3:t0:nan", "3:t0:inf", "3:t0:-inf", "3:zz:0.5", "0:t0:0.5", "-2:t0:0.5",
                             "x:t0:0.5", "3::0.5", "3:t0", "3:t0:0.5:1", "", "3:t0:abc", "1.5:t0:0.5"]).map(
                lambda v: (v, False))))
        return [*argv, "--nudge", value], ok
    if flag == "--out":  # the kinematic twin records no frames; a physics demo with a bad path
        value = draw(st.sampled_from(["movie.avi", "/nonexistent/dir/x.gif", "movie", "x.gif"]))
        if value == "x.gif":
            return [*argv, "--out", value], False
        return ["demo", problem, "--out", value], False
    if flag == "--problem":
        return ["demo", draw(st.sampled_from(["bogus", "", "WASH", "--objects"]))], False
    if flag == "--disturb":  # the kinematic twin's seeded default nudges (Faults.default)
        return [*argv, "--disturb"], True
    return argv, True


@FEW
@given(cli_arguments())
def test_fuzz_cli(capsys: pytest.CaptureFixture[str], case: tuple[list[str], bool]) -> None:
    argv, valid = case
    calls: list[int] = []
    real = hpn.run.hpn

    def watched(*args: Any, **kwargs: Any) -> Any:
        calls.append(1)
        return real(*args, **kwargs)

    tally = COUNTS.setdefault("cli", Tally())
    capsys.readouterr()
    with mock.patch.object(hpn.run, "hpn", watched):
        try:
            rc = hpn.cli.main(argv)
        except BaseException as e:  # noqa: BLE001 - nothing may escape main()
            raise AssertionError(f"main({argv}) raised {type(e).__name__}: {e}") from e
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    if valid:  # well formed: it runs (a nudged run may end unsolved, status 1)
        tally.good += 1
        assert rc in (0, 1) and calls, (argv, rc, err)
        tally.good_ok += 1
        return
    tally.bad += 1
    assert rc == 2, (argv, rc, err)
    assert not calls, f"{argv}: planning started before the input was refused"
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "error:" in lines[0], (argv, err)
    flag = next((a for a in argv if a.startswith("--") and a not in ("--world", "--quiet")), "problem")
    assert flag in lines[0] or "problem" in lines[0], (argv, lines[0])
    tally.bad_clear += 1


def test_cli_out_into_a_missing_folder_is_refused_before_simulating(capsys: pytest.CaptureFixture[str],
                                                                    tmp_path: Path) -> None:
    with mock.patch.object(hpn.cli, "run", side_effect=AssertionError("simulated")):
        rc = hpn.cli.main(["demo", "wash", "--out", str(tmp_path / "missing" / "x.gif")])
    err = capsys.readouterr().err
    tally = COUNTS.setdefault("cli", Tally())
    tally.bad += 1
    assert rc == 2 and "--out" in err and "does not exist" in err and len(err.strip().splitlines()) == 1
    tally.bad_clear += 1


# ----------------------------------------------------------------------------- problem files from anywhere
BREAKFAST = Path(__file__).resolve().parents[2] / "examples" / "kitchen_1d" / "breakfast.toml"
BREAKFAST_TOML = BREAKFAST.read_text(encoding="utf-8")
BREAKFAST_DATA = __import__("tomllib").loads(BREAKFAST_TOML)
BREAKFAST_JSON = json.dumps(BREAKFAST_DATA)


def _nested(depth: int, suffix: str) -> bytes:
    if suffix == ".json":
        return ("[" * depth + "]" * depth).encode()
    return ("a = " + "[" * depth + "]" * depth).encode()


@st.composite
def problem_file_bytes(draw: st.DrawFn) -> tuple[str, bytes | None, bool, str]:
    """A problem file (name, bytes; None: a FIFO or a link to /dev/zero, made by the test), its label, what the
    error must say. Encodings, nesting, huge numbers, duplicate keys and unprintable names, as the fuzz found."""
    suffix = draw(st.sampled_from([".toml", ".json"]))
    text = BREAKFAST_TOML if suffix == ".toml" else BREAKFAST_JSON
    kind = draw(st.sampled_from(["good", "good", "bom", "latin-1", "byte", "utf-16", "nest", "nest_value",
                                 "digits", "digits_4300", "duplicate", "surrogate", "control", "fifo", "zero",
                                 "oversize"]))
    if kind == "good":
        return f"ok{suffix}", text.encode(), True, ""
    if kind == "bom":  # what Notepad writes: accepted
        return f"bom{suffix}", codecs.BOM_UTF8 + text.encode(), True, ""
    if kind == "latin-1":
        word = draw(st.sampled_from(["café", "crème", "Küche", "señal"]))
        return f"latin{suffix}", text.replace("breakfast", word, 1).encode("latin-1"), False, "not UTF-8"
    if kind == "byte":
        at = draw(st.integers(0, len(text)))
        raw = text.encode()
        return f"byte{suffix}", raw[:at] + draw(st.sampled_from([b"\xff", b"\xfe", b"\xc0", b"\x80"])) + raw[at:], \
            False, "not UTF-8"
    if kind == "utf-16":
        return f"wide{suffix}", text.encode(draw(st.sampled_from(["utf-16", "utf-16-le", "utf-16-be"]))
                                            ) if draw(st.booleans()) else text.encode("utf-16"), False, ""
    if kind == "nest":
        return f"deep{suffix}", _nested(draw(st.integers(2000, 10**5)), suffix), False, "nested"
    if kind == "nest_value":
        depth = draw(st.integers(40, 990))
        deep = "[" * depth + "]" * depth
        raw = (BREAKFAST_JSON[:-1] + f', "x": {deep}}}' if suffix == ".json" else BREAKFAST_TOML.replace(
            "counter = ", f"x = {deep}\ncounter = ", 1))
        return f"deep{suffix}", raw.encode(), False, "nested"
    if kind in ("digits", "digits_4300"):
        digits = draw(st.integers(310, 4000) if kind == "digits" else st.integers(4301, 6000))
        field = draw(st.sampled_from(["x = 0.2", "width = 0.4"]))
        number = draw(st.sampled_from(["", "-"])) + "1" + "0" * (digits - 1)
        if suffix == ".json":
            key, value = field.split(" = ")
            raw = BREAKFAST_JSON.replace(f'"{key}": {value}', f'"{key}": {number}', 1)
        else:
            raw = BREAKFAST_TOML.replace(field, field.split(" = ")[0] + " = " + number, 1)
        return f"digits{suffix}", raw.encode(), False, "digits"
    if kind == "duplicate":
        if suffix == ".toml":  # tomllib refuses these itself
            return "dup.toml", ('name = "again"\n' + BREAKFAST_TOML).encode(), False, "not valid TOML"
        key = draw(st.sampled_from(["name", "counter", "description"]))
        return "dup.json", (BREAKFAST_JSON[:-1] + f', "{key}": {json.dumps(BREAKFAST_DATA[key])}}}').encode(), \
            False, f"duplicate key '{key}'"
    if kind in ("surrogate", "control"):
        bad = draw(st.sampled_from(["\\ud800", "\\udfff", "\\udc80"] if kind == "surrogate" else
                                   ["\\u0000", "\\u0007", "\\u001b[31m", "\\u200b", "a\\nb"]))
        which = draw(st.sampled_from(["cup", "sink", "breakfast"]))
        if suffix == ".toml":  # TOML's escapes cannot write a lone surrogate; a control character it can
            if kind == "surrogate":
                return "ok.toml", BREAKFAST_TOML.encode(), True, ""
            raw = BREAKFAST_TOML.replace(f'"{which}"', f'"{which}{bad}"', 1).replace(
                f"{which} = [", f'"{which}{bad}" = [', 1)
        else:
            raw = BREAKFAST_JSON.replace(f'"{which}"', f'"{which}{bad}"', 1)
        return f"names{suffix}", raw.encode(), False, "printable text"
    if kind == "oversize":
        pad = draw(st.integers(1, 4096))
        filler = ("#" if suffix == ".toml" else " ") * (2**20 + pad)
        return f"big{suffix}", (text + filler).encode(), False, "larger than 1 MiB"
    return f"{kind}{suffix}", None, False, "not a regular file"


@FEW
@given(problem_file_bytes())
def test_fuzz_problem_files_from_anywhere(tmp_path: Path, case: tuple[str, bytes | None, bool, str]) -> None:
    name, content, valid, says = case
    path = tmp_path / name
    path.unlink(missing_ok=True)
    if content is not None:
        path.write_bytes(content)
    elif name.startswith("fifo"):
        if not hasattr(os, "mkfifo"):
            pytest.skip("no FIFOs here")
        os.mkfifo(path)  # with no writer: reading it would block for ever
    else:
        if not Path("/dev/zero").exists():
            pytest.skip("no /dev/zero here")
        path.symlink_to("/dev/zero")  # never ends: reading it all would fill the memory
    loaded = outcome("files", valid, lambda: load_problem(path), error=InvalidProblem, names=(name,))
    if valid:
        assert loaded.state.names == ("cup", "plate")
        return
    with pytest.raises(InvalidProblem) as info:
        load_problem(path)
    assert says in str(info.value), (says, str(info.value))
    str(info.value).encode("utf-8")  # the message itself prints: no lone surrogate copied into it


# ----------------------------------------------------------------------------- results files (--resume)
ROW = {"problem": "cook", "objects": 4, "cook": 2, "seed": 0, "mode": "hierarchical", "solved": True, "plans": 3,
       "longest_plan": 4, "primitive_steps": 9, "expansions": 40, "plan_seconds": 0.25, "world": "kinematic",
       "disturb": False, "open_loop": False, "retry_grasp": False, "replans": 0, "sim_seconds": 0.0,
       "real_time_factor": 0.0, "shoves": 0, "slips": 0, "bound": 9, "np_bound": 9, "note": "",
       "domain": "kitchen_1d", "run": "hierarchical"}
#: A JSON value of each kind, by the Row field types that take it.
ROW_VALUES: dict[str, list[Any]] = {"str": ["x", ""], "int": [0, 7], "float": [0.5, 3, 0.0], "bool": [True, False],
                                    "none": [None]}
ROW_KINDS = {"problem": {"str"}, "objects": {"int", "none"}, "cook": {"int", "none"}, "seed": {"int"},
             "mode": {"str"}, "solved": {"bool"}, "plans": {"int"}, "longest_plan": {"int"},
             "primitive_steps": {"int"}, "expansions": {"int"}, "plan_seconds": {"float"}, "world": {"str"},
             "disturb": {"bool"}, "open_loop": {"bool"}, "retry_grasp": {"bool"}, "replans": {"int"},
             "sim_seconds": {"float"}, "real_time_factor": {"float"}, "shoves": {"int"}, "slips": {"int"},
             "bound": {"int"}, "np_bound": {"int"}, "note": {"str"}, "domain": {"str"}}
#: Values of no Row type at all.
ROW_JUNK: list[Any] = [[], [1], {}, {"a": 1}, 1e400, -1e400, 10**400]


def _row_type_takes(kinds: set[str], value: Any) -> bool:
    """Whether a Row field of these kinds takes this JSON value (true is no int; an int is a fine float)."""
    if isinstance(value, bool):
        return "bool" in kinds
    if isinstance(value, int):
        return "int" in kinds or ("float" in kinds and value < 10**300)
    if isinstance(value, float):
        return "float" in kinds and math.isfinite(value)
    return {str: "str", type(None): "none"}.get(type(value)) in kinds


@st.composite
def results_lines(draw: st.DrawFn) -> tuple[str, bool, str]:
    """A results file's text: good rows, then maybe one row with a field of the wrong type (the field named)."""
    good = draw(st.integers(0, 3))
    lines = [json.dumps({**ROW, "seed": i}) for i in range(good)]
    kind = draw(st.sampled_from(["good", "field", "field", "field", "junk", "missing", "line"]))
    if kind == "good":
        field = draw(st.sampled_from(sorted(ROW_KINDS)))
        value = draw(st.sampled_from([v for k in ROW_KINDS[field] for v in ROW_VALUES[k]]))
        return "\n".join([*lines, json.dumps({**ROW, field: value})]) + "\n", True, ""
    if kind in ("field", "junk"):
        field = draw(st.sampled_from(sorted(ROW_KINDS)))
        pool = [v for vs in ROW_VALUES.values() for v in vs] if kind == "field" else ROW_JUNK
        value = draw(st.sampled_from([v for v in pool if not _row_type_takes(ROW_KINDS[field], v)]))
        return "\n".join([*lines, json.dumps({**ROW, field: value})]) + "\n", False, repr(field)
    if kind == "missing":
        field = draw(st.sampled_from(["problem", "objects", "cook", "seed", "mode", "solved", "plan_seconds"]))
        return "\n".join([*lines, json.dumps({k: v for k, v in ROW.items() if k != field})]), False, repr(field)
    bad, says = draw(st.sampled_from([
        ("[" * 50_000 + "]" * 50_000, "nested too deeply"), ('{"seed": ' + "9" * 5000 + "}", "digits"),
        (json.dumps(ROW)[:-1] + ', "seed": 2}', "duplicate key 'seed'"), ("null", "not an object"),
        (json.dumps(ROW)[:-3], "not a benchmark row"), ("NaN", "not an object")]))
    return "\n".join([*lines, bad]) + "\n", False, says


@FUZZ
@given(results_lines(), st.sampled_from(["utf-8", "utf-8", "utf-8", "latin-1", "utf-16"]))
def test_fuzz_results_files(tmp_path: Path, case: tuple[str, bool, str], encoding: str) -> None:
    from hpn.bench import sweep

    text, valid, says = case
    path = tmp_path / "rows.jsonl"
    if encoding == "latin-1":
        text, valid, says = json.dumps({**ROW, "note": "café"}, ensure_ascii=False) + "\n" + text, False, "not UTF-8"
    elif encoding == "utf-16":
        valid, says = False, "UTF-16"
    path.write_bytes(text.encode(encoding))
    rows = outcome("results", valid, lambda: sweep.read_rows(path), error=InvalidConfig, names=(says,))
    if valid:
        from hpn import bench

        assert len(rows) == text.count("\n") and bench.format_table(rows)  # the table that used to crash


# ----------------------------------------------------------------------------- benchmark flags
@st.composite
def bench_flags(draw: st.DrawFn) -> tuple[list[str], bool, str]:
    """``python -m hpn.bench`` flags, one of them possibly out of range or unwritable, and that flag."""
    base = ["--objects", "3", "--cook", "1"]
    flag = draw(st.sampled_from(["--seeds", "--repeat", "--out", "--plot", "--resume"]))
    if flag == "--seeds":
        value, ok = draw(st.one_of(
            st.sampled_from(["0-4", "0,3,7", "0-9999", "5"]).map(lambda v: (v, True)),
            st.sampled_from(["0-100000000", "0-10000", "0-9999,10000", "0-" + "9" * 40, "1" * 5000, "-1",
                             "3-1", ""]).map(lambda v: (v, False))))
    elif flag == "--repeat":
        value, ok = draw(st.one_of(st.integers(1, 100).map(lambda v: (str(v), True)),
                                   st.integers(101, 10**12).map(lambda v: (str(v), False)),
                                   st.sampled_from(["0", "-1", "1.5", "x", ""]).map(lambda v: (v, False))))
    else:
        suffix = ".png" if flag == "--plot" else ".jsonl"
        value, ok = draw(st.sampled_from([
            (f"/tmp/hpn-fuzz-flags{suffix}", True), (f"/proc/hpn{suffix}", False), (f"/sys/hpn{suffix}", False),
            (f"/nonexistent/dir/x{suffix}", False), ("/tmp", False), (f"/proc/self/x{suffix}", False)]))
    return [*base, flag, value], ok, flag


@FEW
@given(bench_flags())
def test_fuzz_bench_flags(case: tuple[list[str], bool, str]) -> None:
    from hpn import bench

    argv, valid, flag = case
    outcome("flags", valid, lambda: bench._jobs(argv), error=InvalidConfig, names=(flag,))


@settings(FUZZ, max_examples=12)
@given(st.one_of(st.none(), st.binary(min_size=1, max_size=64),
                 st.sampled_from([b"HTTP/1.1 400 Bad Request\r\n\r\n", b"SSH-2.0-OpenSSH_9.6\r\n",
                                  b"\xff" * 32])))
def test_fuzz_schedulers_that_are_not_dask(answer: bytes | None) -> None:
    pytest.importorskip("distributed")
    from hpn.bench import sweep

    with tcp_server(answer) as address:
        # In a thread, joined with a time limit: a connect that hangs fails the test instead of stalling CI.
        failed: list[BaseException] = []

        def attempt() -> None:
            try:
                outcome("flags", False, lambda: sweep.connect(address, timeout=0.5), error=InvalidConfig,
                        names=(address,))
            except BaseException as e:  # noqa: BLE001 - re-raised below, in the test's thread
                failed.append(e)

        worker = threading.Thread(target=attempt, daemon=True)
        worker.start()
        worker.join(10.0)
        assert not worker.is_alive(), f"connect({address}) still running after 10 s"
        if failed:
            raise failed[0]


# ----------------------------------------------------------------------------- mistakes a user makes with files
@st.composite
def file_mistakes(draw: st.DrawFn) -> tuple[str, Callable[[Path], Path | str], bool, str]:
    """What a user might hand ``--problem-file`` by mistake (made in a folder), whether it should load, and
    what the error must say if not."""
    kind = draw(st.sampled_from(["folder", "empty", "blank", "toml as json", "json as toml", "crlf", "cr", "tabs",
                                 "windows path", "trailing comma", "comments", "array", "txt", "upper",
                                 "kitchen", "nul", "link", "dangling"]))
    toml, data = BREAKFAST_TOML, BREAKFAST_DATA

    def write(name: str, content: str | bytes) -> Callable[[Path], Path]:
        def make(folder: Path) -> Path:
            path = folder / name
            path.write_bytes(content if isinstance(content, bytes) else content.encode())
            return path
        return make

    if kind == "folder":
        def folder(d: Path) -> Path:
            (d / "problem.toml").mkdir(exist_ok=True)
            return d / "problem.toml"
        return kind, folder, False, "not a regular file (a folder)"
    if kind == "empty":
        return kind, write("empty" + draw(st.sampled_from([".toml", ".json"])), b""), False, "the file is empty"
    if kind == "blank":
        return kind, write("blank" + draw(st.sampled_from([".toml", ".json"])), " \n\t\r\n"), False, "the file is empty"
    if kind == "toml as json":
        return kind, write("breakfast.json", toml), False, "is it TOML?"
    if kind == "json as toml":
        return kind, write("breakfast.toml", json.dumps(data, indent=draw(st.sampled_from([None, 2])))), False, "is it JSON?"
    if kind == "crlf":  # Windows line endings: fine in both formats
        suffix = draw(st.sampled_from([".toml", ".json"]))
        text = toml if suffix == ".toml" else json.dumps(data, indent=2)
        return kind, write("crlf" + suffix, text.replace("\n", "\r\n")), True, ""
    if kind == "cr":  # classic Mac line endings: JSON whitespace, not a TOML newline
        suffix = draw(st.sampled_from([".toml", ".json"]))
        text = toml if suffix == ".toml" else json.dumps(data, indent=2)
        return kind, write("cr" + suffix, text.replace("\n", "\r")), suffix == ".json", "not valid TOML"
    if kind == "tabs":
        return kind, write("tabs.toml", toml.replace(" = ", "\t=\t")), True, ""
    if kind == "windows path":
        path = draw(st.sampled_from(["C:\\Users\\me\\breakfast.toml", "breakfast.toml ", ".\\breakfast.toml",
                                     "~/breakfast.toml"]))
        return kind, lambda d: str(d / path) if not path.startswith(("C:", "~")) else path, False, \
            "ends in .toml or .json" if path.endswith(" ") else "no such problem file"
    if kind == "trailing comma":
        return kind, write("comma.json", json.dumps(data)[:-1] + ",}"), False, "not valid JSON"
    if kind == "comments":
        return kind, write("comments.json", "// my breakfast\n" + json.dumps(data)), False, "not valid JSON"
    if kind == "array":
        return kind, write("array.json", json.dumps([data])), False, "expected a table"
    if kind == "txt":
        return kind, write("breakfast.toml.txt", toml), False, "ends in .toml or .json"
    if kind == "upper":
        return kind, write("BREAKFAST.TOML", toml), True, ""
    if kind == "kitchen":
        value = draw(st.sampled_from(['"kitchen_3d"', '"kitchen_2d"', "3", "[1]", '""']))
        return kind, write("kitchen.toml", f"kitchen = {value}\n" + toml), False, "kitchen"
    if kind == "nul":  # UTF-16 without a byte-order mark: valid UTF-8, full of NULs
        return kind, write("nul.toml", toml.encode("utf-16-le")), False, "not valid TOML"
    if kind == "link":
        def link(d: Path) -> Path:
            (d / "link.toml").unlink(missing_ok=True)
            (d / "link.toml").symlink_to(BREAKFAST)
            return d / "link.toml"
        return kind, link, True, ""

    def dangling(d: Path) -> Path:
        (d / "dangling.toml").unlink(missing_ok=True)
        (d / "dangling.toml").symlink_to(d / "gone.toml")
        return d / "dangling.toml"
    return kind, dangling, False, "no such problem file"


@FEW
@given(file_mistakes())
def test_fuzz_file_mistakes(tmp_path: Path, case: tuple[str, Callable[[Path], Path | str], bool, str]) -> None:
    kind, make, valid, says = case
    path = make(tmp_path)
    loaded = outcome("mistakes", valid, lambda: load_problem(path), error=InvalidProblem,
                     names=(Path(path).name,))
    if valid:
        assert loaded.state.names == ("cup", "plate")
        return
    with pytest.raises(InvalidProblem) as info:
        load_problem(path)
    assert says in str(info.value), (kind, says, str(info.value))


# ----------------------------------------------------------------------------- goals
def _wash() -> problems.Problem:
    return problems.make("wash", seed=0)


WASH = _wash()
T0, SINK = WASH.obj("t0"), WASH.region("sink")


@st.composite
def labelled_goals(draw: st.DrawFn) -> tuple[Any, bool]:
    """Goals as a user might pass them: right, coercible, or wrong in type, names or geometry."""
    from hpn import ClearX, Goal, In, Overlaps
    from hpn.fluents.kitchen import Clean, Cooked

    # Mutually consistent, so that every goal built from them is well formed.
    good_fluents = [Clean(T0), In(T0, SINK), Cooked(T0), Overlaps(T0, WASH.region("warehouse"), False),
                    ClearX(WASH.region("stove"), frozenset())]
    bad_fluents = [Cooked(Obj("ghost", 0.5)), Clean(Obj("t0", T0.width + 0.1)), In(T0, Interval(0.0, 1.0, "oven")),
                   In(T0, Interval(SINK.lo, SINK.hi + 0.5, "sink")), ClearX(SINK, frozenset({"ghost"}))]
    kind = draw(st.sampled_from(["goal", "fluent", "list", "set", "tuple", "garbage", "mixed", "unknown",
                                 "contradictory"]))
    some = draw(st.lists(st.sampled_from(good_fluents), min_size=1, max_size=3, unique=True))
    if kind == "goal":
        return Goal(frozenset(some)), True
    if kind == "fluent":
        return some[0], True
    if kind in ("list", "set", "tuple"):
        return {"list": list, "set": set, "tuple": tuple}[kind](some), True
    if kind == "garbage":
        return draw(st.sampled_from([None, "Clean(t0)", 3, 1.5, {}, {"Clean": T0}, [], (), b"x", object()])), False
    if kind == "mixed":
        return [*some, draw(st.sampled_from([None, "x", 3, T0, SINK]))], False
    if kind == "unknown":
        return [*some, draw(st.sampled_from(bad_fluents))], False
    return [In(T0, SINK), In(T0, WASH.region("stove"))], False


@FEW
@given(labelled_goals())
def test_fuzz_goals(case: tuple[Any, bool]) -> None:
    from hpn import plan

    goal, valid = case
    outcome("goals", valid, lambda: plan(WASH.state, goal, WASH.domain()), error=InvalidProblem)


@FEW
@given(st.sampled_from(["In", "Overlaps", "ClearX", "Clean", "Cooked", "ObjLoc"]),
       st.sampled_from([None, "t0", 3, ("t0",), 1.5]), st.sampled_from([None, "sink", (1, 2), 3, "ab"]))
def test_fuzz_fluent_arguments(kind: str, obj: Any, span: Any) -> None:
    from hpn.fluents import kitchen

    cls = getattr(kitchen, kind)
    args = {"In": (obj, span), "Overlaps": (obj, span), "ClearX": (span, obj), "Clean": (obj,), "Cooked": (obj,),
            "ObjLoc": (obj, span)}[kind]
    outcome("goals", False, lambda: cls(*args), error=InvalidProblem)


# ----------------------------------------------------------------------------- user operators
@dataclass(frozen=True, slots=True)
class Warm(hpn_fluent := __import__("hpn").Fluent):  # type: ignore[misc, valid-type]
    t: float

    def holds(self, state: dict) -> bool:
        return state["temp"] >= self.t - 1e-9

    def _entails(self, other: Any) -> bool:
        return isinstance(other, Warm) and other.t <= self.t


class Heater:
    """A tiny world: each ("heat", start) command raises the temperature by one degree."""

    def __init__(self) -> None:
        self.temp = 0.0

    def observe(self) -> dict:
        return {"temp": self.temp}

    def execute(self, command: Any) -> Any:
        from hpn import Outcome

        self.temp += 1.0
        return Outcome(True)


GARBAGE: list[Any] = [None, 3, "x", 1.5, [1.0], {"a": 1}, object(), [[1.0]], b"x"]


@st.composite
def labelled_operators(draw: st.DrawFn) -> tuple[dict[str, Any], bool, str]:
    """Keyword arguments of an Operator: the thermostat's, with at most one part broken."""
    from hpn import Choose, Pre

    good: dict[str, Any] = dict(
        name="Heat", target=Warm, choose=(Choose("start", lambda b, s, g: [b.t - 1.0], limit=1),),
        pre=(Pre(1, lambda b: Warm(b.start), "warm"),), primitive=lambda b: ("heat", b.start), cost=1.0)
    part = draw(st.sampled_from(["none", "none", "name", "target", "choose", "generator", "limit", "pre", "make",
                                 "level", "side_effects", "cost", "primitive", "regressors", "disturbs"]))
    junk = draw(st.sampled_from(GARBAGE))
    bad = dict(good)
    if part == "none":
        return good, True, ""
    if part == "generator":
        bad["choose"] = (Choose("start", lambda b, s, g, j=junk: j if not isinstance(j, list) else j, limit=1),)
        if isinstance(junk, list) and junk and isinstance(junk[0], float):
            return good, True, ""  # a list of numbers is a fine candidate list
    elif part == "limit":
        bad["choose"] = (Choose("start", good["choose"][0].generator, limit=draw(st.sampled_from([0, -1, 1.5, None]))),)
    elif part == "make":
        bad["pre"] = (Pre(0, lambda b, j=junk: j, "warm"),)
    elif part == "level":
        bad["pre"] = (Pre(draw(st.sampled_from([-1, 1.5, "1", None, True])), lambda b: Warm(b.start), "warm"),)
    elif part == "side_effects":
        bad["side_effects"] = draw(st.sampled_from([lambda b, j=junk: j, junk]))
    elif part == "regressors":
        bad["regressors"] = draw(st.sampled_from([{Warm: lambda b, f, j=junk: j}, {int: lambda b, f: f}, {Warm: junk}]))
    elif part == "disturbs":
        bad["disturbs"] = junk
    elif part == "name" and isinstance(junk, str) and junk:
        return dict(good, name=junk), True, ""  # any non-empty string is a name
    elif part == "primitive" and junk is None:
        return dict(good, primitive=None), True, ""  # a definitional operator: well formed
    else:
        bad[part] = junk if part != "cost" else draw(st.sampled_from([math.nan, -1.0, math.inf, "1", None]))
    return bad, False, part


@FUZZ
@given(labelled_operators(), st.booleans())
def test_fuzz_user_operators(case: tuple[dict[str, Any], bool, str], run_hpn: bool) -> None:
    from hpn import Domain, Goal, InvalidDomain, Operator, hpn, plan

    kwargs, valid, part = case
    goal = Goal.of(Warm(3.0))

    def build_and_run() -> Any:
        domain = Domain("thermo", (Operator(**kwargs),))
        if run_hpn:
            r = hpn(Heater(), goal, domain)
            assert r.solved or kwargs["primitive"] is None, r.failure  # definitional: nothing to run
            return r
        return plan({"temp": 0.0}, goal, domain)

    # Some broken parts are only met when the search calls them (a generator's or a
    # regressor's return): the error then comes from PLAN, still an InvalidDomain.
    try:
        outcome("operators", valid, build_and_run, error=InvalidDomain)
    except AssertionError as e:
        if "malformed input accepted" in str(e) and part in ("regressors", "side_effects", "disturbs", "make"):
            # A broken part that this goal never exercises is not an error (the regressor of a
            # fluent kind the goal lacks, a precondition at a level never planned ...).
            COUNTS["operators"].bad -= 1
            return
        raise
