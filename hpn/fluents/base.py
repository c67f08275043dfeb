"""Fluents and goals: the symbolic values HPN plans over.

A fluent is a predicate on continuous arguments whose truth is computed by a
subroutine on a world state (``holds``), never looked up in a symbolic state
description. Two inference hooks let the planner reason about goals without a
state: ``entails`` and ``contradicts``. Subclasses implement the one-sided
``_entails`` / ``_contradicts``; :meth:`Fluent.contradicts` asks both sides so
that contradiction is symmetric by construction.
"""

from __future__ import annotations

import bisect
import functools
import math
import time
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field, fields
from typing import Any, ClassVar, TypeVar, dataclass_transform

from hpn.errors import HPNError, InconsistentGoal, InvalidDomain, InvalidProblem
from hpn.numbers import snap


class Fluent:
    """Base class of every fluent. Subclasses are frozen, slotted dataclasses.

    Class attributes
    ----------------
    reachievable:
        False for fluents the planner must never re-achieve when they already
        hold (an object's exact location, Clean, Cooked): re-achieving them is
        how an abstract search "cheats". True fluents of other kinds can be
        re-achieved at an extra cost (``PlannerConfig.reachieve_penalty``, else
        ``Domain.reachieve_penalty``, else 1).
    rivals:
        The fluent types this class's ``_contradicts`` can return True for
        (None, the default: any type). The contract: ``f._contradicts(g)`` is
        True only if ``isinstance(g, type(f).rivals)``. Declaring it lets the
        planner skip pairs of types that never contradict (an object's place
        and whether it is cooked) instead of asking each pair.
    """

    __slots__ = ()
    reachievable: ClassVar[bool] = True
    rivals: ClassVar[tuple[type, ...] | None] = None

    def holds(self, state: Any) -> bool:
        """Return True if the fluent is true in ``state``."""
        raise NotImplementedError(f"{type(self).__name__}.holds")

    def violations(self, state: Any) -> int:
        """Return how many primitive actions at least it takes to make this true (0 if it holds).

        The planner's heuristic sums this over a goal; the default counts a
        false fluent once. ``ClearX`` counts one per offending object.
        """
        return 0 if self.holds(state) else 1

    def _entails(self, other: Fluent) -> bool:
        return False

    def _contradicts(self, other: Fluent) -> bool:
        return False

    def entails(self, other: Fluent) -> bool:
        """Return True if every state where ``self`` holds also satisfies ``other``.

        A raising ``_entails`` is an :class:`~hpn.errors.InvalidDomain` naming the fluents.
        """
        try:  # free unless it raises (the planner calls this for every pair it tests)
            return self == other or self._entails(other)
        except HPNError:
            raise
        except Exception as e:
            raise inference_raised(e) or fluent_raised(self, "_entails", other, e) from e

    def contradicts(self, other: Fluent) -> bool:
        """Return True if no state satisfies both ``self`` and ``other`` (symmetric).

        A raising ``_contradicts`` is an :class:`~hpn.errors.InvalidDomain` naming the fluents.
        """
        try:
            return self._contradicts(other) or other._contradicts(self)
        except HPNError:
            raise
        except Exception as e:
            raise inference_raised(e) or fluent_raised(self, "_contradicts", other, e) from e

    @property
    def subject(self) -> Any:
        """What this fluent is about, for indexing entailment (None: it may entail anything).

        The contract: ``f._entails(g)`` is True only if ``f.subject is None``
        or ``f.subject == g.subject``. The default, None, is always safe; a
        fluent about one object (its place, whether it is clean) returns that
        object's name, which lets the planner skip pairs that cannot entail.
        """
        return None

    def objects(self) -> frozenset[str]:
        """Return the names of the world objects this fluent mentions (for validation)."""
        return frozenset()

    def sort_key(self) -> tuple[str, str]:
        """Return a deterministic sort key (set order must never decide a plan)."""
        return _sort_key(self)


def fluent_raised(f: Fluent, part: str, other: Any, e: BaseException) -> InvalidDomain:
    """The error for a fluent's inference hook (``_entails``, ``_contradicts``) that raised."""
    return InvalidDomain(f"fluent {type(f).__name__}: {part} raised {type(e).__name__} "
                         f"on {f!r} and {other!r}: {e}")


