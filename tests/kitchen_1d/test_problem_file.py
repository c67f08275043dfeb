"""Problem files (TOML / JSON): a user's own kitchen posed without Python, refused clearly when malformed."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from hpn import Goal, InconsistentGoal, InvalidProblem, bench, cli, hpn
from hpn.fluents.kitchen import Cooked
from hpn.kitchens import MAX_PROBLEM_BYTES, load_problem
from hpn.problems.kitchen_1d_file import problem_from_dict
from hpn.world.kitchen_1d.kinematic import KinematicWorld
from hpn.world.kitchen_1d.physics import PhysicsWorld

ROOT = Path(__file__).resolve().parents[2]
BREAKFAST = ROOT / "examples" / "kitchen_1d" / "breakfast.toml"

GOOD = {
    "counter": [0.0, 6.0],
    "regions": {"warehouse": [0.0, 1.5], "sink": [3.0, 3.8]},
    "objects": [{"name": "cup", "x": 0.2, "width": 0.4}, {"name": "plate", "x": 3.1, "width": 0.5}],
    "goal": {"clean": ["cup"], "in": {"cup": "warehouse"}, "clear": ["sink"]},
}


@pytest.mark.parametrize("world", ["kinematic", "physics"])
def test_the_example_file_is_solved_in_both_worlds(world: str) -> None:
    p = load_problem(BREAKFAST)
    assert p.name == "breakfast" and "Cook" not in [op.name for op in p.domain().operators]  # no stove
    w = KinematicWorld(p.state) if world == "kinematic" else PhysicsWorld(p.state)
    r = hpn(w, p.goal, p.domain())
    assert r.solved and p.goal.holds(w.observe())


def test_every_goal_key_becomes_its_fluent() -> None:
    from hpn import ClearX, In, ObjLoc, Overlaps
    from hpn.fluents.kitchen import Clean, Cooked

    data = {**GOOD, "regions": {**GOOD["regions"], "stove": [4.5, 5.2]},
            "goal": {"clean": ["cup"], "cooked": ["cup"], "in": {"cup": "warehouse"}, "at": {"plate": 5.4},
                     "clear": ["sink"], "out_of": {"plate": "sink"}}}
    p = problem_from_dict(data)
    cup, plate = p.state["cup"].obj, p.state["plate"].obj
    sink, wh = p.state.region("sink"), p.state.region("warehouse")
    assert p.goal.fluents == {Clean(cup), Cooked(cup), In(cup, wh), ObjLoc(plate, 5.4), ClearX(sink, frozenset()),
                              Overlaps(plate, sink, False)}


def test_json_and_toml_pose_the_same_problem(tmp_path: Path) -> None:
    f = tmp_path / "same.json"
    f.write_text(json.dumps(GOOD))
    a, b = load_problem(f), load_problem(BREAKFAST)
    assert a.state == b.state and a.goal == b.goal and a.name == "same"


def test_a_counter_with_neither_sink_nor_stove_can_still_be_tidied() -> None:
    data = {"counter": [0.0, 4.0], "regions": {"shelf": [3.0, 4.0]},
            "objects": [{"name": "a", "x": 0.1, "width": 0.4}, {"name": "b", "x": 1.0, "width": 0.4}],
            "goal": {"in": {"a": "shelf", "b": "shelf"}}}
    p = problem_from_dict(data)
    w = KinematicWorld(p.state)
    r = hpn(w, p.goal, p.domain())
    assert r.solved and p.goal.holds(w.observe())
    with pytest.raises(InconsistentGoal, match="^problem: goal.cooked: .* must be washed, and this kitchen has no "
                                               "region named 'sink'"):
        problem_from_dict({**data, "goal": {"cooked": ["a"]}})
    clean = {**data, "objects": [{**data["objects"][0], "clean": True}, data["objects"][1]], "goal": {"cooked": ["a"]}}
    with pytest.raises(InconsistentGoal, match="must be cooked, and this kitchen has no region named 'stove'"):
        problem_from_dict(clean)
    # Posed in Python instead, hpn() refuses it the same way before anything runs.
    p = problem_from_dict({**data, "goal": {"in": {"a": "shelf"}}})
    with pytest.raises(InconsistentGoal, match="no region named 'sink'"):
        hpn(KinematicWorld(p.state), Goal.of(Cooked(p.state["a"].obj)), p.domain())


def test_goals_that_can_never_hold_are_refused_at_load_naming_the_fields() -> None:
    with pytest.raises(InconsistentGoal, match=r"^my.toml: goal.in.cup and goal.at.cup: "):
        problem_from_dict(_with("goal.at", {"cup": 4.0}), "my.toml")
    with pytest.raises(InconsistentGoal, match=r"^my.toml: goal: cannot hold in this kitchen: "):
        problem_from_dict(_with("goal.at", {"plate": 5.8}), "my.toml")  # off the counter's end


def _with(path: str, value: object) -> dict:
    """GOOD with the value at a dotted path replaced (``...=None`` deletes it)."""
    data = json.loads(json.dumps(GOOD))
    *head, last = path.split(".")
    node: object = data
    for k in head:
        node = node[int(k)] if isinstance(node, list) else node[k]  # type: ignore[index]
    if value is None:
        del node[int(last) if isinstance(node, list) else last]  # type: ignore[arg-type]
    else:
        node[int(last) if isinstance(node, list) else last] = value  # type: ignore[index]
    return data


@pytest.mark.parametrize(("data", "field"), [
    (_with("counter", None), "counter: missing"),
    (_with("counter", [5.0, 1.0]), "counter: expected lo < hi"),
    (_with("counter", "wide"), "counter: expected [lo, hi]"),
    (_with("objects.0.width", -0.5), "objects[0].width: expected a number > 0"),
    (_with("objects.0.width", 0), "objects[0].width: expected a number > 0"),
    (_with("goal.out_of", {"cup": "pantry"}), "goal.out_of.cup: expected a region name"),
    (_with("objects.0.x", "left"), "objects[0].x: expected a finite number"),
    (_with("objects.1.name", "cup"), "objects[1].name: names another object already"),
    (_with("objects.0.colour", "red"), "objects[0].colour: unknown key"),
    (_with("objects.0.clean", 1), "objects[0].clean: expected true or false"),
    (_with("objects", []), "objects: expected a non-empty list"),
    (_with("regions.sink", [3.0]), "regions.sink: expected [lo, hi]"),
    (_with("goal.in.cup", "pantry"), "goal.in.cup: expected a region name"),
    (_with("goal.clean", ["mug"]), "goal.clean[0]: expected an object name"),
    (_with("goal.at", {"cup": "here"}), "goal.at.cup: expected a finite number"),
    (_with("goal.wish", ["cup"]), "goal.wish: unknown key"),
    ({**GOOD, "goal": {}}, "goal: is empty"),
    ({**GOOD, "extra": 1}, "extra: unknown key"),
    (_with("objects.1.x", 0.3), "overlap"),
    (_with("regions.sink", [5.0, 7.0]), "outside the counter"),
])
def test_malformed_files_are_refused_naming_the_field(data: dict, field: str) -> None:
    with pytest.raises(InvalidProblem) as e:
        problem_from_dict(data, "my.toml")
    assert str(e.value).startswith("my.toml: ") and field in str(e.value)


def test_unreadable_or_unparsable_files_are_refused(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("counter = [0.0, \n")
    with pytest.raises(InvalidProblem, match="bad.toml: not valid TOML"):
        load_problem(bad)
    with pytest.raises(InvalidProblem, match="ends in .toml or .json"):
        load_problem(tmp_path / "x.yaml")
    with pytest.raises(InvalidProblem, match="no such problem file"):
        load_problem(tmp_path / "missing.toml")
    with pytest.raises(InvalidProblem, match="holds a NUL character"):
        load_problem("a\x00.toml")  # os.open's ValueError, not an OSError


TOML = BREAKFAST.read_text(encoding="utf-8")
JSON = json.dumps(GOOD)


@pytest.mark.parametrize(("name", "content", "says"), [
    ("ff.toml", TOML.encode() + b"\xff", "not UTF-8 text (byte"),
    ("latin.toml", TOML.replace("breakfast", "caf\u00e9").encode("latin-1"), "not UTF-8 text"),
    ("utf16.toml", TOML.encode("utf-16"), "UTF-16 text"),
    ("utf16.json", JSON.encode("utf-16"), "UTF-16 text"),
    ("deep.json", b"[" * 100_000 + b"]" * 100_000, "nested too deeply"),
    ("deep.toml", b"a = " + b"[" * 100_000 + b"]" * 100_000, "nested too deeply"),
    ("inline.toml", b"a = " + b"{b = " * 5000 + b"1" + b"}" * 5000, "nested too deeply"),
    ("deep_value.json", JSON[:-1].encode() + b', "x": ' + b"[" * 900 + b"]" * 900 + b"}", "nested more than 32"),
    ("big.json", JSON.replace('"x": 0.2', '"x": 1' + "0" * 400).encode(), "objects[0].x: expected a finite number"),
    ("big.toml", TOML.replace("x = 0.2", "x = 1" + "0" * 400).encode(), "objects[0].x: expected a finite number"),
    ("bigger.json", JSON.replace('"x": 0.2', '"x": 1' + "0" * 5000).encode(), "4300 digits"),
    ("width.toml", TOML.replace("width = 0.4", "width = -1" + "0" * 400).encode(), "objects[0].width"),
    ("dup.json", JSON[:-1].encode() + b', "counter": [0.0, 9.0]}', "duplicate key 'counter'"),
    ("dup_inner.json", JSON.replace('"name": "cup"', '"name": "cup", "name": "mug"').encode(), "duplicate key 'name'"),
    ("surrogate.json", JSON.replace('"cup"', '"\\ud800"', 1).encode(), "objects[0].name: expected printable text"),
    ("region.json", JSON.replace('"sink"', '"\\udfff"', 1).encode(), "regions (a name): expected printable text"),
    ("title.json", JSON[:-1].encode() + b', "name": "a\\u0007"}', "name: expected printable text"),
    ("about.json", JSON[:-1].encode() + b', "description": "\\ud83d"}', "description: expected printable text"),
    ("empty.toml", b"", "the file is empty"),
    ("blank.json", b" \n\r\n", "the file is empty"),
    ("toml_named.json", TOML.encode(), "is it TOML?"),
    ("json_named.toml", JSON.encode(), "is it JSON?"),
])
def test_files_that_are_not_problem_text_are_refused_naming_the_file(tmp_path: Path, name: str, content: bytes,
                                                                     says: str) -> None:
    f = tmp_path / name
    f.write_bytes(content)
    with pytest.raises(InvalidProblem) as info:
        load_problem(f)
    message = str(info.value)
    assert name in message and says in message and "\n" not in message, message
    message.encode("utf-8")  # printable: no lone surrogate in the message itself


@pytest.mark.parametrize(("name", "content"), [
    ("bom.toml", b"\xef\xbb\xbf" + TOML.encode()),
    ("bom.json", b"\xef\xbb\xbf" + JSON.encode()),
    ("crlf.toml", TOML.replace("\n", "\r\n").encode()),
    ("crlf.json", json.dumps(GOOD, indent=2).replace("\n", "\r\n").encode()),
    ("UPPER.TOML", TOML.encode()),
    ("caf\u00e9.toml", TOML.replace("wash the cup", "lave la tasse \u00e0 caf\u00e9").encode()),
    ("lines.toml", TOML.replace('description = "', 'description = """line one\n\tline two ').replace(
        'must end clear"', 'must end clear"""').encode()),
])
def test_what_editors_write_is_accepted(tmp_path: Path, name: str, content: bytes) -> None:
    f = tmp_path / name
    f.write_bytes(content)
    assert load_problem(f).state.names == ("cup", "plate")


