"""The classical peer: the kitchen discretised into slots, solved by Fast Downward, its plans validated."""

from __future__ import annotations

import pytest

from hpn import bench
from hpn.bench.peer_kitchen_1d import NotPosable, discretise, pddl_problem, solve
from hpn.problems import kitchen_1d as problems

pytest.importorskip("up_fast_downward")


def test_slots_hold_every_object_in_its_order_and_regions_get_whole_slots() -> None:
    p = problems.cook(8, 4, seed=0)
    slots = discretise(p.state)
    w = max(o.width for o in p.state.objects)
    assert all(b - a >= w - 1e-9 for a, b in slots.bounds)
    assert all(a1 >= b0 - 1e-9 for (_, b0), (a1, _) in zip(slots.bounds, slots.bounds[1:]))
    order = [slots.start[o.name] for o in p.state.in_counter_order()]
    assert order == sorted(set(order))  # one object per slot, the counter order kept
    for name in ("warehouse", "sink", "stove"):
        r = p.state.region(name)
        assert slots.regions[name] and all(r.lo - 1e-9 <= slots.bounds[i][0] and slots.bounds[i][1] <= r.hi + 1e-9
                                           for i in slots.regions[name])


@pytest.mark.parametrize(("n", "k", "seed"), [(4, 2, 0), (4, 1, 3), (6, 3, 1)])
def test_fast_downward_plans_are_valid_in_the_discretised_kitchen(n: int, k: int, seed: int) -> None:
    from unified_planning.engines import ValidationResultStatus
    from unified_planning.plans import ActionInstance, SequentialPlan
    from unified_planning.shortcuts import PlanValidator

    p = problems.cook(n, k, seed=seed)
    r = solve(p.state, p.goal, 60.0)
    assert r.solved and r.steps == len(r.actions) >= problems.no_passing_bound(p) - 1
    model = pddl_problem(p.state, p.goal)
    objects = {o.name: o for o in model.all_objects}
    plan = SequentialPlan([ActionInstance(model.action(name), [objects[a] for a in args]) for name, *args in r.actions])
    with PlanValidator(problem_kind=model.kind) as check:
        assert check.validate(model, plan).status == ValidationResultStatus.VALID
    assert sum(1 for a in r.actions if a[0] == "cook") >= k  # every target cooked on the way


def test_goals_the_slots_cannot_pose_are_said_so() -> None:
    from hpn import Goal, ObjLoc

    p = problems.cook(4, 2, seed=0)
    with pytest.raises(NotPosable, match="only Clean, Cooked and In"):
        pddl_problem(p.state, Goal.of(ObjLoc(p.state["t0"].obj, 1.0)))
    r = solve(p.state, Goal.of(ObjLoc(p.state["t0"].obj, 1.0)), 5.0)
    assert not r.solved and r.note.startswith("not posable")


def test_bench_prints_both_planners_and_their_ratio(capsys: pytest.CaptureFixture[str]) -> None:
    assert bench.main(["--problem", "cook", "--objects", "4", "--cook", "2", "--seeds", "0", "--peer",
                       "fast-downward", "--workers", "1", "--budget", "60"]) == 0
    out = capsys.readouterr().out
    assert "HPN vs fast-downward" in out and " fast-downward " in out
    line = next(x for x in out.splitlines() if x.strip().startswith("4 ") and "|" in x)
    assert line.count("1/1") == 2
    assert bench.main(["--peer", "fast-downward", "--world", "physics"]) == 2