#: The inference hooks a domain's fluents override.
_HOOKS = ("_entails", "_contradicts")


def inference_raised(e: BaseException) -> InvalidDomain | None:
    """If ``e`` came out of a fluent's ``_entails`` or ``_contradicts``: the InvalidDomain naming it, else None.

    Read from the traceback (the outermost hook's frame: the call the planner
    made), so the planner's and regression's direct calls of the hooks need no
    handler of their own on the hot path: :func:`~hpn.planner.plan` translates
    at its boundary, and only when something raised.
    """
    tb = e.__traceback__
    while tb is not None:
        code = tb.tb_frame.f_code
        if code.co_name in _HOOKS and code.co_argcount >= 2:
            local = tb.tb_frame.f_locals
            me = local.get(code.co_varnames[0])
            if isinstance(me, Fluent):
                return fluent_raised(me, code.co_name, local.get(code.co_varnames[1]), e)
        tb = tb.tb_next
    return None


@functools.lru_cache(maxsize=4096)
def may_contradict(a: type, b: type) -> bool:
    """Whether a fluent of type ``a`` and one of type ``b`` can contradict (by :attr:`Fluent.rivals`)."""
    return _may_contradict_one_way(a, b) or _may_contradict_one_way(b, a)


def _may_contradict_one_way(a: type, b: type) -> bool:
    if a._contradicts is Fluent._contradicts:  # type: ignore[attr-defined]
        return False
    rivals = a.rivals  # type: ignore[attr-defined]
    return rivals is None or issubclass(b, rivals)


@functools.lru_cache(maxsize=1 << 16)
def _sort_key(f: Fluent) -> tuple[str, str]:
    # Cached: goals are sorted on construction, and repr formats floats.
    return (type(f).__name__, repr(f))


F = TypeVar("F", bound=Fluent)


def check_fluent_class(cls: type) -> None:
    """Raise :class:`InvalidDomain` unless ``cls`` is a usable fluent class."""
    if not (isinstance(cls, type) and issubclass(cls, Fluent)):
        raise InvalidDomain(f"{cls!r} is not a Fluent subclass")
    params = getattr(cls, "__dataclass_params__", None)
    if params is None or not params.frozen:
        raise InvalidDomain(f"fluent class {cls.__name__} must be a frozen dataclass")
    if cls.holds is Fluent.holds:
        raise InvalidDomain(f"fluent class {cls.__name__} does not implement holds(state)")


def _hashable(v: Any) -> bool:
    try:
        hash(v)
    except TypeError:
        return False
    return True


def fluent_fields(f: Fluent) -> dict[str, Any]:
    """Return a fluent's dataclass fields as a dict (used to bind operator targets)."""
    return {fd.name: getattr(f, fd.name) for fd in fields(f) if fd.init}  # type: ignore[arg-type]


@dataclass_transform(frozen_default=True, field_specifiers=(field,))
def fluent_class(cls: type[F]) -> type[F]:
    """Class decorator: a frozen, slotted dataclass fluent, its floats snapped, its hash computed once.

    Like ``@dataclass(frozen=True, slots=True)``, plus two things. Every
    finite ``float`` field is rounded to the canonical grid
    (:func:`hpn.numbers.snap`, after the class's own ``__post_init__``), so
    fluents computed two ways (``0.1 + 0.2`` and ``0.3``) are one fluent and
    the planner recognises a goal it has reached before. The hash is computed
    once: the planner hashes every fluent of every goal it builds. A plain
    frozen dataclass is a valid fluent too, but its floats are not snapped.

    >>> @fluent_class
    ... class Level(Fluent):
    ...     value: float
    ...     def holds(self, state): return state >= self.value
    >>> len(Goal.of(Level(0.1 + 0.2), Level(0.3)))
    1
    """
    notes = dict(cls.__dict__.get("__annotations__", {}))
    notes["_hash"] = "int"
    cls.__annotations__ = notes
    cls._hash = field(init=False, repr=False, compare=False, default=0)  # type: ignore[attr-defined]
    user_post = cls.__dict__.get("__post_init__")
    names: list[str] = []

    def __post_init__(self: Any) -> None:
        if user_post is not None:
            user_post(self)
        for n in names:  # continuous arguments on the canonical grid: 0.1 + 0.2 and 0.3 are one fluent
            v = getattr(self, n)
            if type(v) is float and math.isfinite(v):
                object.__setattr__(self, n, snap(v))
        try:
            h = hash((type(self).__name__, *(getattr(self, n) for n in names)))
        except TypeError:
            bad = next(n for n in names if not _hashable(getattr(self, n)))
            raise InvalidDomain(f"{type(self).__name__}: field {bad!r} holds an unhashable "
                                f"{type(getattr(self, bad)).__name__} ({getattr(self, bad)!r}); fluents are "
                                "hashed, so use a tuple or a frozenset") from None
        object.__setattr__(self, "_hash", h)

    def __hash__(self: Any) -> int:
        return int(self._hash)

    cls.__post_init__ = __post_init__  # type: ignore[attr-defined]
    cls.__hash__ = __hash__  # type: ignore[method-assign]
    made = dataclass(frozen=True, slots=True)(cls)
    names.extend(fd.name for fd in fields(made) if fd.compare)  # type: ignore[arg-type]
    return made


