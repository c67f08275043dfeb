"""The core imports no kitchen and no tool: checked by folder, on the source, for every import form.

A module belongs to a kitchen when a part of its path says so (``kitchen``,
``kitchen_1d``, ``kitchen_2d``, ``kitchens``, e.g. ``hpn/world/kitchen_1d/physics.py``,
``hpn/fluents/kitchen.py``); the tools are the command line, the benchmark
and the run sequence. Everything else under ``hpn/`` is the core, and every
``import``, ``from ... import``, relative import, ``importlib.import_module``,
``__import__`` call and dotted module name in a string (a lazy-import table)
in it, at any depth, must name a core module.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2] / "hpn"
TOOLS = {"hpn.cli", "hpn.__main__", "hpn.arguments", "hpn.run", "hpn.bench"}


def _name(path: Path) -> str:
    parts = path.relative_to(ROOT.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_name(p): p for p in sorted(ROOT.rglob("*.py"))}


def is_kitchen(module: str) -> bool:
    return any("kitchen" in part for part in module.split(".")[1:])


def is_tool(module: str) -> bool:
    return any(module == t or module.startswith(t + ".") for t in TOOLS)


CORE = sorted(m for m in MODULES if not is_kitchen(m) and not is_tool(m))


def _resolve(module: str, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    base = module.split(".")
    if not MODULES[module].name == "__init__.py":
        base = base[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def imports(module: str) -> set[str]:
    """Every hpn module that ``module`` names, in any import form."""
    tree = ast.parse(MODULES[module].read_text(encoding="utf-8"))
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            target = _resolve(module, node)
            out.add(target)
            out.update(f"{target}.{a.name}" for a in node.names if f"{target}.{a.name}" in MODULES)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) and node.value.startswith("hpn."):
            head = node.value.split(":")[0].split()[0] if node.value.split() else ""
            if head in MODULES:
                out.add(head)
    return {m for m in out if m == "hpn" or m.startswith("hpn.")}


def test_the_rule_sorts_the_tree_as_the_tree_says() -> None:
    assert "hpn.planner" in CORE and "hpn.fluents.placement" in CORE and "hpn.world.base" in CORE
    for kitchen in ("hpn.world.kitchen_1d.physics", "hpn.fluents.kitchen", "hpn.operators.kitchen_2d",
                    "hpn.problems.kitchen_1d", "hpn.kitchens"):
        assert kitchen in MODULES and kitchen not in CORE, kitchen
    assert "hpn.bench.sweep" not in CORE and "hpn.cli" not in CORE


@pytest.mark.parametrize("module", CORE)
def test_a_core_module_imports_only_the_core(module: str) -> None:
    bad = sorted(m for m in imports(module) if m != "hpn" and (is_kitchen(m) or is_tool(m)))
    assert not bad, f"{module} imports {bad}"


def test_every_import_form_is_seen(tmp_path: Path) -> None:
    """The checker itself: each form of importing a kitchen is caught (the hole a module __getattr__ left)."""
    forms = ["from hpn.world.kitchen_1d import kinematic", "import hpn.world.kitchen_1d.kinematic",
             "from .kitchen_1d import kinematic",
             "def __getattr__(name):\n    from hpn.world.kitchen_1d.kinematic import KinematicWorld\n",
             "import importlib\nm = importlib.import_module('hpn.world.kitchen_1d.kinematic')",
             "LAZY = {'KinematicWorld': 'hpn.world.kitchen_1d.kinematic'}"]
    path = ROOT / "world" / "base.py"
    for src in forms:
        MODULES["hpn.world.probe"] = tmp_path / "probe.py"
        (tmp_path / "probe.py").write_text(src)
        try:
            found = imports("hpn.world.probe")
        finally:
            del MODULES["hpn.world.probe"]
        assert any(is_kitchen(m) for m in found), (src, found)
    assert path.exists()
