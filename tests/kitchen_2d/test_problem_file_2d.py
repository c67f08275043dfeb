"""2-D problem files (TOML / JSON): a user's own floor plan posed without Python, refused clearly when malformed."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import pytest
import shapely

from hpn import InconsistentGoal, InvalidProblem, bench, cli, hpn
from hpn.fluents.kitchen import Clean, Cooked
from hpn.fluents.placement import ClearX, In, ObjLoc, Overlaps
from hpn.kitchens import load_problem
from hpn.problems.kitchen_2d import Problem
from hpn.problems.kitchen_2d_file import problem_from_dict
from hpn.world.kitchen_2d.kinematic import KinematicWorld

ROOT = Path(__file__).resolve().parents[2]
CLOSET = ROOT / "examples" / "kitchen_2d" / "closet.toml"
DATA = tomllib.loads(CLOSET.read_text(encoding="utf-8"))


def _with(path: str, value: object) -> dict:
    """The example's data with the value at a dotted path replaced (``...=None`` deletes it)."""
    data = json.loads(json.dumps(DATA))
    del data["kitchen"]  # load_problem takes it; problem_from_dict gets the rest
    *head, last = path.split(".")
    node: object = data
    for k in head:
        node = node[int(k)] if isinstance(node, list) else node[k]  # type: ignore[index]
    key = int(last) if isinstance(node, list) else last
    if value is None:
        del node[key]  # type: ignore[arg-type]
    else:
        node[key] = value  # type: ignore[index]
    return data


def test_the_example_is_solved_in_the_kinematic_world() -> None:
    p = load_problem(CLOSET)
    assert isinstance(p, Problem) and p.name == "closet" and p.state.names == ("a", "b")
    assert not p.state.region("ell").is_box  # the L-shaped table is a polygon, not its bounding box
    w = KinematicWorld(p.state)
    r = hpn(w, p.goal, p.domain())
    final = w.observe()
    assert r.solved and p.goal.holds(final)
    assert final["a"].x > 4.1 and (final["b"].x, final["b"].y) == (0.7, 3.3)  # a went through the doorway


def test_the_doorway_is_a_tenth_wider_than_the_boxes() -> None:
    p = load_problem(CLOSET)
    south, north = (o.bounds for o in sorted(p.state.plan.obstacles, key=lambda o: o.name))
    door = south[1] - north[3] if south[1] > north[3] else north[1] - south[3]
    assert door == pytest.approx(1.1 * p.state["a"].w)


def test_json_and_toml_pose_the_same_problem(tmp_path: Path) -> None:
    f = tmp_path / "closet.json"
    f.write_text(json.dumps(DATA))
    a, b = load_problem(f), load_problem(CLOSET)
    assert a.state == b.state and a.goal == b.goal and a.name == b.name and a.description == b.description


def test_every_goal_key_becomes_its_fluent() -> None:
    data = _with("regions.sink", {"rect": [2.0, 3.4, 2.9, 3.95]})
    data["regions"]["stove"] = {"polygon": [[4.5, 0.2], [5.5, 0.2], [5.5, 0.9], [4.5, 0.9]]}
    data["goal"] = {"clean": ["a"], "cooked": ["a"], "in": {"a": "closet"}, "at": {"b": [0.7, 3.3]},
                    "clear": ["sink"], "out_of": {"b": "stove"}}
    p = problem_from_dict(data)
    a, b = p.state["a"].obj, p.state["b"].obj
    assert p.goal.fluents == {Clean(a), Cooked(a), In(a, p.state.region("closet")), ObjLoc(b, (0.7, 3.3)),
                              ClearX(p.state.region("sink"), frozenset()), Overlaps(b, p.state.region("stove"), False)}


def test_shapes_holes_robot_and_attributes_are_read() -> None:
    data = _with("floor", [[0, 0], [6, 0], [6, 4], [0, 4]])
    data["floor_holes"] = [[[2.6, 0.2], [3.0, 0.2], [3.0, 0.6], [2.6, 0.6]]]
    data["obstacles"][0] = {"polygon": [[4.0, 0.0], [4.1, 0.0], [4.1, 1.78], [4.0, 1.78]]}
    data["robot"] = [1.8, 0.6]
    data["objects"][0]["clean"] = True
    p = problem_from_dict(data)
    plan = p.state.plan
    assert plan.floor.area == pytest.approx(24 - 0.16) and not plan.floor.covers((2.7, 0.3, 2.9, 0.5))
    assert plan.obstacles[0].name == "" and plan.obstacles[0].bounds == (4.0, 0.0, 4.1, 1.78)
    assert p.state.robot == (1.8, 0.6) and p.state["a"].clean and not p.state["b"].clean
    assert shapely.equals(plan.obstacles[0].geom, problem_from_dict(_with("floor", DATA["floor"])).state.plan
                          .obstacles[0].geom)  # rect and polygon spell the same wall