@dataclass(frozen=True, slots=True)
class Goal:
    """A conjunction of ground fluents; a search node of the regression planner.

    Goals compare and hash by content, so the same goal reached twice is
    detected; fluents made with :func:`fluent_class` (the kitchen's are) snap
    their continuous arguments at construction, so float noise does not make
    two goals differ.

    >>> from hpn.fluents.kitchen import Clean
    >>> from hpn.world.kitchen_1d.state import Obj
    >>> Goal.of(Clean(Obj("a", 0.5))) == Goal.of(Clean(Obj("a", 0.5)))
    True
    """

    fluents: frozenset[Fluent]
    _order: tuple[Fluent, ...] | None = field(init=False, repr=False, compare=False, hash=False, default=None)
    _index: GoalIndex | None = field(init=False, repr=False, compare=False, hash=False, default=None)
    #: Known facts about this goal object: "consistent" (no two fluents contradict, as found by
    #: the planner's checks) and "simple" (no fluent entails another). Both are state-independent.
    _known: set[str] | None = field(init=False, repr=False, compare=False, hash=False, default=None)
    #: For a goal made by :meth:`derived`: (the goal it came from, fluents removed, fluents added),
    #: from which its order and index are derived on first use instead of built from scratch.
    _delta: tuple[Goal, frozenset[Fluent], tuple[Fluent, ...]] | None = field(
        init=False, repr=False, compare=False, hash=False, default=None)

    def know(self, fact: str) -> None:
        """Record a state-independent fact (``"consistent"``, ``"simple"``) established about this goal."""
        if self._known is None:
            object.__setattr__(self, "_known", {fact})
        else:
            self._known.add(fact)

    def _is(self, fact: str) -> bool:
        return self._known is not None and fact in self._known

    @property
    def index(self) -> GoalIndex:
        """The goal's fluents by type and by subject (built once, on first use)."""
        idx = self._index
        if idx is None:
            delta = self._delta
            if delta is not None and delta[0]._index is not None and len(self.fluents) >= _DERIVE_FROM:
                idx = delta[0]._index.derived(self._sorted, delta[1], delta[2])
            else:
                idx = GoalIndex(self._sorted)
            object.__setattr__(self, "_index", idx)
            object.__setattr__(self, "_delta", None)
        return idx

    def __post_init__(self) -> None:
        if not isinstance(self.fluents, frozenset):
            try:
                object.__setattr__(self, "fluents", frozenset(self.fluents))
            except TypeError as e:
                raise InvalidDomain(f"a goal's fluents must be hashable (frozen, with hashable fields: "
                                    f"tuples, not lists): {e}") from None
        for f in self.fluents:
            if not isinstance(f, Fluent):
                raise InvalidDomain(f"goal member {f!r} is not a Fluent")

    @property
    def _sorted(self) -> tuple[Fluent, ...]:
        # Sorted on first use: the planner builds many goals it never iterates.
        order = self._order
        if order is None:
            delta = self._delta
            if delta is not None and delta[0]._order is not None and len(self.fluents) >= _DERIVE_FROM:
                order = _patched(delta[0]._order, delta[1], delta[2])
            else:
                order = tuple(sorted(self.fluents, key=Fluent.sort_key))
            object.__setattr__(self, "_order", order)
        return order

    def derived(self, kept: frozenset[Fluent], new: Iterable[Fluent]) -> Goal:
        """The goal ``kept ∪ new``, where ``kept`` is a subset of this goal and ``new`` are fluents.

        The planner's constructor for pre-images (its members are fluents
        already): no member check, and if this goal is sorted the result's
        canonical order is this goal's order filtered, with the new fluents
        inserted (no full sort).
        """
        added = tuple(dict.fromkeys(f for f in new if f not in kept))
        for f in added:
            if not isinstance(f, Fluent):
                raise InvalidDomain(f"goal member {f!r} is not a Fluent")
        g = object.__new__(Goal)
        object.__setattr__(g, "fluents", kept.union(added) if added else kept)
        object.__setattr__(g, "_order", None)
        object.__setattr__(g, "_index", None)
        object.__setattr__(g, "_known", None)
        object.__setattr__(g, "_delta", (self, self.fluents.difference(kept), added))
        return g

    @classmethod
    def of(cls, *fluents: Fluent) -> Goal:
        """Build a goal from fluents."""
        return cls(fluents)  # type: ignore[arg-type]  # __post_init__ makes the frozenset

    def __iter__(self) -> Iterator[Fluent]:
        """Iterate fluents in their canonical (sorted) order."""
        return iter(self._sorted)

    def __len__(self) -> int:
        return len(self.fluents)

    def __contains__(self, f: object) -> bool:
        return f in self.fluents

    def holds(self, state: Any) -> bool:
        """Return True if every fluent holds in ``state``."""
        return all(f.holds(state) for f in self._sorted)

    def false_in(self, state: Any) -> tuple[Fluent, ...]:
        """Return the fluents that are false in ``state``, in canonical order."""
        return tuple(f for f in self._sorted if not f.holds(state))

    def contradiction(self, deadline: float = math.inf) -> tuple[Fluent, Fluent] | None:
        """Return a pair of contradicting fluents, or None if there is none.

        Quadratic in the goal's size; raises :class:`TimeoutError` once
        ``time.perf_counter()`` passes ``deadline``.
        """
        if self._is("consistent"):
            return None
        fl = self._sorted
        groups = self.index.by_type
        pos = {f: i for i, f in enumerate(fl)}
        for i, a in enumerate(fl):
            if deadline < math.inf and time.perf_counter() > deadline:
                raise TimeoutError("checking the goal for contradictions")
            ta = type(a)
            for tb, bs in groups.items():  # groups, and fluents within them, in canonical order
                if not may_contradict(ta, tb):
                    continue
                for b in bs:
                    if pos[b] > i and a.contradicts(b):
                        return (a, b)
        self.know("consistent")
        return None

    def check_consistent(self) -> None:
        """Raise :class:`InconsistentGoal` naming a contradicting pair, if any."""
        pair = self.contradiction()
        if pair is not None:
            raise InconsistentGoal(f"goal is contradictory: {pair[0]} contradicts {pair[1]}", pair)

    def simplified(self, deadline: float = math.inf) -> Goal:
        """Return the goal without fluents entailed by another of its fluents."""
        if self._is("simple"):
            return self
        g = Goal(frozenset(simplify(self._sorted, deadline)))
        g.know("simple")
        return g

    def __repr__(self) -> str:
        return "{" + ", ".join(map(repr, self._sorted)) + "}"


