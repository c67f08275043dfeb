"""The scripted demos run end to end in physics and write their movie and tree."""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "kitchen_1d"


@pytest.mark.slow
@pytest.mark.parametrize("name", ["wash", "cook_cluttered", "recovery"])
def test_demo_runs_and_writes_its_pictures(name: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    sys.path.insert(0, str(EXAMPLES))
    try:
        module = importlib.import_module(name)
        assert module.main(str(tmp_path), max_frames=20)
    finally:
        sys.path.remove(str(EXAMPLES))
    assert (tmp_path / f"{name}.gif").stat().st_size > 0
    assert (tmp_path / f"{name}_tree.png").stat().st_size > 0
    out = capsys.readouterr().out
    assert "[0] plan" in out
    if name == "recovery":
        assert "replan" in out and "left the envelope" in out


EXAMPLES_2D = EXAMPLES.parent / "kitchen_2d"


def _load(path: Path) -> object:
    """Import a 2-D example by path, under a name of its own (the 1-D examples have the same names)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(f"kitchen_2d_{path.stem}", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
@pytest.mark.parametrize("name", ["swap", "wash", "wash_all", "clean_house", "clean_and_tidy"])
def test_2d_demo_solves_its_icra_problem_in_physics(name: str, tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    sys.path.insert(0, str(EXAMPLES_2D))
    try:
        script = _load(EXAMPLES_2D / f"{name}.py")
        common = _load(EXAMPLES_2D / "_common_2d.py")
        assert callable(getattr(script, "main"))  # the script is there and names its problem
        assert common.solve(name, tmp_path if name == "swap" else None, max_frames=6)  # type: ignore[attr-defined]
    finally:
        sys.path.remove(str(EXAMPLES_2D))
    out = capsys.readouterr().out
    assert "[0] plan" in out and f"problem: {name}" in out and "\nsolved:" in out and "ICRA 2011 paper:" in out
    if name == "swap":
        assert (tmp_path / "swap.gif").stat().st_size > 0 and (tmp_path / "swap_tree.png").stat().st_size > 0


def test_icra_table_script_runs(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(sys, "argv", ["icra_problems.py", "swap", "wash"])
    _load(EXAMPLES_2D / "icra_problems.py").main()  # type: ignore[attr-defined]
    out = capsys.readouterr().out
    assert "22 / 4 / 8" in out and "14 / 4 / 13" in out
