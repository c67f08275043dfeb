"""The scripted demos run end to end in physics and write their movie and tree."""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples" / "kitchen_1d"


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
