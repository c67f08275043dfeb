"""The 2-D lower bound on primitive steps (:mod:`hpn.problems.kitchen_2d_bound`): never above a plan that works.

Every named problem (small sizes, seeds 0-2), a few drawn layouts and two
problem files are solved by HPN in the kinematic world (the first two for the
arm robot and the carrier); the goal must hold at the end and the bound must
not exceed the primitive steps.
Every drawn layout's hand-made witness (a carrier plan) must be no shorter
than the bound. A Hypothesis test builds small carrier kitchens (boxes in a
row of slots, a one-slot sink and stove, a shelf) with random goals, finds
the shortest plan of slot-to-slot carries, washes and cooks by breadth-first
search, replays it in the kinematic world, and checks the bound is at most
its length. The bound's parts are pinned for the named problems, so a bound
that drifts (up or down) is caught.
"""

from __future__ import annotations

from collections import deque
from dataclasses import replace
from pathlib import Path

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from hpn import HPNConfig, hpn, kitchens
from hpn.errors import InvalidProblem
from hpn.fluents.base import Fluent, Goal
from hpn.fluents.kitchen import Clean, Cooked
from hpn.fluents.placement import ClearX, In, ObjLoc
from hpn.geometry.plane import PLANE, Area
from hpn.numbers import EPS, TOL
from hpn.problems import kitchen_2d as problems
from hpn.problems import kitchen_2d_layouts as layouts
from hpn.problems.kitchen_2d import lower_bound
from hpn.problems.kitchen_2d_bound import bound_parts
from hpn.world.commands import RunCook, RunWash
from hpn.world.kitchen_2d.kinematic import KinematicWorld
from hpn.world.kitchen_2d.state import Carry, FloorPlan, State, Thing

#: The 2-D problem file of the examples.
EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "kitchen_2d" / "closet.toml"

#: Small sizes of the sized problems (the others take none).
SMALL = {"wash_all": {"objects": 3}, "clean_house": {"objects": 4}, "clean_and_tidy": {"objects": 4},
         "cook": {"objects": 6, "cook": 3}, "mirror": {"objects": 4}}


def solve_and_check(p: problems.Problem, plan_calls: int = 200) -> int:
    """Solve ``p`` with HPN in the kinematic world; check the goal holds there; return the primitive steps."""
    world = KinematicWorld(p.state, hidden=p.hidden)
    r = hpn(world, p.goal, p.domain(), HPNConfig(max_plan_calls=plan_calls))
    assert r.solved, r.failure
    end = world.observe()
    assert not layouts.unmet(p.goal, end), layouts.unmet(p.goal, end)
    assert r.primitive_steps == len(world.trace)
    return r.primitive_steps


@pytest.mark.parametrize("robot", problems.ROBOTS)
@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("name", problems.names())
def test_the_bound_is_at_most_the_steps_hpn_takes(name: str, seed: int, robot: str) -> None:
    p = problems.make(name, seed=seed, robot=robot, **SMALL.get(name, {}))
    bound = lower_bound(p)
    steps = solve_and_check(p)
    assert 0 < bound <= steps, (bound, steps)


#: Drawn layouts, one of each family (doorway, L-shaped region, storage, closet, alcove, island, touching
#: boxes), solved by HPN for both robots.
SOME_LAYOUTS = ("door_1.02x_at0.90_box0.3", "l_region_sw_box0.4", "storage_3_slack2", "closet_swap_box0.4_door1.1x",
                "alcove_back_box0.4", "island_out_box0.4", "touch_swap_box0.5")


def _layout(name: str) -> layouts.Layout:
    try:
        return layouts.by_name(name)
    except InvalidProblem:
        pytest.fail(f"layout {name!r} is gone from the suite; pick another of its family")


