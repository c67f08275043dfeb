"""The documentation site builds in strict mode (a broken reference or a page left out of the nav fails),
and the repository stands alone (no document cites files outside it)."""

from __future__ import annotations

import ast
import dataclasses
import html
import importlib
import inspect
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

import hpn

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The documentation site, built once in strict mode."""
    out_dir = tmp_path_factory.mktemp("docs") / "site"
    out = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-d", str(out_dir)],
                         cwd=ROOT, capture_output=True, text=True, check=False)
    assert out.returncode == 0, out.stderr[-3000:]
    return out_dir


@pytest.mark.slow
def test_docs_build_strict(site: Path) -> None:
    for page in ("guide/contracts", "guide/own_domain", "api/planner", "api/worlds"):
        assert (site / page / "index.html").stat().st_size > 2000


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


# --- Defaults the documentation quotes, against the code ------------------------------------------------------

GUIDE = ROOT / "docs" / "guide"


def _api_modules() -> list[str]:
    """The modules the API pages render (their ``::: module`` lines)."""
    return [line.split()[1] for page in sorted((ROOT / "docs" / "api").glob("*.md"))
            for line in page.read_text(encoding="utf-8").splitlines() if line.startswith(":::")]


def _public_objects() -> list[tuple[str, Any, Any]]:
    """(qualified name, object, owner class or None) of every public class, function and method the API pages show."""
    out: list[tuple[str, Any, Any]] = []
    for name in _api_modules():
        module = importlib.import_module(name)
        for attr, obj in vars(module).items():
            if attr.startswith("_") or getattr(obj, "__module__", None) != name:
                continue
            if inspect.isfunction(obj):
                out.append((f"{name}.{attr}", obj, None))
            elif isinstance(obj, type):
                out.append((f"{name}.{attr}", obj, None))
                for m, member in vars(obj).items():
                    fn = member.__func__ if isinstance(member, (staticmethod, classmethod)) else member
                    if not m.startswith("_") and inspect.isfunction(fn):
                        out.append((f"{name}.{attr}.{m}", fn, obj))
    return out


#: The numpydoc sections whose entries name parameters, fields or class attributes.
_SECTIONS = ("Parameters", "Attributes", "Class attributes")


def _entries(doc: str) -> dict[str, str]:
    """The entries of the numpydoc sections :data:`_SECTIONS` of ``doc``: name -> description (one line)."""
    lines = inspect.cleandoc(doc).splitlines()
    out: dict[str, str] = {}
    for i, line in enumerate(lines):
        if line.strip() not in _SECTIONS or i + 1 >= len(lines) or set(lines[i + 1].strip()) != {"-"}:
            continue
        current = None
        for text in lines[i + 2:]:
            if text and not text[0].isspace():
                if not text.rstrip().endswith(":"):
                    break  # the next section's title
                current = text.strip()[:-1]
                out[current] = ""
            elif current is not None:
                out[current] += " " + text.strip()
    return out


#: How a description states a default: "(default X)", "(default: X)", "X (the default)", "(X, the default",
#: "X, the default,", "defaults to X", "by default (N things)".
_CLAIMS = (
    re.compile(r"\(default:?\s+(?P<v>[^)]+?)\)"),
    re.compile(r"(?P<v>``[^`]+``|[\w.\"']+) \(the default\)"),
    re.compile(r"(?P<v>``[^`]+``|[\w.\"']+), the default\b"),
    re.compile(r"\bdefaults to (?P<v>``[^`]+``|[\w.\"']+)"),
    re.compile(r"\bby default \((?P<v>[\d.]+) (?P<what>\w+)\)"),
)
_NOTHING = object()


def _claims(text: str) -> list[tuple[str, str | None]]:
    """The values ``text`` says are a default, as written (and the unit of a "by default (N things)")."""
    out = []
    for pattern in _CLAIMS:
        for m in pattern.finditer(text):
            out.append((m.group("v").strip("`").rstrip(".,;:"), m.groupdict().get("what")))
    return out


def _value(text: str) -> Any:
    """A claimed default as a Python value: a literal, else the bare word (``kitchen_1d``); _NOTHING if neither."""
    text = text.split(":")[0].strip().strip("`")  # "None: any type" -> None
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return text if text.isidentifier() else _NOTHING


def _agrees(claimed: Any, what: str | None, actual: Any) -> bool:
    if what is not None:  # "by default (300 expansions)": a number among the default config's fields
        fields = dataclasses.fields(actual) if dataclasses.is_dataclass(actual) else ()
        return any(getattr(actual, f.name) == claimed for f in fields) or actual == claimed
    if isinstance(actual, str) or claimed is None or isinstance(claimed, (bool, int, float)):
        return type(claimed) is type(actual) and claimed == actual or (
            isinstance(claimed, (int, float)) and not isinstance(claimed, bool)
            and isinstance(actual, (int, float)) and not isinstance(actual, bool) and claimed == actual)
    return claimed == actual


def _default_of(obj: Any, name: str) -> Any:
    """The code's default of parameter (or field, or class attribute) ``name`` of ``obj``; _NOTHING if none."""
    if isinstance(obj, type) and dataclasses.is_dataclass(obj):
        for f in dataclasses.fields(obj):
            if f.name == name:
                if f.default is not dataclasses.MISSING:
                    return f.default
                return f.default_factory() if f.default_factory is not dataclasses.MISSING else _NOTHING
    if isinstance(obj, type) and name in vars(obj) and not callable(vars(obj)[name]) and not isinstance(
            vars(obj)[name], property):
        return vars(obj)[name]
    try:
        p = inspect.signature(obj).parameters.get(name)
    except (TypeError, ValueError):
        return _NOTHING
    return _NOTHING if p is None or p.default is inspect.Parameter.empty else p.default


