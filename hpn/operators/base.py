"""Operator schemas: target, choose variables, leveled preconditions, regression rules.

An :class:`Operator` achieves one kind of fluent (its *target*). Binding a goal
fluent to the target gives the first variables; *choose* variables are then
bound, in order, by generators that look at the current state and the goal
being regressed. Each precondition carries an abstraction level: an instance
at level ``k`` considers only preconditions of level ``<= k`` (precondition
postponement). Operator-specific regression functions say how a goal fluent
that the operator neither achieves nor contradicts passes through it.
"""

from __future__ import annotations

import inspect
import math
import time
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

from hpn.errors import HPNError, InvalidDomain
from hpn.fluents.base import Fluent, Goal, _hashable, check_fluent_class, fluent_fields


class Reject:
    """Sentinel a regression function returns when the goal fluent cannot survive the operator."""

    _instance: Reject | None = None

    def __new__(cls) -> Reject:
        if cls._instance is None:
            cls._instance = super().__new__(cls)
        return cls._instance

    def __repr__(self) -> str:
        return "REJECT"


#: Returned by a regression function: the operator makes the fluent false.
REJECT = Reject()


@dataclass(frozen=True, slots=True)
class Bindings:
    """An immutable, hashable variable assignment; read values as attributes.

    >>> b = Bindings.of(o="a", l=1.5)
    >>> b.l, b["o"]
    (1.5, 'a')
    """

    items: tuple[tuple[str, Any], ...]

    @classmethod
    def of(cls, **values: Any) -> Bindings:
        return cls(tuple(sorted(values.items())))

    def with_(self, **values: Any) -> Bindings:
        """Return a copy with more (or replaced) variables."""
        d = dict(self.items)
        d.update(values)
        return Bindings(tuple(sorted(d.items())))

    def __getitem__(self, name: str) -> Any:
        for k, v in self.items:
            if k == name:
                return v
        raise KeyError(name)

    def __getattr__(self, name: str) -> Any:
        try:
            return self[name]
        except KeyError:
            raise AttributeError(f"no variable {name!r} bound (have {[k for k, _ in self.items]})") from None

    def __repr__(self) -> str:
        return ", ".join(f"{k}={v!r}" for k, v in self.items)


#: A generator: (bindings so far, current state, goal being regressed) -> candidate values.
GeneratorFn = Callable[[Bindings, Any, Goal], Iterable[Any]]
#: A regression function: (bindings, goal fluent) -> the fluent before, None (achieved) or REJECT.
RegressFn = Callable[[Bindings, Fluent], "Fluent | None | Reject"]


def _arity_ok(fn: Callable[..., Any], n: int) -> bool:
    try:
        inspect.signature(fn).bind(*([None] * n))
    except TypeError:
        return False
    except ValueError:  # builtins without signatures: trust them
        return True
    return True


@dataclass(frozen=True, slots=True)
class Choose:
    """A choose variable bound from a generator's first ``limit`` candidates.

    ``level``: the lowest abstraction level at which the variable is bound.
    Below it the instance leaves the variable out, so a value that only
    postponed preconditions (or the primitive) read is not chosen at an
    abstract level where every candidate would give the same step: an
    abstract move "get o to loc" needs no start, and offering six starts
    would make six identical instances (each of them refined, and excluded
    after a failure, in turn).
    """

    name: str
    generator: GeneratorFn
    limit: int = 6
    level: int = 0

    def __post_init__(self) -> None:
        # The name becomes a keyword of the bindings (``b.<name>``): anything else fails deep in the search.
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise InvalidDomain(f"Choose: the variable's name must be a string that is an identifier "
                                f"(it is read as b.<name>), got {self.name!r}")


@dataclass(frozen=True, slots=True)
class Pre:
    """A precondition (one fluent or several) labelled with its abstraction level."""

    level: int
    make: Callable[[Bindings], Fluent | Iterable[Fluent]]
    name: str = ""