@pytest.mark.parametrize("robot", problems.ROBOTS)
@pytest.mark.parametrize("name", SOME_LAYOUTS)
def test_the_bound_is_at_most_the_steps_on_drawn_layouts(name: str, robot: str) -> None:
    p = problems.with_robot(_layout(name).problem, robot)
    bound = lower_bound(p)
    assert 0 < bound <= solve_and_check(p, plan_calls=120)


def test_every_witness_is_no_shorter_than_the_bound() -> None:
    """The suite's hand-made witnesses are carrier plans that reach the goal (replayed here): none may be
    shorter than the bound, and on most of them the bound is exact."""
    exact = 0
    for x in layouts.layouts():
        rep = layouts.replay(x)
        assert rep.ok, (x.name, rep.message)
        bound = lower_bound(x.problem)
        assert 0 < bound <= x.hand_count, (x.name, bound, x.hand_count)
        exact += bound == x.hand_count
    assert exact >= 144, exact


FILE = """kitchen = "kitchen_2d"
name = "from_a_file"
floor = { rect = [0.0, 0.0, 5.0, 3.0] }

[regions]
sink = { rect = [0.3, 2.3, 0.95, 2.95] }
stove = { rect = [1.2, 2.3, 1.85, 2.95] }
shelf = { rect = [3.5, 0.1, 4.9, 0.9] }

[[objects]]
name = "pot"
x = 4.0
y = 0.5
w = 0.4
h = 0.4

[[objects]]
name = "cup"
x = 0.62
y = 2.62
w = 0.4
h = 0.4

[goal]
cooked = ["pot"]
in = { pot = "shelf" }
out_of = { cup = "sink" }
"""


def test_problem_files_have_the_bound(tmp_path: Path) -> None:
    """The example file (a to the closet, b to a pose on the L-shaped table: a carry each) and one with
    a pot to cook (shelf, sink, stove, shelf: three carries) and a cup to take out of the sink."""
    f = tmp_path / "cook_a_pot.toml"
    f.write_text(FILE, encoding="utf-8")
    for path, places, total in ((EXAMPLE, {"a": 1, "b": 1}, 5), (f, {"cup": 1, "pot": 3}, 11)):
        p = kitchens.load_problem(path)
        b = bound_parts(p)
        assert (b.places, b.total) == (places, total)
        assert b.total <= solve_and_check(p)


def test_the_kitchen_and_the_bench_see_the_bound() -> None:
    from hpn.bench.episode import bounds

    k = kitchens.get("kitchen_2d")
    p = problems.make("cook")
    assert k.lower_bound(p) == lower_bound(p) == 37
    assert bounds(k, p) == (37, 0)


#: (problem, robot) -> (total, carries, picks, moves, washes, cooks), default sizes, seed 0.
PINNED = {
    ("swap", "arm"): (7, 3, 3, 1, 0, 0),
    ("swap", "carrier"): (3, 3, 0, 0, 0, 0),
    ("wash", "arm"): (10, 4, 4, 1, 1, 0),
    ("wash", "carrier"): (5, 4, 0, 0, 1, 0),
    ("wash_all", "arm"): (16, 6, 6, 1, 3, 0),
    ("wash_all", "carrier"): (9, 6, 0, 0, 3, 0),
    ("clean_house", "arm"): (24, 9, 9, 1, 5, 0),
    ("clean_house", "carrier"): (14, 9, 0, 0, 5, 0),
    ("clean_and_tidy", "arm"): (31, 12, 12, 1, 6, 0),
    ("clean_and_tidy", "carrier"): (18, 12, 0, 0, 6, 0),
    ("cook", "arm"): (37, 14, 14, 1, 4, 4),
    ("cook", "carrier"): (22, 14, 0, 0, 4, 4),
    ("mirror", "arm"): (13, 6, 6, 1, 0, 0),
    ("mirror", "carrier"): (6, 6, 0, 0, 0, 0),
    ("pass", "arm"): (9, 3, 3, 1, 1, 1),
    ("pass", "carrier"): (5, 3, 0, 0, 1, 1),
    ("obstructed_grasp", "arm"): (5, 2, 2, 1, 0, 0),
    ("obstructed_grasp", "carrier"): (2, 2, 0, 0, 0, 0),
    ("doorway_grasp", "arm"): (3, 1, 1, 1, 0, 0),
    ("doorway_grasp", "carrier"): (1, 1, 0, 0, 0, 0),
    ("corner_grasp", "arm"): (3, 1, 1, 1, 0, 0),
    ("corner_grasp", "carrier"): (1, 1, 0, 0, 0, 0),
}


