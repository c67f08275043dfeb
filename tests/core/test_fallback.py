"""The flat fallback (``HPNConfig.fallback``) runs after a failed refinement *and* after a failed top-level call.

Two switches whose abstract steps each may disturb the other's fluent: no
order of the two abstract steps survives regression, so the top-level
hierarchical PLAN call exhausts its space; flat (every step concrete,
nothing postponed, nothing disturbed) the goal is two steps.
"""

from __future__ import annotations

from hpn import Domain, Fluent, FunctionWorld, Goal, HPNConfig, Operator, PlannerConfig, Pre, fluent_class, hpn


@fluent_class
class On(Fluent):
    name: str

    def holds(self, state: dict) -> bool:
        return state[self.name]


@fluent_class
class Ready(Fluent):
    name: str

    def holds(self, state: dict) -> bool:
        return True


def _domain() -> Domain:
    def switch(name: str, other: str) -> Operator:
        return Operator(f"Switch{name.upper()}", On, applies=lambda f: f.name == name,
                        pre=(Pre(1, lambda b: Ready(b.name), "ready"),),
                        disturbs=lambda b, f: isinstance(f, On) and f.name == other,
                        primitive=lambda b: ("on", b.name))
    return Domain("switches", (switch("a", "b"), switch("b", "a")))


def _world() -> FunctionWorld:
    return FunctionWorld({"a": False, "b": False}, {"on": lambda state, name: state.__setitem__(name, True)})


GOAL = Goal.of(On("a"), On("b"))


def test_a_failed_top_level_call_gets_one_flat_try() -> None:
    w = _world()
    r = hpn(w, GOAL, _domain())
    assert r.solved and r.primitive_steps == 2
    first, second = r.tree.records[:2]
    assert (first.kind, first.depth, first.ok) == ("plan", 0, False)
    assert (second.kind, second.depth, second.ok) == ("fallback", 0, True)
    assert second.reason == "top-level planning at levels failed: exhausted"
    assert second.expansions <= HPNConfig().fallback.max_expansions == 300  # the documented default


def test_the_fallback_budget_binds_at_the_top_level_too() -> None:
    r = hpn(_world(), GOAL, _domain(), HPNConfig(fallback=PlannerConfig(max_expansions=1)))
    assert not r.solved
    fallback = [rec for rec in r.tree.records if rec.kind == "fallback"]
    assert fallback and all(not rec.ok and rec.depth == 0 for rec in fallback)
