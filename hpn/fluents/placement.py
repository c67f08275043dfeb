"""The placement fluents, written once for every geometry: where objects are and what is clear.

``ObjLoc``, ``In``, ``Overlaps`` and ``ClearX`` and their regression through a
pick-and-place are shared by the 1-D kitchen (intervals along a counter), the
2-D kitchen (shapely polygons on a floor plan) and any geometric domain a user
writes. They never look at coordinates themselves: every geometric question
goes to the :class:`Space` their arguments live in (``obj.space``,
``span.space``). A new geometry implements that small interface (see
:class:`hpn.geometry.line.Line` and :class:`hpn.geometry.plane.Plane`; every
member is listed in :data:`SPACE_MEMBERS` and checked by :func:`check_space`)
and gets the fluents, their ``entails`` / ``contradicts`` inference and the
regression rules. A new line needs no code at all: ``Line("shelf")``.

The fluents read a state only through the space (``pose``, ``observed``,
``offenders``), and ``state.held`` if the state has it (the name of the object
in hand, which is nowhere; a state without ``held`` holds nothing).

Tolerances, per space (``space.tol`` and ``space.clear``, optional, default
:data:`~hpn.numbers.TOL` and :data:`~hpn.numbers.CLEAR`). ``holds`` is
evaluated on an observed state, where a placed object may lie ``tol`` off its
pose; two objects may interpenetrate by ``clear`` (contact error) and still
count as not overlapping. The
inference rules are written so that they stay sound under these tolerances:
if ``f`` entails ``g`` then ``g`` holds wherever ``f`` does, and if they
contradict no state satisfies both. A space may answer its *sufficient*
questions (``always_overlaps``, ``never_overlaps``) conservatively (False when
unsure) and its *possibility* questions (``can_avoid``, ``can_coexist``)
conservatively (True when unsure), and ``placements_gap`` may underestimate:
inference then misses some consequences but never claims a false one.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any, ClassVar, Protocol

from hpn.errors import InvalidProblem
from hpn.fluents.base import Fluent, fluent_class
from hpn.numbers import CLEAR, EPS, TOL
from hpn.operators.base import REJECT, Reject

__all__ = ["PICKPLACE_REGRESSORS", "PLACEMENTS", "SPACE_MEMBERS", "ClearX", "In", "ObjLoc", "Overlaps", "Space", "check_space", "regress_clearx_through_pickplace", "regress_placement_through_pickplace"]



class Space(Protocol):
    """The geometric questions the placement fluents ask; one instance per geometry.

    Terms: a *pose* is where an object is (a float on the line, ``(x, y)`` on
    the plane); a *footprint* is the space an object at a pose takes; a *span*
    is a region or a swept volume (hashable, named or not); *placements* is the
    set of poses that put an object inside a region (``None`` if it cannot
    fit). "Overlaps by more than t" is the space's penetration measure (a length
    on the line, a depth on the plane): two footprints overlapping by at most
    the space's ``clear`` are touching, not colliding. Moving an object by ``d`` (in
    ``pose_gap``) must change any overlap by at most ``d``.

    Optional members: ``snap_pose(pose)`` (the canonical pose an ``ObjLoc``
    stores; without it the pose is kept as given), ``tol`` and ``clear`` (the
    pose and contact tolerances, numbers >= 0 in the space's units; default
    :data:`~hpn.numbers.TOL` and :data:`~hpn.numbers.CLEAR`).
    """

    name: str
    #: Whether a true ``ObjLoc`` may be re-achieved (see :attr:`ObjLoc.reachievable`).
    reachieve_poses: bool
    #: Optional: the pose tolerance (default :data:`~hpn.numbers.TOL`): how far an observed object
    #: may lie from its pose and still count as there.
    tol: float
    #: Optional: the contact tolerance (default :data:`~hpn.numbers.CLEAR`): how far two footprints
    #: may interpenetrate and still count as not overlapping.
    clear: float

    def snap_pose(self, pose: Any) -> Any:
        """Optional: the canonical form of ``pose`` that ``ObjLoc`` stores (refuse a malformed one)."""

    def pose(self, state: Any, name: str) -> Any:
        """The observed pose of object ``name``."""

    def footprint(self, obj: Any, pose: Any) -> Any:
        """The footprint of ``obj`` at ``pose``."""

    def observed(self, state: Any, name: str) -> Any:
        """The footprint of object ``name`` where it is now."""

    def pose_gap(self, p: Any, q: Any) -> float:
        """How far apart two poses are (the metric of the pose tolerance)."""

    def overlaps(self, span: Any, fp: Any, more_than: float) -> bool:
        """Whether footprint ``fp`` overlaps ``span`` by more than ``more_than``."""

    def footprints_overlap(self, a: Any, b: Any, more_than: float) -> bool:
        """Whether two footprints overlap by more than ``more_than``."""

    def inside(self, region: Any, fp: Any, tol: float) -> bool:
        """Whether footprint ``fp`` lies inside ``region`` (within ``tol``)."""

    def placements(self, obj: Any, region: Any) -> Any | None:
        """The poses putting ``obj`` inside ``region``; None if it cannot fit."""

    def always_overlaps(self, obj: Any, placements: Any, span: Any, more_than: float) -> bool:
        """True only if ``obj`` at every one of ``placements`` overlaps ``span`` by more than ``more_than``."""

    def never_overlaps(self, obj: Any, placements: Any, span: Any, more_than: float) -> bool:
        """True only if ``obj`` at none of ``placements`` overlaps ``span`` by more than ``more_than``."""

    def can_avoid(self, obj: Any, placements: Any, fp: Any, more_than: float) -> bool:
        """False only if ``obj`` at every one of ``placements`` overlaps ``fp`` by more than ``more_than``."""

    def can_coexist(self, a: Any, pa: Any, b: Any, pb: Any, more_than: float) -> bool:
        """False only if no placements of ``a`` in ``pa`` and ``b`` in ``pb`` overlap by at most ``more_than``."""

    def placements_gap(self, pa: Any, pb: Any) -> float:
        """The distance between two placement sets (at most the true one; negative if they meet)."""

    def within(self, inner: Any, outer: Any) -> bool:
        """Whether span ``inner`` lies inside span ``outer``."""

    def offenders(self, state: Any, span: Any, more_than: float) -> list[str]:
        """Names, sorted or in a fixed order, of the objects overlapping ``span`` by more than ``more_than``."""


#: The members every space must have: its attributes, then its methods (see :class:`Space`).
SPACE_ATTRIBUTES = ("name", "reachieve_poses")
SPACE_METHODS = ("pose", "footprint", "observed", "pose_gap", "overlaps", "footprints_overlap", "inside",
                 "placements", "always_overlaps", "never_overlaps", "can_avoid", "can_coexist",
                 "placements_gap", "within", "offenders")
SPACE_MEMBERS = SPACE_ATTRIBUTES + SPACE_METHODS
#: What a space may have: ``snap_pose`` a method, ``tol`` and ``clear`` numbers >= 0.
SPACE_OPTIONAL = ("snap_pose", "tol", "clear")


def check_space(space: Any) -> str | None:
    """Why ``space`` is not a :class:`Space` (a sentence naming the first missing or wrong member), or None."""
    who = f"space {getattr(space, 'name', None) or type(space).__name__!r}"
    for m in SPACE_MEMBERS:
        if not hasattr(space, m):
            return f"{who} lacks the required member {m!r} (a space needs: {', '.join(SPACE_MEMBERS)})"
    if not isinstance(space.name, str) or not space.name:
        return f"{who}: name must be a non-empty string, got {space.name!r}"
    if not isinstance(space.reachieve_poses, bool):
        return f"{who}: reachieve_poses must be True or False, got {space.reachieve_poses!r}"
    for m in (*SPACE_METHODS, "snap_pose"):
        if hasattr(space, m) and not callable(getattr(space, m)):
            return f"{who}: {m} must be a method, got {getattr(space, m)!r}"
    for m in ("tol", "clear"):
        v = getattr(space, m, 0.0)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
            return f"{who}: {m} must be a finite number >= 0, got {v!r}"
    return None


def _tol(space: Any) -> float:
    """The space's pose tolerance (``space.tol``, default TOL)."""
    return getattr(space, "tol", TOL)


