"""The notebooks (stored without outputs) execute cleanly."""

from __future__ import annotations

from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

#: How many PNG pictures each notebook shows (a frame and the plan tree; the sweep plot).
PICTURES = {"01_quickstart": 2, "02_your_own_domain": 1, "03_hierarchy_vs_flat": 1, "04_kitchen_2d": 3}

NOTEBOOKS = sorted((Path(__file__).resolve().parents[2] / "notebooks").glob("*.ipynb"))


def test_the_four_notebooks_are_there() -> None:
    assert [p.stem for p in NOTEBOOKS] == ["01_quickstart", "02_your_own_domain", "03_hierarchy_vs_flat",
                                           "04_kitchen_2d"]


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_executes(path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # The kernel chooses its own backend (inline, as in Jupyter), whatever the test run uses.
    monkeypatch.delenv("MPLBACKEND", raising=False)
    nb = nbformat.read(path, as_version=4)
    assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code"), "stored with outputs"
    NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}).execute()
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
    assert not errors
    # The pictures each notebook promises come out as pictures, not as "<Figure size ...>" text.
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    images = sum("image/png" in o.get("data", {}) for o in outputs)
    assert images >= PICTURES[path.stem], f"{path.stem}: {images} images, expected {PICTURES[path.stem]}"
    assert not any("<Figure size" in o.get("data", {}).get("text/plain", "") and "image/png" not in o.get("data", {})
                   for o in outputs)
    if path.stem in ("01_quickstart", "04_kitchen_2d"):  # hpn.replay.movie's player, in either kitchen
        assert any('class="anim-controls"' in o.get("data", {}).get("text/html", "") for o in outputs), \
            "no inline animation"
    if path.stem == "04_kitchen_2d":
        assert any("<details" in o.get("data", {}).get("text/html", "") for o in outputs), "no interactive tree"


def test_the_own_domain_notebook_builds_its_domain_in_under_150_lines() -> None:
    nb = nbformat.read(NOTEBOOKS[1], as_version=4)
    code = [line for c in nb.cells if c.cell_type == "code" for line in c.source.splitlines() if line.strip()]
    assert len(code) < 150
    assert "FunctionWorld" in "\n".join(code) and "import dish_rack" not in "\n".join(code)
