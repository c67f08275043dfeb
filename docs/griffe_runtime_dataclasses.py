"""A griffe extension for the API pages: constructors of dataclasses that static analysis does not see.

Griffe recognises a dataclass by its ``@dataclass`` decorator. The fluents are
made dataclasses by ``@hpn.fluent_class`` (a ``dataclass_transform``), so their
pages showed no constructor. For every class that is a dataclass at run time
and has no ``__init__`` in the static tree, this adds one built from the
runtime signature (names, annotations as written, defaults as their repr).
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
from typing import Any

import griffe


class RuntimeDataclasses(griffe.Extension):
    """Give runtime dataclasses that griffe missed their ``__init__`` (so ``merge_init_into_class`` shows it)."""

    def on_package(self, *, pkg: griffe.Module, **kwargs: Any) -> None:
        self._visit(pkg)

    def _visit(self, node: griffe.Module | griffe.Class) -> None:
        for member in list(node.members.values()):
            if member.is_alias:
                continue
            if member.is_class:
                self._add_init(member)  # type: ignore[arg-type]
            if member.is_module or member.is_class:
                self._visit(member)  # type: ignore[arg-type]

    def _add_init(self, cls: griffe.Class) -> None:
        if "__init__" in cls.members:
            return
        try:
            runtime = importlib.import_module(cls.module.path)
            for part in cls.path[len(cls.module.path) + 1:].split("."):
                runtime = getattr(runtime, part)
        except (ImportError, AttributeError):
            return
        if not (isinstance(runtime, type) and dataclasses.is_dataclass(runtime)):
            return
        factories = {f.name: f.default_factory for f in dataclasses.fields(runtime)
                     if f.default_factory is not dataclasses.MISSING}
        params = [griffe.Parameter("self", kind=griffe.ParameterKind.positional_or_keyword)]
        for p in inspect.signature(runtime).parameters.values():
            if p.name in factories:  # shown as the call that makes it (``Faults()``; ``[]`` for a container)
                made = factories[p.name]
                default = repr(made()) if made in (list, dict, set, tuple) else f"{made.__qualname__}()"
            else:
                default = None if p.default is inspect.Parameter.empty else repr(p.default)
            annotation = cls.members[p.name].annotation if p.name in cls.members else None  # type: ignore[union-attr]
            params.append(griffe.Parameter(p.name, annotation=annotation, default=default,
                                           kind=griffe.ParameterKind.positional_or_keyword))
        cls.labels.add("dataclass")
        cls.set_member("__init__", griffe.Function("__init__", parent=cls, parameters=griffe.Parameters(*params),
                                                   returns="None"))