def _clear(space: Any) -> float:
    """The space's contact tolerance (``space.clear``, default CLEAR)."""
    return getattr(space, "clear", CLEAR)


def _check(obj: object, span: object, who: str) -> None:
    space = getattr(obj, "space", None)
    if space is None or not isinstance(getattr(obj, "name", None), str):
        raise InvalidProblem(f"{who}: expected an object (e.g. problem.obj('t0')), got {obj!r}")
    if span is not None and getattr(span, "space", None) != space:
        raise InvalidProblem(f"{who}: expected a region of the same geometry as {obj!r} "
                             f"(e.g. problem.region('sink')), got {span!r}")


@fluent_class
class ObjLoc(Fluent):
    """``obj`` rests at pose ``loc`` (within the pose tolerance)."""

    obj: Any
    loc: Any
    rivals: ClassVar[tuple[type, ...]] = ()  # set below the placement classes: ObjLoc, In, Overlaps, ClearX

    def __post_init__(self) -> None:
        _check(self.obj, None, "ObjLoc")
        snap_pose = getattr(self.obj.space, "snap_pose", None)
        if snap_pose is not None:
            object.__setattr__(self, "loc", snap_pose(self.loc))

    @property
    def reachievable(self) -> bool:  # type: ignore[override]
        """Whether the planner may plan to put ``obj`` back at ``loc`` when it is there now: the
        space decides (``Space.reachieve_poses``). Both kitchens allow it: a box cooked and put back
        where it was, or moved out of the way and back, re-achieves its place."""
        return self.obj.space.reachieve_poses  # type: ignore[no-any-return]

    @property
    def footprint(self) -> Any:
        """The space ``obj`` takes at ``loc``."""
        return self.obj.space.footprint(self.obj, self.loc)

    @property
    def lo(self) -> float:
        """On the line: the left edge."""
        return self.footprint[0]

    @property
    def hi(self) -> float:
        """On the line: the right edge."""
        return self.footprint[1]

    @property
    def subject(self) -> str:
        return self.obj.name

    def holds(self, state: Any) -> bool:
        name, sp = self.obj.name, self.obj.space
        return (getattr(state, "held", None) != name
                and sp.pose_gap(sp.pose(state, name), self.loc) <= _tol(sp) + EPS)

    def _entails(self, other: Fluent) -> bool:
        if getattr(other, "obj", None) != self.obj:
            return False
        if isinstance(other, In):
            return self.obj.space.inside(other.region, self.footprint, EPS)
        if isinstance(other, Overlaps):
            # Where ObjLoc holds the object may lie TOL + EPS off, so the overlap may be that much
            # smaller; Overlaps holds beyond CLEAR + EPS.
            sp = self.obj.space
            if other.value:
                return sp.overlaps(other.span, self.footprint, _clear(sp) + _tol(sp) + 2 * EPS)
            return not sp.overlaps(other.span, self.footprint, EPS)
        return False

    def _contradicts(self, other: Fluent) -> bool:
        sp = self.obj.space
        tol, clear = _tol(sp), _clear(sp)
        if isinstance(other, ObjLoc):
            if other.obj == self.obj:
                return sp.pose_gap(other.loc, self.loc) > 2 * tol + 2 * EPS  # each holds within TOL + EPS
            return sp.footprints_overlap(self.footprint, other.footprint, clear)
        if isinstance(other, In):
            if other.obj == self.obj:
                return not sp.inside(other.region, self.footprint, 2 * tol + 2 * EPS)
            rng = other._range()
            if rng is None:
                return False  # In(other) contradicts itself; not this pair's business
            return not sp.can_avoid(other.obj, rng, self.footprint, clear)
        if isinstance(other, Overlaps) and other.obj == self.obj:
            if other.value:
                return not sp.overlaps(other.span, self.footprint, EPS)
            # Where ObjLoc holds the box may lie TOL + EPS off; Overlaps holds beyond CLEAR + EPS: a
            # contradiction needs more than the sum (one EPS short of it was unsound on a slanted span).
            return sp.overlaps(other.span, self.footprint, clear + tol + 3 * EPS)
        if isinstance(other, ClearX) and self.obj.name not in other.excluded:
            return sp.overlaps(other.span, self.footprint, clear + tol + 3 * EPS)
        return False

    def objects(self) -> frozenset[str]:
        return frozenset((self.obj.name,))

    def __repr__(self) -> str:
        loc = self.loc
        text = f"{loc:g}" if isinstance(loc, float) else ", ".join(f"{v:g}" for v in loc)
        return f"ObjLoc({self.obj}, {text})"