def test_defaults_stated_in_numpydoc_entries_are_the_codes() -> None:
    """Every "(default X)", "X (the default)" ... in a Parameters entry of a public class or function."""
    checked, wrong = 0, []
    for qualname, obj, _ in _public_objects():
        for name, text in _entries(obj.__doc__ or "").items():
            actual = _default_of(obj, name)
            for claim, what in _claims(text):
                claimed = _value(claim)
                if claimed is _NOTHING or actual is _NOTHING:
                    continue  # a default described in words ("every core"), or a parameter without one
                checked += 1
                if not _agrees(claimed, what, actual):
                    wrong.append(f"{qualname}: {name}: documented default {claim!r}, code has {actual!r}")
    assert not wrong, wrong
    assert checked >= 4  # PlannerConfig.heuristic, HPNConfig.fallback, Operator.touches, Fluent.rivals at least


def _signature_quotes(text: str, code: str) -> list[str]:
    """Inline-code spans of ``text`` (delimited by ``code``) that look like calls: ``Name(...)``."""
    q = re.escape(code)
    return re.findall(q + r"([A-Za-z_][\w.]*\([^`]*\))" + q, text)


def _resolve(dotted: str, names: dict[str, Any]) -> Any:
    head, *rest = dotted.split(".")
    obj = names.get(head)
    for part in rest:
        obj = getattr(obj, part, None)
    return obj