#: From this many fluents on, a goal's order and index are derived from its parent's (below, a
#: fresh sort and index cost less than the bookkeeping).
_DERIVE_FROM = 32


def _patched(order: tuple[Fluent, ...] | list[Fluent], removed: frozenset[Fluent] | set[Fluent],
             added: Iterable[Fluent]) -> tuple[Fluent, ...]:
    """``order`` (canonical) without ``removed`` and with ``added``, still canonical.

    Bisection on the sort key finds each change, so a goal that differs from
    its parent by a few fluents costs a few key lookups, not a full sort.
    """
    out = list(order)
    key = Fluent.sort_key
    for f in removed:
        i = bisect.bisect_left(out, key(f), key=key)
        while out[i] is not f and out[i] != f:  # equal keys of different fluents: rare
            i += 1
        del out[i]
    for f in sorted(added, key=key):
        bisect.insort_right(out, f, key=key)
    return tuple(out)


def _entails_something(cls: type) -> bool:
    return cls._entails is not Fluent._entails  # type: ignore[attr-defined]


class GoalIndex:
    """A goal's fluents grouped for regression: by exact type, and by subject for entailment.

    ``entailers(a)`` are the fluents that may entail ``a``; ``entailable(a)``
    those ``a`` may entail (by the :attr:`Fluent.subject` contract). Both keep
    the canonical order.
    """

    __slots__ = ("by_type", "_by_subject", "_entailing_any", "_entailing", "_all", "_no_subject")

    def __init__(self, fluents: tuple[Fluent, ...]) -> None:
        self._all = fluents
        self.by_type: dict[type, list[Fluent]] = {}
        self._by_subject: dict[Any, list[Fluent]] = {}
        self._entailing_any: list[Fluent] = []
        self._entailing: dict[Any, list[Fluent]] = {}
        self._no_subject: dict[type, list[Fluent]] = {}
        for f in fluents:
            self.by_type.setdefault(type(f), []).append(f)
            subj = f.subject
            self._by_subject.setdefault(subj, []).append(f)
            if subj is None:
                self._no_subject.setdefault(type(f), []).append(f)
            if _entails_something(type(f)):
                if subj is None:
                    self._entailing_any.append(f)
                else:
                    self._entailing.setdefault(subj, []).append(f)

    def derived(self, fluents: tuple[Fluent, ...], removed: frozenset[Fluent],
                added: tuple[Fluent, ...]) -> GoalIndex:
        """The index of ``fluents`` (canonical), which are this index's less ``removed`` plus ``added``.

        Only the groups a changed fluent belongs to are rebuilt; the others
        are shared with this index (groups are never changed in place).
        """
        idx = GoalIndex.__new__(GoalIndex)
        idx._all = fluents
        idx.by_type, idx._by_subject = dict(self.by_type), dict(self._by_subject)
        idx._entailing, idx._no_subject = dict(self._entailing), dict(self._no_subject)
        idx._entailing_any = self._entailing_any
        # (dict, key) -> (fluents leaving that group, fluents joining it)
        changes: dict[tuple[int, Any], tuple[dict[Any, list[Fluent]], Any, set[Fluent], list[Fluent]]] = {}

        def note(d: dict[Any, list[Fluent]], k: Any, f: Fluent, joins: bool) -> None:
            c = changes.get((id(d), k))
            if c is None:
                c = changes[(id(d), k)] = (d, k, set(), [])
            if joins:
                c[3].append(f)
            else:
                c[2].add(f)

        any_changed = False
        for joins, fs in ((False, removed), (True, added)):
            for f in fs:
                t, subj = type(f), f.subject
                note(idx.by_type, t, f, joins)
                note(idx._by_subject, subj, f, joins)
                if subj is None:
                    note(idx._no_subject, t, f, joins)
                if _entails_something(t):
                    if subj is None:
                        any_changed = True
                    else:
                        note(idx._entailing, subj, f, joins)
        new_type = False
        for d, k, gone, joining in changes.values():
            if d is idx.by_type and k not in d:
                new_type = True
            group = _patched(d.get(k, ()), gone, joining)
            if group:
                d[k] = list(group)
            else:
                d.pop(k, None)
        if new_type:  # groups by type are listed in canonical order (of their first fluent)
            idx.by_type = {t: idx.by_type[t] for t in sorted(idx.by_type, key=lambda t: Fluent.sort_key(idx.by_type[t][0]))}
        if any_changed:
            idx._entailing_any = [f for f in fluents if f.subject is None and _entails_something(type(f))]
        return idx

    def about(self, cls: type, subjects: frozenset[Any] | None) -> list[Fluent]:
        """The fluents of type ``cls`` whose subject is None or in ``subjects`` (None: all of them)."""
        if subjects is None:
            return self.by_type.get(cls, [])
        free = self._no_subject.get(cls, [])
        found = [f for s in sorted(subjects, key=repr) for f in self._by_subject.get(s, ()) if type(f) is cls]
        if not found:
            return free
        if free or len(subjects) > 1:
            found = sorted(found + free, key=Fluent.sort_key)
        return found

    def subjects(self, subjects: frozenset[Any]) -> list[Fluent]:
        """The fluents whose subject is None or in ``subjects`` (in no particular order)."""
        found = [f for s in subjects for f in self._by_subject.get(s, ())]
        found += self._by_subject.get(None, [])
        return found

    def entailers(self, a: Fluent) -> list[Fluent]:
        subj = a.subject
        if subj is None:
            return self._entailing_any
        return self._entailing_any + self._entailing.get(subj, [])

    def entailable(self, a: Fluent) -> tuple[Fluent, ...] | list[Fluent]:
        if not _entails_something(type(a)):
            return ()
        subj = a.subject
        return self._all if subj is None else self._by_subject.get(subj, [])