@pytest.mark.parametrize("key", sorted(PINNED))
def test_the_bound_is_pinned(key: tuple[str, str]) -> None:
    name, robot = key
    b = bound_parts(problems.make(name, robot=robot))
    assert (b.total, sum(b.places.values()), b.picks, b.moves, b.washes, b.cooks) == PINNED[key]


def test_what_each_argument_adds() -> None:
    """The reasons are the ones the docstring proves: the swap's and the mirror's boxes wait for one another
    (one of each pair moves twice), cook's clutter on the stove and in the sink must go, clean_house's dishes
    take the one-dish sink in turn (each but the last leaves it), wash's box e in the sink makes way (and
    one of b, c, d, counted on b, lets a out)."""
    swap = bound_parts(problems.make("swap"))
    assert swap.cycles == (("a", "b"),) and sorted(swap.places.values()) == [1, 2]
    mirror = bound_parts(problems.make("mirror", objects=5))
    assert [sorted(c) for c in mirror.cycles] == [["m0", "m4"], ["m1", "m3"]] and mirror.places["m2"] == 0
    cook = bound_parts(problems.make("cook"))
    assert cook.clutter == ("c0", "c1") and all(cook.places[f"t{i}"] == 3 for i in range(4))
    assert cook.washes == cook.cooks == 4  # one box fits in the sink, one on the stove
    house = bound_parts(problems.make("clean_house", robot="carrier"))
    assert house.washes == 5 and sorted(house.places.values()) == [1, 2, 2, 2, 2]
    wash = bound_parts(problems.make("wash"))
    assert wash.clutter == ("e",) and wash.places == {"a": 2, "b": 1, "c": 0, "d": 0, "e": 1}


def test_the_bound_reads_the_goal_not_the_name() -> None:
    """A goal already met needs nothing; the same goal under another name has the same bound; an arm robot
    already gripping the box it must carry needs no Pick or Move before it."""
    p = problems.make("wash")
    assert lower_bound(replace(p, goal=Goal.of(In(p.obj("b"), p.state.region("pantry"))))) == 0
    assert lower_bound(replace(p, name="something_else")) == lower_bound(p)
    s = problems.make("doorway_grasp").state
    o = s["box"]
    from hpn.world.kitchen_2d.arm import ARM
    gripping = replace(s, robot=ARM.grasp_pose(o.pose, o.w, o.h, "left"), grip=("box", "left"))
    b = bound_parts(replace(problems.make("doorway_grasp"), state=gripping))
    assert (b.total, b.picks, b.moves) == (1, 0, 0)


def _beside(sink_width: float) -> problems.Problem:
    """Box t must be washed; clutter box k stands at the left end of a sink ``sink_width`` wide."""
    plan = FloorPlan(Area.rect(0.0, 0.0, 4.0, 3.0, "floor"), (), (Area.rect(0.5, 2.0, 0.5 + sink_width, 2.5, "sink"),))
    s = State(plan, (Thing("k", 0.7, 2.25, 0.4, 0.4), Thing("t", 3.0, 1.0, 0.4, 0.4)), robot=(2.0, 1.0))
    return problems.Problem("beside", s, Goal.of(Clean(s["t"].obj)))


