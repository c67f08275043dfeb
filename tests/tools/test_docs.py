"""The documentation site builds in strict mode (a broken reference or a page left out of the nav fails),
and the repository stands alone (no document cites files outside it)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_docs_build_strict(tmp_path: Path) -> None:
    out = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-d", str(tmp_path / "site")],
                         cwd=ROOT, capture_output=True, text=True, check=False)
    assert out.returncode == 0, out.stderr[-3000:]
    for page in ("guide/contracts", "guide/own_domain", "api/planner", "api/worlds"):
        assert (tmp_path / "site" / page / "index.html").stat().st_size > 2000


def test_nothing_cites_documents_outside_the_repository() -> None:
    files = [p for ext in ("py", "md", "toml", "ipynb", "yml") for p in ROOT.rglob(f"*.{ext}")
             if not any(part.startswith(".") or part in ("site", "build") for part in p.relative_to(ROOT).parts)]
    # Split so that this file does not cite them itself.
    bad = ("../" + "shared", "DESIGN" + " §", "DESIGN" + ".md", "STYLE" + ".md")
    hits = [f"{p.relative_to(ROOT)}: {b}" for p in files for b in bad if b in p.read_text(encoding="utf-8")]
    assert not hits
