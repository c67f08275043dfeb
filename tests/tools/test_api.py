"""The public API: a new domain written with it, construction-time validation, the CLIs."""

from __future__ import annotations

import json
from dataclasses import dataclass

import pytest

import hpn as H
from hpn import REJECT, Choose, Domain, Fluent, Goal, InvalidDomain, Operator, Pre, bench
from hpn.cli import main as cli_main
from hpn.problems import kitchen_1d as problems


# A thermostat: the temperature rises one degree per primitive "heat".
@dataclass(frozen=True, slots=True)
class AtLeast(Fluent):
    t: float

    def holds(self, state: dict) -> bool:
        return state["temp"] >= self.t - 1e-9

    def _entails(self, other: Fluent) -> bool:
        return isinstance(other, AtLeast) and other.t <= self.t

    def _contradicts(self, other: Fluent) -> bool:
        return isinstance(other, AtMost) and other.t < self.t


@dataclass(frozen=True, slots=True)
class AtMost(Fluent):
    t: float

    def holds(self, state: dict) -> bool:
        return state["temp"] <= self.t + 1e-9


def _below(b: H.Bindings, f: Fluent) -> Fluent | object:
    """AtMost(u) through heating to t: still true before if t <= u, impossible after otherwise."""
    assert isinstance(f, AtMost)
    return f if b.t <= f.t else REJECT


def _from(b: H.Bindings, state: dict, goal: Goal) -> list[float]:
    return [b.t - 1.0]


HEAT = Operator(
    name="Heat",
    target=AtLeast,
    choose=(Choose("start", _from, limit=1),),
    pre=(Pre(1, lambda b: AtLeast(b.start), "warm enough"),),
    primitive=lambda b: ("heat", b.start),
    regressors={AtMost: _below},
)


class Stove:
    def __init__(self) -> None:
        self.temp = 0.0
        self.log: list[tuple] = []

    def observe(self) -> dict:
        return {"temp": self.temp}

    def execute(self, command: tuple) -> H.Outcome:
        self.log.append(command)
        if self.temp >= command[1] - 1e-9:
            self.temp += 1.0
        return H.Outcome(True)


def test_a_new_domain_is_solved_by_the_same_executive() -> None:
    world = Stove()
    r = H.hpn(world, Goal.of(AtLeast(3.0), AtMost(5.0)), Domain("thermo", (HEAT,)))
    assert r.solved
    assert world.temp == 3.0
    assert len(world.log) == r.primitive_steps == 3
    # The hierarchy: the top plan postpones "warm enough"; each refinement adds one level.
    assert r.tree.records[0].steps == ("Heat(start=2.0, t=3.0)@0",)
    assert max(x.depth for x in r.tree.records) >= 2


def test_a_new_domain_refuses_a_contradictory_goal() -> None:
    with pytest.raises(H.InconsistentGoal, match="contradicts"):
        H.hpn(Stove(), Goal.of(AtLeast(3.0), AtMost(2.0)), Domain("thermo", (HEAT,)))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"name": ""}, "non-empty string"),
        ({"target": int}, "'Heat': target: .*not a Fluent subclass"),
        ({"choose": (Choose("start", lambda b: [1.0]),)}, "generator of choose variable 'start'"),
        ({"choose": (Choose("start", _from, limit=0),)}, "'start': limit must be a positive int"),
        ({"choose": (Choose("start", _from, level=-1),)}, "'start': level must be an int >= 0"),
        ({"choose": (Choose("start", _from, level=2),)}, "'start' is bound from level 2, above the operator's "
                                                           "most concrete level \\(1\\)"),
        ({"pre": (Pre(-1, lambda b: AtLeast(0.0), "warm"),)}, "precondition warm: level must be an int >= 0"),
        ({"pre": ("AtLeast(1)",)}, "must be Pre\\(level, make\\)"),
        ({"cost": float("nan")}, "cost must be a finite number"),
        ({"primitive": "heat"}, "primitive must be None or callable"),
        ({"regressors": {AtMost: lambda f: f}}, "regressor for AtMost must be callable as fn\\(bindings, fluent\\)"),
    ],
)
def test_malformed_operators_fail_at_construction_naming_the_part(kwargs: dict, message: str) -> None:
    base = dict(name="Heat", target=AtLeast, choose=(Choose("start", _from),),
                pre=(Pre(1, lambda b: AtLeast(b.start), "warm"),), primitive=lambda b: ("heat",))
    with pytest.raises(InvalidDomain, match=message):
        Operator(**{**base, **kwargs})


def test_a_choose_variable_is_bound_from_its_level_on() -> None:
    """An abstract instance leaves out a variable only its postponed preconditions read."""
    op = Operator(name="Heat", target=AtLeast, choose=(Choose("start", _from, level=1),),
                  pre=(Pre(1, lambda b: AtLeast(b.start), "warm"),), primitive=lambda b: ("heat",))
    goal = Goal.of(AtLeast(3.0))
    abstract = list(op.instances(AtLeast(3.0), 2.0, goal, 0))
    concrete = list(op.instances(AtLeast(3.0), 2.0, goal, 1))
    assert len(abstract) == 1 and "start" not in dict(abstract[0].bindings.items)
    assert len(concrete) >= 1 and all("start" in dict(i.bindings.items) for i in concrete)
    early = Operator(name="Early", target=AtLeast, choose=(Choose("start", _from, level=1),),
                     pre=(Pre(0, lambda b: AtLeast(b.start), "warm"), Pre(1, lambda b: AtLeast(0.0), "on")))
    with pytest.raises(InvalidDomain, match="operator 'Early': precondition warm raised AttributeError: "
                                            "no variable 'start' bound"):
        list(early.instances(AtLeast(3.0), 2.0, goal, 0))[0].preconditions()