@pytest.mark.parametrize(("width", "clutter", "bound"), [(0.9, (), 4), (0.79, ("k",), 6)])
def test_clutter_counts_only_when_the_target_cannot_fit_beside_it(width: float, clutter: tuple, bound: int) -> None:
    """A 0.9 m sink holds t beside k (with 0.1 m to spare): k need not move (move, pick, place t, wash).
    In a 0.79 m one t fits nowhere while k stays: k's pick and place are counted too."""
    p = _beside(width)
    b = bound_parts(p)
    assert (b.clutter, b.total) == (clutter, bound)
    assert b.total <= solve_and_check(p)


def test_clutter_is_judged_to_the_contact_tolerance() -> None:
    """In a 0.798 m sink t fits beside k only overlapping it by 2 mm, which the contact tolerance allows: k
    is not clutter, and two carrier primitives (carry t in, wash) do it."""
    p = problems.with_robot(_beside(0.798), "carrier")
    b = bound_parts(p)
    assert (b.clutter, b.total) == ((), 2)
    world = KinematicWorld(p.state)
    assert world.execute(Carry("t", ((3.0, 1.0), (1.098, 1.0), (1.098, 2.25)))).ok
    assert world.execute(RunWash("t")).ok
    assert p.goal.holds(world.observe())


def test_washes_count_what_fits_in_the_sink_together() -> None:
    """Four 0.4 m boxes to wash, a sink 0.85 × 0.5 m that holds two side by side (its area, three):
    at least two washes. A carrier plan of eight primitives does it."""
    plan = FloorPlan(Area.rect(0.0, 0.0, 3.0, 3.0, "floor"), (), (Area.rect(0.3, 2.0, 1.15, 2.5, "sink"),))
    row = [(0.5, 1.0), (1.1, 1.0), (1.7, 1.0), (2.3, 1.0)]
    s = State(plan, tuple(Thing(f"b{i}", *xy, 0.4, 0.4) for i, xy in enumerate(row)), robot=(1.5, 0.3), arm=None)
    p = problems.Problem("four", s, Goal.of(*(Clean(o.obj) for o in s.objects)))
    b = bound_parts(p)
    assert (b.washes, b.total) == (2, 6)
    spots = [(0.52, 2.25), (0.94, 2.25)]

    def carry(name: str, a: tuple[float, float], z: tuple[float, float]) -> Carry:
        return Carry(name, (a, (a[0], 1.6), (z[0], 1.6), z))

    world = KinematicWorld(s)
    witness = [carry("b0", row[0], spots[0]), carry("b1", row[1], spots[1]), RunWash("b0"),
               carry("b0", spots[0], row[0]), carry("b1", spots[1], row[1]),
               carry("b2", row[2], spots[0]), carry("b3", row[3], spots[1]), RunWash("b2")]
    assert all(world.execute(c).ok for c in witness)
    assert p.goal.holds(world.observe()) and b.total <= len(witness)


def test_boxes_that_shut_a_box_in_must_let_it_out() -> None:
    """wash: a, at the back of the pantry, cannot pass between b, c and d (nor can the robot reach a grasp
    of it), and none of them has to move for its own sake: one of them moves (a pick and a place). In
    obstructed_grasp, b2 stands 8 cm from b1, which cannot pass it."""
    wash = bound_parts(problems.make("wash"))
    assert wash.shut_in == (("a", ("b", "c", "d")),) and wash.total == 10
    assert bound_parts(problems.make("obstructed_grasp")).shut_in == (("b1", ("b2",)),)


