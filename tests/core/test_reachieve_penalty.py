"""The cost of re-achieving a true fluent: the config's, else the domain's, else 1.

A domain declares what restoring a fluent costs it at least (``Domain.reachieve_penalty``); the 2-D
kitchen's arm robot declares a move, a pick and a place. With the old penalty of 1 the search explored
every deferral of a box's ``In`` before finishing the carry that keeps it there: the same plans, with
more expansions.
"""

from __future__ import annotations

import math

import pytest

from hpn import kitchens
from hpn.domain import Domain
from hpn.errors import InvalidDomain
from hpn.executive import HPNConfig, hpn
from hpn.planner import PlannerConfig, reachieve_penalty


def _domain(**kw: object) -> Domain:
    return Domain("toy", kitchens.get("kitchen_2d").make_problem("swap").domain().operators, **kw)  # type: ignore[arg-type]


@pytest.mark.parametrize("bad", [-1.0, math.nan, math.inf, "3", True])
def test_a_bad_domain_penalty_is_refused_at_construction(bad: object) -> None:
    with pytest.raises(InvalidDomain, match="reachieve_penalty"):
        _domain(reachieve_penalty=bad)


def test_the_config_overrides_the_domain_which_overrides_the_default() -> None:
    assert reachieve_penalty(PlannerConfig(), _domain()) == 1.0
    assert reachieve_penalty(PlannerConfig(), _domain(reachieve_penalty=3)) == 3.0
    assert reachieve_penalty(PlannerConfig(reachieve_penalty=0.5), _domain(reachieve_penalty=3)) == 0.5
    assert reachieve_penalty(PlannerConfig(reachieve_penalty=0.0), _domain(reachieve_penalty=3)) == 0.0


def test_the_arm_robot_declares_a_move_a_pick_and_a_place() -> None:
    k = kitchens.get("kitchen_2d")
    assert k.make_problem("swap").domain().reachieve_penalty == 3.0
    assert k.make_problem("swap", robot="carrier").domain().reachieve_penalty is None


def test_the_arm_penalty_finds_the_same_plan_with_fewer_expansions() -> None:
    k = kitchens.get("kitchen_2d")
    runs = []
    for config in (HPNConfig(), HPNConfig(planner=PlannerConfig(reachieve_penalty=1.0))):
        p = k.make_problem("cook", objects=8, cook=4)
        w = k.make_world(p.state)
        r = hpn(w, p.goal, p.domain(), config)
        assert r.solved and p.goal.holds(w.observe())
        runs.append(([repr(e.command) for e in w.trace], r.expansions))
    (steps, fewer), (same, more) = runs
    assert steps == same
    assert fewer < more
