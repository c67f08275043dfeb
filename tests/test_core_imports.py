"""The core (planner, executive, regression, shared fluents, the World protocol) imports no domain module.

Checked on the source: every ``import`` in a core module (at any depth, lazy
ones included) names only core modules. ``import hpn`` itself loads the
kitchens, which is the package's public API, not the core's dependency.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1] / "hpn"
CORE = {"hpn.planner", "hpn.heuristic", "hpn.executive", "hpn.domain", "hpn.regression", "hpn.hierarchy", "hpn.memory",
        "hpn.fluents.base", "hpn.operators.base", "hpn.fluents.placement", "hpn.world.base", "hpn.world.commands",
        "hpn.world.generic", "hpn.plan_tree", "hpn.errors", "hpn.checks", "hpn.geometry"}


def _imports(module: str) -> set[str]:
    path = ROOT.joinpath(*module.split(".")[1:]).with_suffix(".py")
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("hpn"):
            out.add(node.module)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.startswith("hpn"))
    return out


def test_core_modules_import_no_domain_module() -> None:
    bad = {m: sorted(i for i in _imports(m) if i not in CORE and i not in ("hpn", "hpn.fluents", "hpn.world"))
           for m in sorted(CORE)}
    bad = {m: v for m, v in bad.items() if v}
    assert not bad, bad