WALL = [4.0, 0.0, 4.1, 1.78]


@pytest.mark.parametrize(("data", "says"), [
    (_with("floor", None), "floor: missing"),
    (_with("objects", None), "objects: missing"),
    (_with("goal", None), "goal: missing"),
    (_with("floor", [[0, 0], [6, 4], [6, 0], [0, 4]]), "floor: not a valid polygon (Self-intersection"),
    (_with("regions.ell", [[3, 0.5], [5.5, 0.5], [3, 1.5], [5.5, 1.5]]), "regions.ell: not a valid polygon (Self-"),
    (_with("regions.ell", [[3, 0.5], [5.5, 0.5]]), "regions.ell: expected a polygon: a list of at least 3"),
    (_with("regions.ell", [[1, 1], [1 + 1e-10, 1], [1, 1 + 1e-10]]), "regions.ell: area 'ell' has no area"),
    (_with("regions.ell", "square"), "regions.ell: expected a polygon"),
    (_with("regions.ell", [[0.3, 0.3], [2.6], [1.1, 3.7]]), "regions.ell[1]: expected [x, y]"),
    (_with("regions.ell", [[0.3, 0.3], [2.6, "x"], [1.1, 3.7]]), "regions.ell[1][1]: expected a finite number"),
    (_with("regions.closet", {"rect": [5, 0, 4, 1]}), "regions.closet.rect: expected x0 < x1 and y0 < y1"),
    (_with("regions.closet", {"rect": [5, 0, 4]}), "regions.closet.rect: expected [x0, y0, x1, y1]"),
    (_with("regions.closet", {"box": [5, 0, 6, 1]}), "regions.closet.box: unknown key"),
    (_with("regions.closet", {}), "regions.closet: expected exactly one of rect"),
    (_with("regions.closet", {"rect": [5.5, 3.5, 6.5, 4.5]}), "region 'closet' lies outside the floor"),
    (_with("floor", {"rect": [0, 0, 6, 4], "polygon": [[0, 0], [1, 0], [1, 1]]}), "floor: expected exactly one of"),
    (_with("floor_holes", [[[7, 1], [8, 1], [8, 2]]]), "floor_holes[0]: expected a hole inside the floor"),
    (_with("floor_holes", {"rect": [1, 1, 2, 2]}), "floor_holes: expected a list of polygons"),
    (_with("obstacles.0", {"name": "wall"}), "obstacles[0]: expected exactly one of rect"),
    (_with("obstacles.0.rect", [4.1, 0.0, 4.0, 1.78]), "obstacles[0].rect: expected x0 < x1"),
    (_with("obstacles.0.colour", "white"), "obstacles[0].colour: unknown key"),
    (_with("obstacles", {"rect": WALL}), "obstacles: expected a list of tables"),
    (_with("objects.1.w", -0.5), "objects[1].w: expected a number > 0, got -0.5"),
    (_with("objects.0.h", 0), "objects[0].h: expected a number > 0"),
    (_with("objects.0.x", "left"), "objects[0].x: expected a finite number"),
    (_with("objects.0.y", True), "objects[0].y: expected a finite number"),
    (_with("objects.0.y", None), "objects[0].y: missing"),
    (_with("objects.1.name", "a"), "objects[1].name: names another object already"),
    (_with("objects.0.name", 7), "objects[0].name: expected a non-empty string"),
    (_with("objects.0.colour", "red"), "objects[0].colour: unknown key"),
    (_with("objects.0.clean", "yes"), "objects[0].clean: expected true or false"),
    (_with("objects", []), "objects: expected a non-empty list"),
    ({**_with("objects.0.w", 0.2), "body": "carrier"}, "smaller than the robot base"),
    (_with("body", "wheels"), 'body: expected "arm" or "carrier", got \'wheels\''),
    (_with("objects.1", {"name": "b", "x": 2.4, "y": 2.7, "w": 0.4, "h": 0.4}), "objects 'a' and 'b' overlap at the"),
    (_with("objects.1.x", 4.05), "object 'b' at (4.05, 1.6) is off the free floor (in a wall or fixed furniture)"),
    (_with("objects.1.x", 5.9), "object 'b' at (5.9, 1.6) is off the free floor"),
    (_with("robot", [4.05, 1.0]), "the robot's base at (4.05, 1.0) is not on the free floor"),
    ({**_with("robot", [4.05, 1.0]), "body": "carrier"}, "the robot at (4.05, 1.0) is not on the free floor"),
    (_with("robot", [1.0]), "robot: expected [x, y]"),
    (_with("regions", [["ell"]]), "regions: expected a table"),
    (_with("goal.in.a", "pantry"), "goal.in.a: expected a region name (one of closet, ell), got 'pantry'"),
    (_with("goal.in.c", "ell"), "goal.in.c: expected an object name (one of a, b)"),
    (_with("goal.at.b", [0.7]), "goal.at.b: expected [x, y]"),
    (_with("goal.at.b", 0.7), "goal.at.b: expected [x, y]"),
    (_with("goal.clear", "ell"), "goal.clear: expected a list of region names"),
    (_with("goal.cooked", ["c"]), "goal.cooked[0]: expected an object name"),
    (_with("goal.wish", ["a"]), "goal.wish: unknown key"),
    ({**_with("goal", {}), "extra": 1}, "extra: unknown key"),
    (_with("goal", {}), "goal: is empty"),
    (_with("name", ""), "name: expected a non-empty string"),
    (_with("description", 3), "description: expected a string"),
])
def test_malformed_files_are_refused_naming_the_field(data: dict, says: str) -> None:
    with pytest.raises(InvalidProblem) as e:
        problem_from_dict(data, "closet.toml")
    message = str(e.value)
    assert message.startswith("closet.toml: ") and says in message and "\n" not in message, message


