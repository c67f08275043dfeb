"""What ``import hpn`` loads: no simulator, no graph library, no plotting, no numpy (each is loaded on use)."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import hpn as H


def _python(code: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True,
                          timeout=120)


def test_import_hpn_loads_neither_pymunk_nor_networkx_nor_matplotlib() -> None:
    r = _python("""
        import sys
        import hpn
        assert 'pymunk' not in sys.modules
        heavy = [m for m in ("pymunk", "networkx", "matplotlib", "numpy", "PIL", "tqdm") if m in sys.modules]
        assert not heavy, heavy
    """)
    assert r.returncode == 0, r.stderr


def test_all_lists_every_public_name_sorted_and_each_kitchen_loads_on_use() -> None:
    """``hpn.__all__`` is the core's public names, sorted; nothing public is left out of it."""
    public = {n for n, v in vars(H).items() if not n.startswith("_") and not isinstance(v, type(sys))}
    assert set(H.__all__) == public, (sorted(public - set(H.__all__)), sorted(set(H.__all__) - public))
    assert list(H.__all__) == sorted(H.__all__)
    r = _python("""
        import sys
        import hpn
        from hpn.world.kitchen_1d.physics import PhysicsWorld
        assert 'pymunk' in sys.modules
        from hpn.problems import kitchen_1d
        assert kitchen_1d.make('wash').name == 'wash'
    """)
    assert r.returncode == 0, r.stderr


def test_frames_load_with_pymunk_blocked(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """Both kitchens' traces load, and are checked, by the one reader without pymunk."""
    from hpn.world.kitchen_2d.state import Body, Frame

    frames = [H.Frame(0.5, 1, "PickPlace(obj=a)@1", (H.BodyPose("a", 1.25, 0.125, 0.0, 0.5, 0.25, True, False),),
                      (1.25, 0.2), "a")]
    H.save_frames(tmp_path / "trace.json", frames, {"problem": "wash"})
    frames_2d = [Frame(0.5, 1, "Carry(a)@1", (Body("a", 1.0, 1.0, 0.5, 0.5, 0.0, True, False),), (1.0, 1.0), "a")]
    H.save_frames(tmp_path / "trace_2d.json", frames_2d, {"problem": "swap"})
    bad = json.loads((tmp_path / "trace_2d.json").read_text())
    bad["frames"].append({**bad["frames"][0], "t": 0.25})
    (tmp_path / "bad_2d.json").write_text(json.dumps(bad))
    r = _python(f"""
        import sys
        sys.modules['pymunk'] = None  # any 'import pymunk' now raises ImportError
        import hpn
        from hpn.world.kitchen_2d.state import Frame
        frames, meta = hpn.load_frames({str(tmp_path / "trace.json")!r})
        assert meta == {{'problem': 'wash'}}, meta
        assert frames[0].bodies[0].name == 'a' and frames[0].held == 'a', frames
        frames_2d, meta = hpn.load_frames({str(tmp_path / "trace_2d.json")!r}, Frame)
        assert meta == {{'problem': 'swap'}} and frames_2d[0].robot == (1.0, 1.0), frames_2d
        try:
            hpn.load_frames({str(tmp_path / "bad_2d.json")!r}, Frame)
        except hpn.InvalidTrace as e:
            assert 'frames[1].t: time goes backwards' in str(e), e
        else:
            raise AssertionError('a 2-D trace going back in time loaded')
        print(len(frames), len(frames_2d))
    """)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "1 1"


def test_unknown_attribute_is_an_attribute_error() -> None:
    import pytest

    with pytest.raises(AttributeError, match="no attribute 'Nonexistent'"):
        H.Nonexistent  # noqa: B018


def test_plan_tree_graph_still_builds() -> None:
    """networkx is imported inside ``to_networkx``: the graph must still come out."""
    from hpn.problems import kitchen_1d
    from hpn.world.kitchen_1d.kinematic import KinematicWorld

    p = kitchen_1d.make("wash", seed=0)
    r = H.hpn(KinematicWorld(p.state), p.goal, p.domain())
    g = r.tree.to_networkx()
    assert g.number_of_nodes() == len(r.tree) + sum(len(x.steps) for x in r.tree.records)


def test_the_package_doctests_are_part_of_the_suite() -> None:
    """pyproject's pytest options collect the docstring examples of hpn/ (and never hpn/__main__.py)."""
    import pathlib

    root = pathlib.Path(__file__).resolve().parents[2]
    r = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "-p", "no:cacheprovider"],
                       capture_output=True, text=True, cwd=root, timeout=300)
    ids = r.stdout.splitlines()
    for doctest in ("hpn/__init__.py::hpn", "hpn/planner.py::hpn.planner.plan",
                    "hpn/world/kitchen_1d/physics.py::hpn.world.kitchen_1d.physics.PhysicsWorld"):
        assert doctest in ids, (doctest, r.stdout[-2000:], r.stderr[-2000:])
    assert not any("__main__" in i for i in ids)