@dataclass(frozen=True, eq=False)
class Operator:
    """An operator schema (malformed parts raise :class:`~hpn.errors.InvalidDomain` naming the part).

    Parameters
    ----------
    name:
        Unique name within a domain.
    target:
        The fluent class this operator achieves; its fields become variables.
    choose:
        Choose variables, bound in order by generators.
    pre:
        Preconditions with abstraction levels (0 is the most abstract).
    side_effects:
        Fluents (besides the target) made true, from the bindings.
    cost:
        Cost of one application (non-negative).
    primitive:
        Builds the world command from the bindings; ``None`` for a
        definitional operator (executing it at its concrete level does nothing).
    regressors:
        Operator-specific regression functions, by goal fluent class.
    applies:
        Optional filter on target fluents (e.g. only ``Overlaps(..., value=False)``).
    disturbs:
        The unknown side effects of an *abstract* instance: ``disturbs(b, f)``
        is True when achieving the instance's postponed preconditions may make
        goal fluent ``f`` false (washing an object means carrying it to the
        sink, which moves it and whatever is in its way). Regression rejects an
        abstract instance if the goal needs such a fluent to survive it, so the
        plan achieves that fluent afterwards. Concrete instances are exact.
        Instead of a function, a tuple of fluent classes says "every fluent of
        these kinds" (``disturbs=(ObjLoc, In)``); the planner then finds them
        through the goal's index instead of asking each fluent.
    touches:
        Optional: ``touches(b)`` names the subjects (:attr:`Fluent.subject`)
        whose fluents this operator's regression rules may change. A fluent
        with a subject outside them passes through the step unchanged, and
        its rule is not called; fluents whose subject is None are always
        asked. A pick-and-place touches the object it moves
        (``touches=lambda b: (b.obj.name,)``): its rule for another object's
        place returns that place unchanged, and saying so spares the planner
        one call per such fluent per successor. ``b`` holds the target's
        variables (and, while regressing, the choose variables too); a
        function that needs a choose variable is asked only when it is
        bound. None (the default) asks the rules about every fluent.
    """

    name: str
    target: type[Fluent]
    choose: tuple[Choose, ...] = ()
    pre: tuple[Pre, ...] = ()
    side_effects: Callable[[Bindings], Iterable[Fluent]] | None = None
    cost: float = 1.0
    primitive: Callable[[Bindings], Any] | None = None
    regressors: Mapping[type[Fluent], RegressFn] = field(default_factory=dict)
    applies: Callable[[Fluent], bool] | None = None
    disturbs: Callable[[Bindings, Fluent], bool] | tuple[type[Fluent], ...] | None = None
    touches: Callable[[Bindings], Iterable[Any]] | None = None

    def __post_init__(self) -> None:
        who = f"operator {self.name!r}"
        if not isinstance(self.name, str) or not self.name:
            raise InvalidDomain(f"operator name must be a non-empty string, got {self.name!r}")
        try:
            check_fluent_class(self.target)
        except InvalidDomain as e:
            raise InvalidDomain(f"{who}: target: {e}") from None
        for part in ("choose", "pre"):
            value = getattr(self, part)
            if isinstance(value, (Choose, Pre)):
                value = (value,)
            if value is None or isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Iterable):
                raise InvalidDomain(f"{who}: {part} must be a sequence of {'Choose' if part == 'choose' else 'Pre'}"
                                    f"(...) entries, got {value!r}")
            object.__setattr__(self, part, tuple(value))
        if not isinstance(self.regressors, Mapping):
            raise InvalidDomain(f"{who}: regressors must be a mapping from fluent class to fn(bindings, fluent), "
                                f"got {self.regressors!r}")
        seen: set[str] = set()
        for c in self.choose:
            if not isinstance(c, Choose):
                raise InvalidDomain(f"{who}: choose entries must be Choose(...), got {c!r}")
            if c.name in seen:
                raise InvalidDomain(f"{who}: choose variable {c.name!r} appears twice")
            seen.add(c.name)
            if not callable(c.generator) or not _arity_ok(c.generator, 3):
                raise InvalidDomain(
                    f"{who}: generator of choose variable {c.name!r} must be callable as "
                    f"generator(bindings, state, goal)"
                )
            if not isinstance(c.limit, int) or c.limit < 1:
                raise InvalidDomain(f"{who}: choose {c.name!r}: limit must be a positive int")
            if not isinstance(c.level, int) or isinstance(c.level, bool) or c.level < 0:
                raise InvalidDomain(f"{who}: choose {c.name!r}: level must be an int >= 0, got {c.level!r}")
        for i, p in enumerate(self.pre):
            label = p.name or f"#{i}" if isinstance(p, Pre) else f"#{i}"
            if not isinstance(p, Pre):
                raise InvalidDomain(f"{who}: precondition {label} must be Pre(level, make), got {p!r}")
            if not isinstance(p.level, int) or isinstance(p.level, bool) or p.level < 0:
                raise InvalidDomain(f"{who}: precondition {label}: level must be an int >= 0, got {p.level!r}")
            if not callable(p.make) or not _arity_ok(p.make, 1):
                raise InvalidDomain(f"{who}: precondition {label}: make must be callable as make(bindings)")
        if self.side_effects is not None and (not callable(self.side_effects) or not _arity_ok(self.side_effects, 1)):
            raise InvalidDomain(f"{who}: side_effects must be callable as side_effects(bindings)")
        if not isinstance(self.cost, (int, float)) or not math.isfinite(self.cost) or self.cost < 0:
            raise InvalidDomain(f"{who}: cost must be a finite number >= 0, got {self.cost!r}")
        if self.primitive is not None and (not callable(self.primitive) or not _arity_ok(self.primitive, 1)):
            raise InvalidDomain(f"{who}: primitive must be None or callable as primitive(bindings)")
        for cls, fn in dict(self.regressors).items():
            try:
                check_fluent_class(cls)
            except InvalidDomain as e:
                raise InvalidDomain(f"{who}: regressor key: {e}") from None
            if not callable(fn) or not _arity_ok(fn, 2):
                raise InvalidDomain(
                    f"{who}: regressor for {cls.__name__} must be callable as fn(bindings, fluent)"
                )
        if self.applies is not None and (not callable(self.applies) or not _arity_ok(self.applies, 1)):
            raise InvalidDomain(f"{who}: applies must be callable as applies(fluent)")
        if isinstance(self.disturbs, (tuple, list, frozenset, set)):
            kinds = tuple(self.disturbs)
            for cls in kinds:
                try:
                    check_fluent_class(cls)
                except InvalidDomain as e:
                    raise InvalidDomain(f"{who}: disturbs: {e}") from None
            object.__setattr__(self, "disturbs", kinds)
        elif self.disturbs is not None and (not callable(self.disturbs) or not _arity_ok(self.disturbs, 2)):
            raise InvalidDomain(f"{who}: disturbs must be a tuple of fluent classes, or callable as "
                                "disturbs(bindings, fluent)")
        if self.touches is not None and (not callable(self.touches) or not _arity_ok(self.touches, 1)):
            raise InvalidDomain(f"{who}: touches must be None or callable as touches(bindings)")
        # The most concrete level, read for every successor: computed once.
        object.__setattr__(self, "_max_level", max((p.level for p in self.pre), default=0))
        for c in self.choose:
            if c.level > self._max_level:  # type: ignore[attr-defined]
                raise InvalidDomain(f"{who}: choose {c.name!r} is bound from level {c.level}, above the "
                                    f"operator's most concrete level ({self._max_level}): it would never be bound")  # type: ignore[attr-defined]

    def touched(self, b: Bindings, *, partial: bool = False) -> frozenset[Any] | None:
        """The subjects ``touches`` names for bindings ``b`` (None: any fluent may be changed).

        ``partial=True``: ``b`` may lack choose variables, and a ``touches``
        that needs one answers None (unknown) instead of raising.
        """
        if self.touches is None:
            return None
        try:
            made = self.touches(b)
            subjects = frozenset(made)
        except HPNError:
            raise
        except AttributeError:
            if partial:
                return None
            raise raised(self, "touches", AttributeError(f"bindings {b} lack a variable it reads")) from None
        except Exception as e:
            raise raised(self, "touches", e) from e
        return subjects

    def may_disturb(self, b: Bindings, f: Fluent) -> bool:
        """Whether an abstract instance with bindings ``b`` may make ``f`` false (see ``disturbs``)."""
        d = self.disturbs
        if d is None:
            return False
        if isinstance(d, tuple):
            return isinstance(f, d)
        try:  # free unless it raises; the heuristic and regression both ask
            return bool(d(b, f))
        except HPNError:
            raise
        except Exception as e:
            raise raised(self, "disturbs", e) from e

    @property
    def max_level(self) -> int:
        """The most concrete abstraction level (the highest precondition label)."""
        return self._max_level  # type: ignore[attr-defined]

    def achieves(self, f: Fluent) -> bool:
        """Return True if ``f`` is of this operator's target kind (and passes ``applies``)."""
        if not isinstance(f, self.target):
            return False
        if self.applies is None:
            return True
        try:
            return bool(self.applies(f))
        except HPNError:
            raise
        except Exception as e:
            raise raised(self, f"applies({f!r})", e) from e

    def instances(self, target: Fluent, state: Any, goal: Goal, level: int,
                  deadline: float = math.inf) -> Iterator[OperatorInstance]:
        """Yield ground instances achieving ``target``, choose variables bound lazily.

        Each choose variable takes at most its ``limit`` candidates (an endless
        generator is cut there); no further candidate is drawn once
        ``time.perf_counter()`` passes ``deadline``.
        """
        base = Bindings.of(**fluent_fields(target))
        lvl = min(level, self.max_level)
        for b in self._bind(0, base, state, goal, deadline, lvl):
            yield OperatorInstance(self, target, b, lvl)

    def _bind(self, i: int, b: Bindings, state: Any, goal: Goal, deadline: float,
              level: int) -> Iterator[Bindings]:
        while i < len(self.choose) and self.choose[i].level > level:
            i += 1  # not chosen at this level
        if i == len(self.choose):
            yield b
            return
        c = self.choose[i]
        part = f"generator of {c.name!r}"
        try:
            values = c.generator(b, state, goal)
        except HPNError:
            raise
        except Exception as e:
            raise raised(self, part, e) from e
        if not isinstance(values, Iterable) or isinstance(values, (str, bytes, Mapping)):
            raise InvalidDomain(
                f"operator {self.name!r}: generator of {c.name!r} returned {type(values).__name__}, "
                "expected an iterable of candidate values"
            )
        n = 0
        it = iter(values)
        while True:
            try:
                v = next(it)
            except StopIteration:
                break
            except HPNError:
                raise
            except Exception as e:
                raise raised(self, part, e) from e
            try:
                hash(v)
            except TypeError:
                raise InvalidDomain(
                    f"operator {self.name!r}: generator of {c.name!r} yielded {v!r}, which is not hashable "
                    "(bindings are part of search nodes: yield numbers, strings, tuples or frozen values)"
                ) from None
            yield from self._bind(i + 1, b.with_(**{c.name: v}), state, goal, deadline, level)
            n += 1
            if n >= c.limit or time.perf_counter() > deadline:
                break


