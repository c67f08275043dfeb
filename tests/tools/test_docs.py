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


def _documented_parameters(doc: str) -> list[str]:
    """The entry names of a numpydoc ``Parameters`` section (lines ``name:`` at the section's indent)."""
    lines = doc.splitlines()
    try:
        start = next(i for i, line in enumerate(lines) if line.strip() == "Parameters"
                     and i + 1 < len(lines) and set(lines[i + 1].strip()) == {"-"})
    except StopIteration:
        return []
    indent = len(lines[start]) - len(lines[start].lstrip())
    names = []
    for line in lines[start + 2:]:
        if line.strip() and len(line) - len(line.lstrip()) <= indent and not line.rstrip().endswith(":"):
            break  # the next section, or the end of this one
        if line.strip().endswith(":") and len(line) - len(line.lstrip()) == indent:
            names.append(line.strip()[:-1])
    return names


def test_every_documented_parameter_is_one_field_so_the_api_pages_show_its_own_default() -> None:
    """A numpydoc entry naming several fields ("a, b:") is rendered with the first one's default only."""
    import dataclasses
    import importlib
    import pkgutil

    import hpn

    wrong = []
    for info in pkgutil.walk_packages(hpn.__path__, "hpn."):
        if info.name.endswith("__main__"):
            continue
        module = importlib.import_module(info.name)
        for obj in vars(module).values():
            if not (isinstance(obj, type) and dataclasses.is_dataclass(obj) and obj.__module__ == info.name):
                continue
            fields = {f.name for f in dataclasses.fields(obj)}
            for name in _documented_parameters(obj.__doc__ or ""):
                if name not in fields:
                    wrong.append(f"{info.name}.{obj.__name__}: {name!r}")
    assert not wrong, wrong