@fluent_class
class In(Fluent):
    """``obj`` lies entirely inside ``region``."""

    obj: Any
    region: Any
    rivals: ClassVar[tuple[type, ...]] = ()  # set below: In, Overlaps, ClearX

    def __post_init__(self) -> None:
        _check(self.obj, self.region, "In")

    @property
    def subject(self) -> str:
        return self.obj.name

    def holds(self, state: Any) -> bool:
        name = self.obj.name
        sp = self.obj.space
        return getattr(state, "held", None) != name and sp.inside(self.region, sp.observed(state, name), _tol(sp) + EPS)

    def _range(self) -> Any | None:
        return self.obj.space.placements(self.obj, self.region)

    def _entails(self, other: Fluent) -> bool:
        if getattr(other, "obj", None) != self.obj:
            return False
        rng = self._range()
        if rng is None:
            return False
        sp = self.obj.space
        if isinstance(other, In):
            return sp.within(self.region, other.region)
        if isinstance(other, Overlaps):
            if other.value:  # as ObjLoc: holds within TOL + EPS
                return sp.always_overlaps(self.obj, rng, other.span, _clear(sp) + _tol(sp) + 2 * EPS)
            return sp.never_overlaps(self.obj, rng, other.span, EPS)
        return False

    def _contradicts(self, other: Fluent) -> bool:
        rng = self._range()
        if rng is None:
            return False  # self-contradictory on its own; goal validation reports it
        sp = self.obj.space
        tol, clear = _tol(sp), _clear(sp)
        if isinstance(other, In):
            other_rng = other._range()
            if other_rng is None:
                return False
            if other.obj == self.obj:
                return sp.placements_gap(rng, other_rng) > 2 * tol + 2 * EPS
            return not sp.can_coexist(self.obj, rng, other.obj, other_rng, clear)
        if isinstance(other, Overlaps) and other.obj == self.obj:
            if other.value:
                return sp.never_overlaps(self.obj, rng, other.span, EPS)
            return sp.always_overlaps(self.obj, rng, other.span, clear + tol + EPS)
        if isinstance(other, ClearX) and self.obj.name not in other.excluded:
            return sp.always_overlaps(self.obj, rng, other.span, clear + tol + EPS)
        return False

    def objects(self) -> frozenset[str]:
        return frozenset((self.obj.name,))

    def __repr__(self) -> str:
        return f"In({self.obj}, {self.region!r})"


