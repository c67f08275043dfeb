"""Library shelving: books of different widths go from the returns cart, by the labelling desk, to the stacks.

A user's geometric domain on a line of its own, written from the guide alone
(docs/guide/own_domain.md, "A geometric domain on a line"): the shared
placement fluents, a ``Line`` with the domain's units (centimetres) and
tolerances, the shared In / Clear / Park / Overlap operators, the no-passing
check. Books slide along the shelf and never pass each other; labelling a book
at the desk also dusts it. The goal puts every book, labelled and dusted, in
the stacks, or (``ordered``) each in the section of its call number.

    python examples/library_shelving/shelving.py 6 ordered
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, replace

from hpn import Choose, ClearX, Domain, Fluent, FunctionWorld, Goal, In, ObjLoc, Operator, Pre, fluent_class, hpn
from hpn.checks import NoPassing
from hpn.fluents.placement import PICKPLACE_REGRESSORS, PLACEMENTS, pickplace_touches
from hpn.geometry.line import Interval, Line, Obj, swept_volume
from hpn.operators.kitchen import kitchen_operators

SHELF = Line("shelf", tol=0.1, clear=0.4)  # centimetres: 1 mm pose tolerance, 4 mm contact


@dataclass(frozen=True)
class Book:  # what the shelf reads from a state: name, x (left edge), width
    name: str
    x: float
    width: float
    labelled: bool = False
    dusted: bool = False


@dataclass(frozen=True)
class Library:  # the state: state[name] and state.objects are all the Line needs
    objects: tuple[Book, ...]

    def __getitem__(self, name: str) -> Book:
        return next(b for b in self.objects if b.name == name)


@fluent_class
class Labelled(Fluent):
    book: Obj

    def holds(self, state: Library) -> bool:
        return state[self.book.name].labelled

    @property
    def subject(self) -> str:
        return self.book.name


@fluent_class
class Dusted(Fluent):
    book: Obj

    def holds(self, state: Library) -> bool:
        return state[self.book.name].dusted

    @property
    def subject(self) -> str:
        return self.book.name


class Shelving:
    """n books on the cart in call-number order; the desk and the stacks to their right."""

    def __init__(self, n: int) -> None:
        widths = [2.0 + 3 * i % 5 for i in range(n)]  # 2 to 6 cm
        xs = [1.0 + sum(widths[:i]) + i for i in range(n)]  # 1 cm apart
        self.books = [Obj(f"b{i}", w, space=SHELF) for i, w in enumerate(widths)]
        self.start = Library(tuple(Book(b.name, x, b.width) for b, x in zip(self.books, xs)))
        self.cart = Interval(0, xs[-1] + widths[-1] + 1, "cart", space=SHELF)
        self.desk = Interval(self.cart.hi + 20, self.cart.hi + 30, "desk", space=SHELF)
        lo = self.desk.hi + 20
        self.sections = [Interval(lo + sum(widths[:i]) + i, lo + sum(widths[:i + 1]) + i + 1, f"QA{76 + i}",
                                  space=SHELF) for i in range(n)]
        self.stacks = Interval(lo, self.sections[-1].hi, "stacks", space=SHELF)
        self.extent = Interval(0, self.stacks.hi + 5, space=SHELF)

    def goal(self, ordered: bool = False) -> Goal:
        return Goal(frozenset(f for b, sec in zip(self.books, self.sections)
                              for f in (Labelled(b), Dusted(b), In(b, sec if ordered else self.stacks))))

    def free_spots(self, obj: Obj, state: Library, lo: float, hi: float) -> list[float]:
        """Left edges in [lo, hi - width] touching no other book: the two ends of every gap."""
        spots, start = [], lo
        for a, b in sorted((o.x, o.x + o.width) for o in state.objects if o.name != obj.name) + [(hi, hi)]:
            if min(a, hi) - start >= obj.width:
                spots += [start, min(a, hi) - obj.width]
            start = max(start, b)
        return spots

    def places(self, b, state, goal):  # In(obj, region): the rightmost spots first (books arrive from the left)
        return sorted(set(self.free_spots(b.obj, state, b.region.lo, b.region.hi)), reverse=True)

    def parking(self, b, state, goal):  # ¬Overlaps(obj, span): free spots either side, nearest first
        x, s = state[b.obj.name].x, b.span
        spots = self.free_spots(b.obj, state, self.extent.lo, s.lo) + self.free_spots(b.obj, state, s.hi, self.extent.hi)
        return sorted(set(spots), key=lambda p: (abs(p - x), p))

    def overlapping(self, b, state, goal):  # Overlaps(obj, span): free spots at least 1 cm over the span
        return sorted(set(self.free_spots(b.obj, state, b.span.lo + 1 - b.obj.width, b.span.hi - 1 + b.obj.width)))

    def offenders(self, b, state, goal):  # ClearX(span, excluded): the books in the way now
        yield tuple(Obj(n, state[n].width, space=SHELF) for n in ClearX(b.span, b.excluded).offenders(state))

    def domain(self) -> Domain:
        slide = Operator("Slide", ObjLoc, choose=(Choose("start", lambda b, s, g: [s[b.obj.name].x], level=1),),
                         pre=(Pre(1, lambda b: ObjLoc(b.obj, b.start), "at start"),
                              Pre(1, lambda b: ClearX(swept_volume(b.start, b.loc, b.obj.width, SHELF),
                                                      {b.obj.name}), "path clear")),
                         primitive=lambda b: ("slide", b.obj.name, b.start, b.loc),
                         regressors=PICKPLACE_REGRESSORS, touches=pickplace_touches)
        label = Operator("Label", Labelled, pre=(Pre(1, lambda b: In(b.book, self.desk), "at the desk"),),
                         side_effects=lambda b: [Dusted(b.book)], primitive=lambda b: ("label", b.book.name),
                         disturbs=lambda b, f: isinstance(f, PLACEMENTS) and f.objects() == {b.book.name})
        dust = Operator("Dust", Dusted, primitive=lambda b: ("dust", b.book.name))
        shared = kitchen_operators(places=self.places, parking=self.parking, overlapping=self.overlapping,
                                   offenders=self.offenders, sink=None, stove=None, work_disturbs=())
        return Domain("library shelving", (slide, label, dust, *shared), spaces=(SHELF,),
                      checker=lambda s: NoPassing.on(s, self.extent), goal_order=self.order)

    def order(self, state: Library):  # try the leftmost book first (it is done last), its place before its label
        rank = {In: 0, ObjLoc: 0, Labelled: 1, Dusted: 2}
        return lambda f: (state[f.subject].x, rank.get(type(f), 3)) if f.subject else (float("inf"), 3)

    def world(self) -> FunctionWorld:
        def slide(s: Library, name: str, start: float, loc: float) -> Library | str:
            book, path = s[name], swept_volume(start, loc, s[name].width, SHELF)
            hit = [o.name for o in s.objects if o.name != name and path.overlap(o.x, o.x + o.width) > 1e-9]
            return f"would pass {hit}" if hit else replace(s, objects=tuple(
                replace(o, x=loc) if o is book else o for o in s.objects))

        def label(s: Library, name: str) -> Library | str:
            if not self.desk.contains(s[name].x, s[name].x + s[name].width, SHELF.tol):
                return f"{name} is not at the desk"
            return replace(s, objects=tuple(replace(o, labelled=True, dusted=True) if o.name == name else o
                                            for o in s.objects))

        def dust(s: Library, name: str) -> Library:
            return replace(s, objects=tuple(replace(o, dusted=True) if o.name == name else o for o in s.objects))

        return FunctionWorld(self.start, {"slide": slide, "label": label, "dust": dust}, copy_state=lambda s: s)


if __name__ == "__main__":
    n, ordered = int(sys.argv[1]) if len(sys.argv) > 1 else 4, "ordered" in sys.argv[2:]
    shelving = Shelving(n)
    result = hpn(shelving.world(), shelving.goal(ordered), shelving.domain())
    print(result.tree.outline())
    print(f"{'solved' if result.solved else 'NOT solved'}: {result.primitive_steps} primitive steps "
          f"(the minimum is {3 * n}), {result.expansions} expansions")