def _check_quote(quote: str, names: dict[str, Any]) -> tuple[bool, str | None]:
    """Whether ``quote`` is a signature quote of a public callable, and what is wrong with it (None: nothing).

    A signature quote names parameters (``Choose(name, generator, limit=6, level=0)``): its positional
    arguments are the callable's first parameter names, in order, and its keywords, parameters with
    the default shown (a literal: an expression such as ``Levels()`` is not compared). A quote may leave
    out parameters that have defaults. A usage example (``Levels(flat=True)``, ``hpn(w, goal, d)``) is
    not a signature quote.
    """
    try:
        call = ast.parse(quote, mode="eval").body
    except SyntaxError:
        return False, None
    if not isinstance(call, ast.Call):
        return False, None
    target = _resolve(ast.unparse(call.func), names)
    if target is None or not callable(target):
        return False, None
    try:
        params = [p for p in inspect.signature(target).parameters.values() if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
    except (TypeError, ValueError):
        return False, None
    if isinstance(target, type) and params and params[0].name == "self":
        params = params[1:]
    bare = [a.id for a in call.args if isinstance(a, ast.Name)]
    if not bare or len(bare) != len(call.args) or bare != [p.name for p in params[:len(bare)]]:
        return False, None
    problems = []
    by_name = {p.name: p for p in params}
    for k in call.keywords:
        p = by_name.get(k.arg or "")
        if p is None:
            problems.append(f"no parameter {k.arg!r}")
            continue
        try:
            claimed = ast.literal_eval(k.value)
        except ValueError:
            continue  # an expression (``levels=Levels()``): shown as written
        actual = _default_of(target, p.name)  # a dataclass field's factory is called
        if actual is _NOTHING:
            problems.append(f"{k.arg} has no default (shown as {claimed!r})")
        elif not _agrees(claimed, None, actual):
            problems.append(f"{k.arg}={claimed!r}, code has {actual!r}")
    shown = bare + [k.arg for k in call.keywords]
    if not problems and len(shown) == len(params) and shown != [p.name for p in params]:
        problems.append(f"parameters in the order {shown}, code has {[p.name for p in params]}")
    return True, "; ".join(problems) or None


def _names() -> dict[str, Any]:
    """Public names a quote may use: the package's, then every API module's (first one wins)."""
    names: dict[str, Any] = {k: v for k, v in vars(hpn).items() if not k.startswith("_")}
    for qualname, obj, owner in _public_objects():
        if owner is None:
            names.setdefault(qualname.rsplit(".", 1)[1], obj)
    return names


def test_signatures_quoted_in_the_guide_and_docstrings_match_the_code() -> None:
    """``Operator(name, target, choose=(), ...)`` in a guide page or a docstring: names, order and defaults."""
    names = _names()
    sources = [(str(p.relative_to(ROOT)), p.read_text(encoding="utf-8"), "`") for p in sorted(GUIDE.glob("*.md"))]
    sources += [(q, obj.__doc__ or "", "``") for q, obj, _ in _public_objects()]
    checked, wrong = 0, []
    for where, text, code in sources:
        for quote in _signature_quotes(text, code):
            is_signature, problem = _check_quote(quote, names)
            checked += is_signature
            if problem:
                wrong.append(f"{where}: {quote}: {problem}")
    assert not wrong, wrong
    assert checked >= 3  # Operator(...), Choose(...), Pre(...) in the contracts page at least


def _guide_tables() -> list[tuple[str, str, str, str]]:
    """(page, section heading, first cell, rest of the row) of every table row of the guide pages."""
    rows = []
    for page in sorted(GUIDE.glob("*.md")):
        heading = ""
        for line in page.read_text(encoding="utf-8").splitlines():
            if line.startswith("#"):
                heading = line.lstrip("#").strip()
            elif line.startswith("|") and not set(line) <= set("|-: "):
                cells = [c.strip() for c in line.strip().strip("|").split("|")]
                rows.append((page.name, heading, cells[0], " | ".join(cells[1:])))
    return rows


def test_defaults_stated_in_guide_tables_are_the_codes() -> None:
    """A table row ``| `member` | ... (default X) |`` under a heading naming a public class ("Fluents"):
    the class's attribute or property ``member`` (on the base class) has that value."""
    names = _names()
    checked, wrong = 0, []
    for page, heading, first, rest in _guide_tables():
        claims = _claims(rest)
        member = re.match(r"`(\w+)", first)
        owner = names.get(heading.rstrip("s")) if heading else None
        if not claims or member is None or not isinstance(owner, type):
            continue
        attr = inspect.getattr_static(owner, member.group(1), _NOTHING)
        if isinstance(attr, property):
            actual = attr.fget(object.__new__(owner)) if owner is not None else _NOTHING  # the base's answer
        elif inspect.isfunction(attr):
            continue  # a method's default behaviour: see the test below for the one the contracts page states
        else:
            actual = attr
        for claim, what in claims:
            claimed = _value(claim)
            if claimed is _NOTHING or actual is _NOTHING:
                continue
            checked += 1
            if not _agrees(claimed, what, actual):
                wrong.append(f"{page}, {heading}: {first}: documented default {claim!r}, code has {actual!r}")
    assert not wrong, wrong
    assert checked >= 2  # Fluent.subject and Fluent.rivals


def test_the_contracts_pages_default_violations_is_the_codes() -> None:
    """"violations(state) -> int | the heuristic's count when false (default 1)": a false fluent counts 1."""
    row = next(rest for _, heading, first, rest in _guide_tables() if heading == "Fluents"
               and first.startswith("`violations"))
    (claim, _), = _claims(row)

    @hpn.fluent_class
    class Never(hpn.Fluent):
        def holds(self, state: Any) -> bool:
            return False

    assert Never().violations(None) == _value(claim)


@pytest.mark.slow
def test_every_public_dataclass_shows_its_constructor(site: Path) -> None:
    """The API pages show each public dataclass as ``Name(field=default, ...)``, every init field in order."""
    missing = []
    for qualname, obj, owner in _public_objects():
        if owner is not None or not (isinstance(obj, type) and dataclasses.is_dataclass(obj)):
            continue
        fields = [f for f in dataclasses.fields(obj) if f.init]
        page = next(p for p in (site / "api").rglob("index.html") if f'id="{qualname}"' in p.read_text(encoding="utf-8"))
        text = page.read_text(encoding="utf-8")
        start = text.index(f'id="{qualname}"')
        heading = html.unescape(re.sub(r"<[^>]+>", "", text[start:text.index("</h", start)].split(">", 1)[1])).strip()
        shown = re.fullmatch(rf"{obj.__name__}\((.*)\)\s*dataclass", " ".join(heading.split()))
        if shown is None:
            missing.append(f"{qualname}: heading {heading[:80]!r}")
            continue
        call = ast.parse(f"f({shown.group(1)})", mode="eval").body
        assert isinstance(call, ast.Call)
        names = [a.id for a in call.args if isinstance(a, ast.Name)] + [k.arg for k in call.keywords]
        if names != [f.name for f in fields]:
            missing.append(f"{qualname}: shows {names}, fields {[f.name for f in fields]}")
            continue
        for k in call.keywords:
            f = next(f for f in fields if f.name == k.arg)
            try:
                claimed = ast.literal_eval(k.value)
            except ValueError:
                continue
            if f.default is not dataclasses.MISSING and not _agrees(claimed, None, f.default):
                missing.append(f"{qualname}: {k.arg}={claimed!r}, code has {f.default!r}")
    assert not missing, missing