def test_a_robot_shut_in_must_make_its_way_out() -> None:
    """The robot stands in a pocket of four boxes its base cannot pass; t, in the open, must go to the
    shelf: one of the four moves first. Six primitives do it (by hand: HPN does not find its way out)."""
    from hpn.world.kitchen_2d.state import Move, Pick, Place

    plan = FloorPlan(Area.rect(0.0, 0.0, 4.0, 4.0, "floor"), (), (Area.rect(3.0, 0.1, 3.9, 1.0, "shelf"),))
    pocket = [Thing(n, x, y, 0.36, 0.36) for n, x, y in (("n", 2.0, 2.38), ("s", 2.0, 1.62), ("e", 2.38, 2.0),
                                                          ("w", 1.62, 2.0))]
    s = State(plan, (*pocket, Thing("t", 3.3, 3.3, 0.4, 0.4)), robot=(2.0, 2.0))
    p = problems.Problem("pocket", s, Goal.of(In(s["t"].obj, s.region("shelf"))))
    b = bound_parts(p)
    assert b.shut_in == (("t", ("e", "n", "s", "w")),)
    assert (b.total, sum(b.places.values()), b.picks, b.moves) == (5, 2, 2, 1)
    world = KinematicWorld(s)
    witness = [Move(((2.0, 2.0), (2.02, 2.0))), Pick("e", "left"), Place("e", ((2.02, 2.0), (2.82, 2.0))),
               Move(((2.82, 2.0), (2.82, 2.92), (3.3, 2.92))), Pick("t", "below"),
               Place("t", ((3.3, 2.92), (3.7, 2.92), (3.7, 0.17)))]
    assert [world.execute(c).ok for c in witness] == [True] * 6
    assert p.goal.holds(world.observe()) and b.total <= len(witness)


def test_no_move_is_counted_when_the_robot_starts_at_a_grasp() -> None:
    p = problems.make("doorway_grasp")
    o = p.state["box"]
    from hpn.world.kitchen_2d.arm import ARM
    at_grasp = replace(p, state=replace(p.state, robot=ARM.grasp_pose(o.pose, o.w, o.h, "left")))
    assert (bound_parts(p).moves, bound_parts(at_grasp).moves) == (1, 0)
    assert lower_bound(at_grasp) == 2 <= solve_and_check(at_grasp)


def test_a_state_of_another_kitchen_is_refused() -> None:
    from hpn.problems import kitchen_1d

    with pytest.raises(InvalidProblem, match="kitchen_2d State"):
        lower_bound(kitchen_1d.make("cook", objects=4, cook=2))


# ----------------------------------------------------------------------------------------------
# Brute force: small carrier kitchens whose shortest slot plan is found by breadth-first search.

#: Slot centres along a row; carries go up, across above the row and down, so a carry to an empty slot
#: never meets another box.
SLOTS = ((0.5, 1.0), (1.1, 1.0), (1.7, 1.0), (2.3, 1.0), (2.9, 1.0))
LANE = 1.9
PLAN = FloorPlan(Area.rect(0.0, 0.0, 3.4, 2.5, "floor"), (), (
    Area.rect(0.2, 0.7, 0.8, 1.3, "sink"), Area.rect(0.8, 0.7, 1.4, 1.3, "stove"),
    Area.rect(2.0, 0.7, 3.2, 1.3, "shelf")))


def _carry(a: tuple[float, float], b: tuple[float, float]) -> Carry:
    return Carry("", (a, (a[0], LANE), (b[0], LANE), b))