@fluent_class
class Overlaps(Fluent):
    """``obj`` overlaps ``span`` (``value=True``) or keeps out of it (``value=False``)."""

    obj: Any
    span: Any
    value: bool = True
    rivals: ClassVar[tuple[type, ...]] = ()  # set below: Overlaps, ClearX

    def __post_init__(self) -> None:
        _check(self.obj, self.span, "Overlaps")
        if not isinstance(self.value, bool):
            raise InvalidProblem(f"Overlaps: value must be True or False, got {self.value!r}")

    @property
    def subject(self) -> str:
        return self.obj.name

    def holds(self, state: Any) -> bool:
        sp = self.obj.space
        over = sp.overlaps(self.span, sp.observed(state, self.obj.name), _clear(sp) + EPS)
        return over if self.value else not over  # never both

    def _entails(self, other: Fluent) -> bool:
        if not isinstance(other, Overlaps) or other.obj != self.obj or other.value != self.value:
            return False
        if self.value:
            return self.obj.space.within(self.span, other.span)
        return self.obj.space.within(other.span, self.span)

    def _contradicts(self, other: Fluent) -> bool:
        if not self.value:
            return False
        if isinstance(other, Overlaps) and other.obj == self.obj and not other.value:
            return self.obj.space.within(self.span, other.span)
        if isinstance(other, ClearX) and self.obj.name not in other.excluded:
            return self.obj.space.within(self.span, other.span)
        return False

    def objects(self) -> frozenset[str]:
        return frozenset((self.obj.name,))

    def __repr__(self) -> str:
        return f"{'' if self.value else '¬'}Overlaps({self.obj}, {self.span!r})"