def test_malformed_domains_and_fluent_classes_fail_at_construction() -> None:
    with pytest.raises(InvalidDomain, match="two operators are named 'Heat'"):
        Domain("thermo", (HEAT, HEAT))
    with pytest.raises(InvalidDomain, match="has no operators"):
        Domain("thermo", ())

    class Loose(Fluent):  # not a dataclass
        def holds(self, state: dict) -> bool:
            return True

    with pytest.raises(InvalidDomain, match="Loose must be a frozen dataclass"):
        Operator(name="X", target=Loose)


def test_a_generator_returning_a_non_iterable_is_named() -> None:
    bad = Operator(name="Heat", target=AtLeast, choose=(Choose("start", lambda b, s, g: 3.0),))
    with pytest.raises(InvalidDomain, match="generator of 'start' returned float"):
        H.plan({"temp": 0.0}, Goal.of(AtLeast(1.0)), Domain("thermo", (bad,)))


def test_public_names_are_importable() -> None:
    for name in H.__all__:
        assert hasattr(H, name), name


def test_bench_json_rows(capsys: pytest.CaptureFixture[str]) -> None:
    assert bench.main(["--problem", "cook", "--objects", "4", "--cook", "1", "--seeds", "0-1",
                       "--mode", "both", "--flat-nodes", "200", "--json"]) == 0
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert len(rows) == 4
    keys = {"problem", "objects", "cook", "seed", "mode", "solved", "plans", "longest_plan",
            "primitive_steps", "expansions", "plan_seconds"}
    assert all(keys <= row.keys() for row in rows)
    hier = [r for r in rows if r["mode"] == "hierarchical"]
    flat = [r for r in rows if r["mode"] == "flat"]
    assert all(r["solved"] for r in hier)
    assert all(not r["solved"] and r["expansions"] <= 200 for r in flat)  # budget reported, not hung


def test_bench_swap_row_names_the_ordering(capsys: pytest.CaptureFixture[str]) -> None:
    bench.main(["--problem", "swap", "--json"])
    row = json.loads(capsys.readouterr().out.splitlines()[0])
    assert not row["solved"] and "never pass" in row["note"]


def test_demo_prints_tree_and_checked_final_state(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli_main(["demo", "wash", "--seed", "0", "--world", "kinematic"]) == 0
    out = capsys.readouterr().out
    assert "plan tree" in out and "[0] plan" in out
    assert "ok   Clean(t0)" in out and "solved:" in out


def test_demo_reports_a_refused_problem(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli_main(["demo", "swap"]) == 2
    assert "never pass" in capsys.readouterr().err


def test_cli_lists_problems_and_refuses_bad_output_names(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli_main(["problems"]) == 0
    out = capsys.readouterr().out
    assert all(name in out for name in problems.names())
    assert cli_main(["demo", "wash", "--out", "movie.avi"]) == 2
    assert "use a .gif or .mp4" in capsys.readouterr().err


def test_fluent_class_snaps_user_floats_and_snap_is_exported() -> None:
    from hpn import Goal, fluent_class, snap

    @fluent_class
    class Level(Fluent):
        value: float

        def holds(self, state: object) -> bool:
            return True

    assert Level(0.1 + 0.2) == Level(0.3) and len(Goal.of(Level(0.1 + 0.2), Level(0.3))) == 1
    assert snap(0.1 + 0.2) == 0.3
    assert Level(float("inf")).value == float("inf")  # non-finite values are the user's business

    @fluent_class
    class Tripled(Fluent):
        value: float

        def __post_init__(self) -> None:
            object.__setattr__(self, "value", self.value * 3)

        def holds(self, state: object) -> bool:
            return True

    assert Tripled(0.1).value == 0.3  # snapped after the class's own __post_init__


def test_demo_runs_the_2d_kitchen_in_physics(capsys: pytest.CaptureFixture[str], tmp_path) -> None:  # type: ignore[no-untyped-def]
    out_file = tmp_path / "swap.gif"
    assert cli_main(["demo", "swap", "--domain", "kitchen_2d", "--quiet", "--out", str(out_file)]) == 0
    out = capsys.readouterr().out
    assert "solved" in out and "real time" in out and "22 / 4 / 8" in out and out_file.stat().st_size > 0
    assert cli_main(["problems", "--domain", "kitchen_2d"]) == 0
    assert "clean_and_tidy" in capsys.readouterr().out


@pytest.mark.parametrize("args", [["demo", "nope", "--domain", "kitchen_2d"],
                                  ["demo", "swap", "--domain", "kitchen_2d", "--problem-file", "x.toml"],
                                  ["demo", "swap", "--domain", "kitchen_2d", "--nudge", "1:a:0.1"],
                                  ["demo", "swap", "--domain", "kitchen_2d", "--world", "kinematic", "--out", "x.gif"],
                                  ["demo", "swap", "--domain", "kitchen_2d", "--objects", "3"]])
def test_demo_refuses_bad_2d_flags_in_one_line(args: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert cli_main(args) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