def raised(op: Operator, part: str, e: Exception) -> InvalidDomain:
    """The error for a user callback of ``op`` that raised: names the operator and the part."""
    return InvalidDomain(f"operator {op.name!r}: {part} raised {type(e).__name__}: {e}")


def unhashable_made(inst: OperatorInstance) -> InvalidDomain | None:
    """After a ``TypeError`` while regressing through ``inst``: the precondition or side effect of it that
    made an unhashable fluent, as an InvalidDomain naming the operator and the part (None if none did).

    Asked only once something raised: checking every fluent made would cost every successor a hash.
    """
    op = inst.op
    parts: list[tuple[str, Callable[[Bindings], Any]]] = [
        (f"precondition {p.name or i}", p.make) for i, p in enumerate(op.pre) if p.level <= inst.level]
    if op.side_effects is not None:
        parts.append(("side_effects", op.side_effects))
    for part, make in parts:
        for f in _as_fluents(op, part, make(inst.bindings)):
            if not _hashable(f):
                return InvalidDomain(
                    f"operator {op.name!r}: {part} made {f!r}, which is not hashable (fluents are hashed: "
                    "give them tuple or frozenset fields, not lists; @fluent_class names the field)")
    return None


def _as_fluents(op: Operator, what: str, made: Any) -> tuple[Fluent, ...]:
    if isinstance(made, Fluent):
        return (made,)
    if made is None or isinstance(made, (str, bytes)) or not isinstance(made, Iterable):
        raise InvalidDomain(
            f"operator {op.name!r}: {what} returned {made!r}; expected a Fluent or an iterable of Fluents"
        )
    out = tuple(made)
    for f in out:
        if not isinstance(f, Fluent):
            raise InvalidDomain(f"operator {op.name!r}: {what} produced {f!r}, which is not a Fluent")
    return out