@fluent_class
class ClearX(Fluent):
    """No object outside ``excluded`` overlaps ``span`` (by more than the contact tolerance)."""

    span: Any
    excluded: frozenset[str] = frozenset()

    def __post_init__(self) -> None:
        if getattr(self.span, "space", None) is None:
            raise InvalidProblem(f"ClearX: expected a region or swept volume (e.g. problem.region('sink')), "
                                 f"got {self.span!r}")
        if not isinstance(self.excluded, frozenset):
            if isinstance(self.excluded, (str, bytes)) or not isinstance(self.excluded, Iterable):
                raise InvalidProblem(f"ClearX: excluded must be a set of object names, got {self.excluded!r}")
            object.__setattr__(self, "excluded", frozenset(self.excluded))
        if not all(isinstance(n, str) for n in self.excluded):
            raise InvalidProblem(f"ClearX: excluded must hold object names (str), got {sorted(map(repr, self.excluded))}")

    def offenders(self, state: Any) -> list[str]:
        """Return the objects (not excluded) that overlap the span now."""
        ex = self.excluded
        sp = self.span.space
        return sorted(n for n in sp.offenders(state, self.span, _clear(sp) + EPS) if n not in ex)

    def holds(self, state: Any) -> bool:
        return not self.offenders(state)

    def violations(self, state: Any) -> int:
        # One ClearX can hide several offenders, each needing its own move.
        return len(self.offenders(state))

    def _entails(self, other: Fluent) -> bool:
        if isinstance(other, ClearX):
            return self.excluded <= other.excluded and self.span.space.within(other.span, self.span)
        if isinstance(other, Overlaps) and not other.value:
            return other.obj.name not in self.excluded and self.span.space.within(other.span, self.span)
        return False

    def objects(self) -> frozenset[str]:
        return self.excluded

    def __repr__(self) -> str:
        return f"ClearX({self.span!r}, {{{', '.join(sorted(self.excluded))}}})"


#: The placement fluents: where objects are. Moving things may disturb them; Clean and Cooked never.
PLACEMENTS: tuple[type[Fluent], ...] = (ObjLoc, In, Overlaps, ClearX)

# What each placement fluent's _contradicts can be True for (Fluent.rivals): placements only,
# never Clean or Cooked, so the planner skips those pairs.
ObjLoc.rivals = PLACEMENTS
In.rivals = (In, Overlaps, ClearX)
Overlaps.rivals = (Overlaps, ClearX)


def regress_clearx_through_pickplace(b: Any, f: Fluent) -> Fluent | None | Reject:
    """ClearX(r, X) with o not in X, through a pick-and-place of o (bindings ``obj``, ``loc``).

    If o at its new pose overlaps r the step makes the fluent false (REJECT);
    otherwise o's old place no longer matters, so before the step it is
    ClearX(r, X ∪ {o}).
    """
    assert isinstance(f, ClearX)
    o = b.obj
    if o.name in f.excluded:
        return f
    if o.space.overlaps(f.span, o.space.footprint(o, b.loc), EPS):
        return REJECT
    return ClearX(f.span, f.excluded | {o.name})


def regress_placement_through_pickplace(b: Any, f: Fluent) -> Fluent | None | Reject:
    """A placement fluent (``In``, ``Overlaps``, ``ObjLoc``) through a pick-and-place of o.

    About another object: unchanged. About o itself: the step puts o exactly
    at its new pose, so the fluent holds after it if ``ObjLoc(o, pose)``
    entails it (achieved) and cannot be counted on otherwise (REJECT): o's old
    place no longer matters. Without this rule a fluent in the gray zone of
    the contact tolerance (neither entailed nor contradicted by o's new place)
    was kept as if the step left it alone.
    """
    if getattr(f, "obj", None) != b.obj:
        return f
    return None if ObjLoc(b.obj, b.loc).entails(f) else REJECT


#: The regression rules of a pick-and-place for every placement fluent (``regressors=`` of an Operator).
PICKPLACE_REGRESSORS = {ClearX: regress_clearx_through_pickplace, In: regress_placement_through_pickplace,
                        Overlaps: regress_placement_through_pickplace, ObjLoc: regress_placement_through_pickplace}


def pickplace_touches(b: Any) -> tuple[str]:
    """What the pick-and-place rules may change (``touches=`` of the Operator): fluents about o.

    The rules above return another object's ``In``, ``Overlaps`` and
    ``ObjLoc`` unchanged; ``ClearX`` has no subject and is always asked.
    """
    return (b.obj.name,)