def _shortest(state: State, goal: Goal, names: tuple[str, ...], limit: int = 9) -> list | None:
    """The fewest carries (slot to empty slot), washes and cooks reaching ``goal``, or None within ``limit``."""
    start = tuple((SLOTS.index(state[n].pose), state[n].clean, state[n].cooked) for n in names)

    def at(key: tuple) -> State:
        return replace(state, objects=tuple(replace(state[n], x=SLOTS[i][0], y=SLOTS[i][1], clean=c, cooked=k)
                                            for n, (i, c, k) in zip(names, key)))

    def inside(region: str, key: tuple) -> list[int]:  # the world's test of "in the sink" / "on the stove"
        s = at(key)
        return [j for j, n in enumerate(names) if PLANE.inside(s.region(region), s[n].rect, TOL + EPS)]

    back: dict[tuple, tuple | None] = {start: None}
    queue = deque([(start, 0)])
    while queue:
        key, depth = queue.popleft()
        if goal.holds(at(key)):
            plan = []
            while back[key] is not None:
                key, cmd = back[key]
                plan.append(cmd)
            return plan[::-1]
        if depth == limit:
            continue
        moves = []
        used = {i for i, _, _ in key}
        for j, (i, c, k) in enumerate(key):
            for t in range(len(SLOTS)):
                if t not in used:
                    nxt = list(key)
                    nxt[j] = (t, c, k)
                    moves.append((tuple(nxt), replace(_carry(SLOTS[i], SLOTS[t]), obj=names[j])))
        washed = inside("sink", key)
        if washed:
            moves.append((tuple((i, c or j in washed, k) for j, (i, c, k) in enumerate(key)), RunWash(names[washed[0]])))
        cooked = [j for j in inside("stove", key) if key[j][1]]
        if cooked:
            moves.append((tuple((i, c, k or j in cooked) for j, (i, c, k) in enumerate(key)), RunCook(names[cooked[0]])))
        for nxt, cmd in moves:
            if nxt not in back:
                back[nxt] = (key, cmd)
                queue.append((nxt, depth + 1))
    return None


@st.composite
def small_kitchens(draw: st.DrawFn) -> tuple[State, Goal]:
    n = draw(st.integers(2, 3))
    slots = draw(st.permutations(range(len(SLOTS))))[:n]
    sizes = st.sampled_from((0.36, 0.42, 0.48))
    things = [Thing(f"b{i}", *SLOTS[slots[i]], draw(sizes), draw(sizes), clean=draw(st.booleans()))
              for i in range(n)]
    state = State(PLAN, tuple(things), robot=(1.7, 2.2), arm=None)
    fluents: list[Fluent] = []
    for t in things:
        o = state[t.name].obj
        kinds = draw(st.sets(st.sampled_from(("clean", "cooked", "in", "at")), max_size=2))
        if "clean" in kinds:
            fluents.append(Clean(o))
        if "cooked" in kinds:
            fluents.append(Cooked(o))
        if "in" in kinds:
            fluents.append(In(o, state.region(draw(st.sampled_from(("sink", "stove", "shelf"))))))
        if "at" in kinds:
            fluents.append(ObjLoc(o, SLOTS[draw(st.integers(0, len(SLOTS) - 1))]))
    if draw(st.booleans()):
        fluents.append(ClearX(state.region(draw(st.sampled_from(("sink", "stove", "shelf"))))))
    assume(fluents)
    return state, Goal.of(*fluents)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(small_kitchens())
def test_the_bound_is_at_most_the_shortest_slot_plan(kitchen: tuple[State, Goal]) -> None:
    state, goal = kitchen
    names = state.names
    plan = _shortest(state, goal, names)
    assume(plan is not None)
    assert plan is not None
    world = KinematicWorld(state)
    for cmd in plan:
        assert world.execute(cmd).ok, cmd
    assert goal.holds(world.observe())
    p = problems.Problem("small", state, goal, "")
    assert lower_bound(p) <= len(plan), (lower_bound(p), plan)


def test_three_boxes_that_take_each_others_places_need_one_carry_more() -> None:
    """b0 -> b1's slot, b1 -> b2's, b2 -> b0's: a cycle of three, so one of them moves twice (4 carries,
    the shortest plan found by search; counting one more carry per box on the cycle would give 5)."""
    things = tuple(Thing(f"b{i}", *SLOTS[i], 0.42, 0.42) for i in range(3))
    state = State(PLAN, things, robot=(1.7, 2.2), arm=None)
    goal = Goal.of(*(ObjLoc(state[f"b{i}"].obj, SLOTS[(i + 1) % 3]) for i in range(3)))
    b = bound_parts(problems.Problem("rotate", state, goal))
    assert [len(c) for c in b.cycles] == [3] and b.total == 4
    plan = _shortest(state, goal, state.names)
    assert plan is not None and len(plan) == 4
