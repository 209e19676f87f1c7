"""The package's layout: stages in one order, no import cycles, small modules and functions.

Where the rules come from: ``DESIGN.md`` ("Stages (the folders show the pipeline)": data moves
one way, a stage knows nothing of the later ones) and the architecture issue's acceptance (no
module over 450 lines, no function over 80, no import cycle, no stage importing a later stage).
The imports are read from the source with :mod:`ast` (both ``.py`` and the ``.pyi`` stubs of
the lazily loaded packages), including imports inside functions; only ``if TYPE_CHECKING:``
blocks are left out, since they never run.
"""

from __future__ import annotations

import ast
from importlib import resources
from pathlib import Path

import pytest

ROOT = Path(str(resources.files("flickervideo")))

#: The stages in data-flow order; a module may import its own stage and earlier ones. The file
#: machinery (config: YAML, value types, key paths, schemas) knows no physics, so it sits just
#: after the base modules. The scene declaration composes the parameter objects of the physics
#: stages, so it sits after them (and after io, which reads its images); measure reads frames,
#: render orchestrates.
STAGES: list[tuple[str, ...]] = [
    ("_version", "errors", "_checks", "_csv", "_files", "_progress"),
    ("config",),
    ("light",),
    ("timing", "geometry"),
    ("spectral",),
    ("optics",),
    ("sensor",),
    ("isp",),
    ("metrics",),
    ("io",),
    ("scene",),
    ("measure",),
    ("render",),
    ("sweep", "study", "dataset"),
    ("report",),
    ("cli", "__main__"),
]