def simplify(fluents: Iterable[Fluent], deadline: float = math.inf) -> list[Fluent]:
    """Drop every fluent entailed by another one of the collection (keeps canonical order).

    Raises :class:`TimeoutError` once ``time.perf_counter()`` passes ``deadline``.
    """
    fl = sorted(set(fluents), key=Fluent.sort_key)
    out = []
    for f in fl:
        if deadline < math.inf and time.perf_counter() > deadline:
            raise TimeoutError("simplifying the goal")
        if not any(g is not f and g._entails(f) for g in fl):
            out.append(f)
    return out


def as_goal(goal: Any) -> Goal:
    """Return ``goal`` as a :class:`Goal`: a Goal, a single fluent, or an iterable of fluents.

    Anything else (``None``, a string, a mapping, members that are not
    fluents) raises :class:`~hpn.errors.InvalidProblem` naming what it got.
    """
    if isinstance(goal, Goal):
        if not goal.fluents:
            raise InvalidProblem("the goal is empty: give at least one fluent")
        return goal
    if isinstance(goal, Fluent):
        return Goal.of(goal)
    if goal is None or isinstance(goal, (str, bytes, dict)) or not isinstance(goal, Iterable):
        raise InvalidProblem(f"a goal must be a Goal, a Fluent or an iterable of Fluents, got {goal!r}")
    members = list(goal)
    for f in members:
        if not isinstance(f, Fluent):
            raise InvalidProblem(f"goal member {f!r} is not a Fluent")
    if not members:
        raise InvalidProblem("the goal is empty: give at least one fluent")
    return Goal(frozenset(members))