@pytest.mark.parametrize(("goal", "says"), [
    ({"in": {"a": "closet"}, "at": {"a": [0.7, 3.3]}}, "closet.toml: goal.in.a and goal.at.a: "),
    ({"clean": ["a"]}, "closet.toml: goal.clean: Clean(a) can never hold: a must be washed, and this kitchen has "
                       + "no region named 'sink'"),
    ({"at": {"a": [4.05, 1.0]}}, "closet.toml: goal.at.a: ObjLoc(a, 4.05, 1) can never hold: the pose is off"),
])
def test_goals_that_can_never_hold_are_refused_at_load_naming_the_fields(goal: dict, says: str) -> None:
    with pytest.raises(InconsistentGoal) as e:
        problem_from_dict(_with("goal", goal), "closet.toml")
    assert str(e.value).startswith(says), str(e.value)


def test_a_two_d_file_needs_its_kitchen_named(tmp_path: Path) -> None:
    f = tmp_path / "nameless.json"
    f.write_text(json.dumps(_with("name", "nameless")))
    with pytest.raises(InvalidProblem, match=r"^nameless.json: floor: unknown key"):
        load_problem(f)  # read as a 1-D file: the 2-D keys are unknown there


def test_demo_and_bench_run_the_file_in_its_kitchen(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["demo", "--problem-file", str(CLOSET), "--world", "kinematic"]) == 0
    out = capsys.readouterr().out
    assert "problem: closet (kitchen_2d)" in out and "ok   In(a, closet)" in out and "solved:" in out
    assert cli.main(["demo", "--problem-file", str(CLOSET), "--world", "kinematic", "--quiet",
                     "--nudge", "1:b:0.05"]) == 0  # the 2-D world's nudge, not the 1-D one's
    assert "solved:" in capsys.readouterr().out
    assert bench.main(["--problem-file", str(CLOSET), "--json"]) == 0
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines() if line.startswith("{")]
    assert [(r["problem"], r["domain"], r["solved"], r["primitive_steps"] > 0) for r in rows] == [
        ("closet", "kitchen_2d", True, True)]
    assert bench.main(["--problem-file", str(CLOSET), "--peer", "fast-downward"]) == 2
    assert "--domain kitchen_2d takes no --peer" in capsys.readouterr().err


def test_the_documented_example_parses_and_is_solved(tmp_path: Path) -> None:
    text = (ROOT / "hpn" / "problems" / "kitchen_2d_file.py").read_text(encoding="utf-8")
    lines = []
    for line in text.split("::\n\n")[1].splitlines():
        if line.strip() and not line.startswith("    "):
            break
        lines.append(line[4:])
    guide = (ROOT / "docs" / "guide" / "problem_files.md").read_text(encoding="utf-8")
    blocks = ["\n".join(lines), next(b for b in (t.split("```")[0] for t in guide.split("```toml")[1:]) if "kitchen_2d" in b)]
    for i, block in enumerate(blocks):
        f = tmp_path / f"example{i}.toml"
        f.write_text(block)
        p = load_problem(f)
        w = KinematicWorld(p.state)
        r = hpn(w, p.goal, p.domain())
        assert isinstance(p, Problem) and r.solved and p.goal.holds(w.observe())