@pytest.mark.skipif(not hasattr(os, "mkfifo") or not Path("/dev/zero").exists(), reason="POSIX FIFOs, /dev/zero")
def test_only_regular_files_are_read(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    fifo, zero, folder = tmp_path / "fifo.toml", tmp_path / "zero.toml", tmp_path / "folder.toml"
    os.mkfifo(fifo)
    zero.symlink_to("/dev/zero")
    folder.mkdir()
    for f, kind in ((fifo, "a FIFO"), (zero, "a device"), (folder, "a folder")):
        with pytest.raises(InvalidProblem, match=f"not a regular file \\({kind}\\)"):
            load_problem(f)  # a FIFO with no writer would block for ever; /dev/zero never ends
    link = tmp_path / "link.toml"
    link.symlink_to(BREAKFAST)
    assert load_problem(link).name == "breakfast"  # a link to a regular file is read
    for argv, rc in ((["demo", "--problem-file", str(fifo)], cli.main), (["--problem-file", str(zero)], bench.main)):
        assert rc(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "not a regular file" in err, err


def test_a_problem_file_over_the_cap_is_refused(tmp_path: Path) -> None:
    f = tmp_path / "padded.toml"
    f.write_text(TOML + "#" * MAX_PROBLEM_BYTES)
    with pytest.raises(InvalidProblem, match="larger than 1 MiB, the most a problem file may hold"):
        load_problem(f)


def test_a_lone_surrogate_passed_from_python_is_refused_too() -> None:
    data = json.loads(JSON)
    data["objects"][1]["name"] = "\udc80"
    with pytest.raises(InvalidProblem, match="objects\\[1\\].name: expected printable text"):
        problem_from_dict(data, "my.toml")
    data = json.loads(JSON)
    data["counter"] = [0.0, 10**400]
    with pytest.raises(InvalidProblem, match="counter\\[1\\]: .* an integer of about 401 digits"):
        problem_from_dict(data, "my.toml")


def test_demo_and_bench_take_the_problem_the_same_ways(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["demo", "--problem-file", str(BREAKFAST), "--world", "kinematic", "--quiet"]) == 0
    assert cli.main(["demo", "--problem", "wash", "--world", "kinematic", "--quiet"]) == 0
    assert cli.main(["demo", "wash", "--world", "kinematic", "--quiet"]) == 0
    assert bench.main(["--problem-file", str(BREAKFAST), "--json"]) == 0
    assert bench.main(["wash", "--json"]) == 0
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines() if line.startswith("{")]
    assert [(r["problem"], r["solved"]) for r in rows] == [("breakfast", True), ("wash", True)]
    for argv in (["demo", "--problem-file", str(BREAKFAST), "--objects", "3"], ["demo", "wash", "--problem", "cook"],
                 ["demo", "--problem", "nope"], ["demo", "--problem-file", "missing.toml"]):
        assert cli.main(argv) == 2
    for argv in (["--problem-file", str(BREAKFAST), "--cook", "2"], ["wash", "--problem", "cook"], ["--problem", "x"]):
        assert bench.main(argv) == 2
    err = capsys.readouterr().err
    assert "given twice" in err and "poses the whole problem" in err and "unknown kitchen_1d problem 'nope'" in err


def test_every_command_line_option_has_help_text() -> None:
    demo = cli.parser()._subparsers._group_actions[0].choices["demo"]  # type: ignore[union-attr]
    for ap in (bench._parser(), demo):
        missing = [a.dest for a in ap._actions if not a.help and a.dest != "help"]
        assert not missing, f"{ap.prog}: no help for {missing}"


def test_hpn_command_runs_a_problem_file() -> None:
    out = subprocess.run([sys.executable, "-m", "hpn", "--problem-file", str(BREAKFAST), "--world", "kinematic",
                          "--quiet"], capture_output=True, text=True, check=False)
    assert out.returncode == 0 and "solved" in out.stdout


@pytest.mark.parametrize("source", ["docs/guide/problem_files.md", "hpn/problems/kitchen_1d_file.py"])
def test_the_documented_example_parses_and_is_solved(source: str, tmp_path: Path) -> None:
    text = (ROOT / source).read_text(encoding="utf-8")
    if source.endswith(".md"):
        block = text.split("```toml")[1].split("```")[0]
    else:  # the docstring's literal block: the indented lines after "::"
        lines = []
        for line in text.split("::\n\n")[1].splitlines():
            if line.strip() and not line.startswith("    "):
                break
            lines.append(line[4:])
        block = "\n".join(lines)
    f = tmp_path / "example.toml"
    f.write_text(block)
    p = load_problem(f)
    w = KinematicWorld(p.state)
    r = hpn(w, p.goal, p.domain())
    assert r.solved and p.goal.holds(w.observe())