@dataclass(frozen=True, slots=True)
class OperatorInstance:
    """A ground operator at an abstraction level: what PLAN puts in a plan step."""

    op: Operator = field(compare=False, hash=False)
    target: Fluent
    bindings: Bindings
    level: int
    name: str = field(default="")

    def __post_init__(self) -> None:
        object.__setattr__(self, "name", self.op.name)

    @property
    def is_concrete(self) -> bool:
        """True at the operator's most concrete level."""
        return self.level >= self.op.max_level

    @property
    def is_primitive(self) -> bool:
        """True if executing this instance means running a world primitive."""
        return self.is_concrete and self.op.primitive is not None

    def effects(self) -> tuple[Fluent, ...]:
        """The target and side effects."""
        if self.op.side_effects is None:
            return (self.target,)
        try:
            made = self.op.side_effects(self.bindings)
        except HPNError:
            raise
        except Exception as e:
            raise raised(self.op, "side_effects", e) from e
        return (self.target, *_as_fluents(self.op, "side_effects", made))

    def preconditions(self, level: int | None = None) -> tuple[Fluent, ...]:
        """The preconditions with label ``<= level`` (default: this instance's level)."""
        lvl = self.level if level is None else level
        out: list[Fluent] = []
        for i, p in enumerate(self.op.pre):
            if p.level <= lvl:
                try:
                    made = p.make(self.bindings)
                except HPNError:
                    raise
                except Exception as e:
                    raise raised(self.op, f"precondition {p.name or i}", e) from e
                out.extend(_as_fluents(self.op, f"precondition {p.name or i}", made))
        return tuple(out)

    def primitive(self) -> Any:
        """Return the world command (only for primitive instances)."""
        if self.op.primitive is None:
            raise InvalidDomain(f"operator {self.op.name!r} has no primitive")
        return self.op.primitive(self.bindings)

    def __repr__(self) -> str:
        return f"{self.name}({self.bindings})@{self.level}"