def truth(f: Fluent, state: Any) -> bool:
    """``f.holds(state)``, refused unless it is a bool (or an int, as 0 and 1): a string ``"no"`` would read as true.

    Raises :class:`~hpn.errors.InvalidDomain` naming the fluent's class. Callers cache the
    value per state, so the check runs once per fluent and observation.
    """
    return as_truth(f, f.holds(state))


def as_truth(f: Fluent, made: Any) -> bool:
    """What ``f.holds`` returned, as a bool (see :func:`truth`)."""
    if made.__class__ is bool:
        return made  # type: ignore[no-any-return]
    if not isinstance(made, int):
        raise InvalidDomain(f"{type(f).__name__}.holds returned {made!r}; expected a bool")
    return bool(made)


def check_evaluable(goal: Goal, state: Any, known: dict[Fluent, bool] | None = None) -> dict[Fluent, bool]:
    """Raise :class:`~hpn.errors.InvalidProblem` if a goal fluent cannot be evaluated on ``state``.

    A fluent naming an object the state does not have fails here, once, with
    its name, instead of deep inside the heuristic. Returns each fluent's
    value: ``known`` (values already computed on ``state``), if given, is
    filled in and returned, and its fluents are not evaluated again.
    """
    values: dict[Fluent, bool] = {} if known is None else known
    for f in goal if known is None else sorted(goal.fluents.difference(values), key=Fluent.sort_key):
        try:
            v = f.holds(state)
        except Exception as e:  # noqa: BLE001 - any failure of a user's holds() is reported with the fluent
            raise InvalidProblem(f"goal fluent {f} cannot be evaluated on the state: {type(e).__name__}: {e}") from e
        if not isinstance(v, (bool, int)):
            raise InvalidDomain(f"{type(f).__name__}.holds returned {v!r}; expected a bool")
        values[f] = bool(v)
    return values