def _module_name(path: Path) -> str:
    rel = path.relative_to(ROOT.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    out = {}
    for p in sorted(ROOT.rglob("*.py")) + sorted(ROOT.rglob("*.pyi")):
        if "__pycache__" not in p.parts:
            out.setdefault(_module_name(p), p)
            if p.suffix == ".pyi":
                out[_module_name(p) + " (stub)"] = p
    return out


MODULES = _modules()
NAMES = {n.removesuffix(" (stub)") for n in MODULES}


def _is_package(name: str) -> bool:
    return (ROOT.parent / Path(*name.split(".")) / "__init__.py").is_file()


def _imports(name: str, path: Path) -> set[str]:
    """The flickervideo modules that ``name`` imports (at any depth but TYPE_CHECKING)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    base = name.removesuffix(" (stub)")
    package = (
        base if _is_package(base) or path.name.startswith("__init__") else base.rpartition(".")[0]
    )
    skip: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            skip.update(id(n) for n in ast.walk(node))
    out: set[str] = set()
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.startswith("flickervideo"))
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                up = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                mod = ".".join(up + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if not mod.startswith("flickervideo"):
                continue
            for a in node.names:
                sub = f"{mod}.{a.name}"
                out.add(sub if sub in NAMES else mod)
    out.discard(base)
    return out


GRAPH = {n.removesuffix(" (stub)"): set() for n in MODULES}
for _n, _p in MODULES.items():
    GRAPH[_n.removesuffix(" (stub)")] |= _imports(_n, _p)


def _stage(name: str) -> int | None:
    parts = name.split(".")
    if len(parts) == 1:
        return None  # the package's own __init__ re-exports every stage
    for i, stage in enumerate(STAGES):
        if parts[1] in stage:
            return i
    raise AssertionError(f"{name} belongs to no stage: add it to STAGES")


def test_every_module_belongs_to_a_stage():
    for name in GRAPH:
        _stage(name)


def _violations() -> list[str]:
    bad = []
    for name, deps in GRAPH.items():
        s = _stage(name)
        if s is None:
            continue
        for d in deps:
            t = _stage(d)
            if t is not None and t > s:
                bad.append(f"{name} -> {d}")
    return sorted(bad)


def test_no_stage_imports_a_later_stage():
    assert not _violations(), "\n".join(_violations())


def test_the_stage_check_finds_a_backward_import():
    GRAPH["flickervideo.light.base"].add("flickervideo.render.plan")
    try:
        assert _violations() == ["flickervideo.light.base -> flickervideo.render.plan"]
    finally:
        GRAPH["flickervideo.light.base"].discard("flickervideo.render.plan")


def test_the_import_reader_sees_relative_and_function_level_imports():
    deps = GRAPH["flickervideo.isp.white_balance"]
    assert "flickervideo.optics.camera_equation" in deps  # from ..optics.camera_equation
    assert "flickervideo.spectral" in deps  # imported inside d65_gains
    assert "flickervideo.render.plan" not in GRAPH["flickervideo.render.compose"]  # TYPE_CHECKING


def _cycles() -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in GRAPH.get(v, ()):
            if w not in GRAPH:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(GRAPH):
        if v not in index:
            visit(v)
    return out


def test_no_import_cycles():
    assert _cycles() == []


def test_the_cycle_check_finds_a_cycle():
    """The check itself can fail: a cycle put into the graph is found."""
    GRAPH["flickervideo.light.base"].add("flickervideo.light.combine")
    try:
        assert ["flickervideo.light.base", "flickervideo.light.combine"] in _cycles()
    finally:
        GRAPH["flickervideo.light.base"].discard("flickervideo.light.combine")


@pytest.mark.parametrize("name", sorted(n for n in MODULES if not n.endswith("(stub)")))
def test_modules_are_at_most_450_lines(name):
    n = len(MODULES[name].read_text(encoding="utf-8").splitlines())
    assert n <= 450, f"{name}: {n} lines"


def test_functions_are_at_most_80_lines():
    long = []
    for name, path in MODULES.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                n = node.end_lineno - node.lineno + 1  # type: ignore[operator]
                if n > 80:
                    long.append(f"{name}.{node.name}: {n} lines")
    assert not long, "\n".join(long)


def test_every_public_module_has_all():
    missing = []
    for name, path in MODULES.items():
        if name.endswith("(stub)") or any(p.startswith("_") for p in name.split(".")[1:]):
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        names = {
            t.id
            for node in tree.body
            if isinstance(node, ast.Assign | ast.AnnAssign)
            for t in (node.targets if isinstance(node, ast.Assign) else [node.target])
            if isinstance(t, ast.Name)
        }
        lazy = "attach_stub" in path.read_text(encoding="utf-8")
        if "__all__" not in names and not lazy and not name.endswith("__main__"):
            missing.append(name)
    assert not missing, missing


#: The functions of the key-path dialect, under every name they have had: only
#: ``config/keys.py`` may define them (a second key-path parser is a copy that will drift).
KEY_PATH_FUNCTIONS = {
    "format_key",
    "format_path",
    "parse_key",
    "parse_path",
    "put_key",
    "resolve_key",
    "resolve_path",
    "set_key",
    "set_path",
}
_SPLITS = {"split", "rsplit", "partition", "rpartition"}


def _key_path_copies(sources: dict[str, str]) -> list[str]:
    """Where a module other than ``flickervideo.config.keys`` parses or prints key paths itself.

    Two signs, read with :mod:`ast`: it defines a function of :data:`KEY_PATH_FUNCTIONS`, or it
    splits text at ``"."`` or ``"["`` (``str.split``, ``rsplit``, ``partition``, ``rpartition``).
    """
    found = []
    for name, text in sources.items():
        if name == "flickervideo.config.keys":
            continue
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                if node.name in KEY_PATH_FUNCTIONS:
                    found.append(f"{name}:{node.lineno}: defines {node.name}")
            elif (
                isinstance(node, ast.Call)
                and isinstance(node.func, ast.Attribute)
                and node.func.attr in _SPLITS
                and node.args
                and isinstance(node.args[0], ast.Constant)
                and node.args[0].value in (".", "[")
            ):
                found.append(f"{name}:{node.lineno}: splits at {node.args[0].value!r}")
    return sorted(found)


def test_one_key_path_parser():
    """Key paths are parsed and printed by config/keys.py alone (one dialect for every file)."""
    sources = {n: p.read_text(encoding="utf-8") for n, p in MODULES.items()}
    assert _key_path_copies(sources) == []


def test_the_key_path_check_finds_a_copy():
    """The check itself can fail: a copy of the old dotted-path parser put into a module."""
    copy = (
        "def parse_path(param):\n"
        "    out = []\n"
        "    for name in param.split('.'):\n"
        "        head, *indices = name.split('[')\n"
        "        out.append(head)\n"
        "    return out\n"
    )
    sources = {"flickervideo.scene.yaml_source": copy, "flickervideo.config.keys": copy}
    assert _key_path_copies(sources) == [
        "flickervideo.scene.yaml_source:1: defines parse_path",
        "flickervideo.scene.yaml_source:3: splits at '.'",
        "flickervideo.scene.yaml_source:4: splits at '['",
    ]
