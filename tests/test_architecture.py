"""The package's layout: stages in one order, no import cycles, small modules and functions.

Where the rules come from: ``docs/design.md``, "Stages and hand-offs" (data moves one way, a
stage knows nothing of the later ones; no module over 450 lines, no function over 80, no import
cycle, no stage importing a later stage), ``docs/design.md``, "Adding a writer" (no format
name tested outside the writers) and ``docs/design.md``, "Conventions" (code cites the design by
its sections, and states rules rather than tracker numbers).
The imports are read from the source with :mod:`ast` (both ``.py`` and the ``.pyi`` stubs of
the lazily loaded packages), including imports inside functions; only ``if TYPE_CHECKING:``
blocks are left out, since they never run.
"""

from __future__ import annotations

import ast
import io
import re
import tokenize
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
    ("campaign",),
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


# -- the output formats: one list (the writer registry), named only by their writers ------------

#: The format names no module outside ``io/writers/`` may test: today's, and the registry's.
FORMAT_NAMES = frozenset({"exr", "mp4", "mkv"})
#: Methods whose first argument looks a key up (``contents.get("mp4")``).
_LOOKUPS = frozenset({"get", "pop", "setdefault"})


def _named(node: ast.AST, names: frozenset[str]) -> list[ast.Constant]:
    """The format names among ``node`` and the items of a tuple, list or set literal."""
    items = node.elts if isinstance(node, ast.Tuple | ast.List | ast.Set) else [node]
    return [n for n in items if isinstance(n, ast.Constant) and n.value in names]


def _format_tests(source: str, names: frozenset[str]) -> list[tuple[int, str]]:
    """Where ``source`` tests a format name: (line, the name), in comparisons and ``in`` tests,
    dict keys, subscripts, ``match`` cases and ``.get``/``.pop``/``.setdefault`` lookups.

    A name in a docstring, a message, a default list or a call's argument is no test of it.
    """
    found: list[ast.Constant] = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Compare):
            for operand in (node.left, *node.comparators):
                found += _named(operand, names)
        elif isinstance(node, ast.Dict):
            found += [k for k in node.keys if k is not None and _named(k, names)]
        elif isinstance(node, ast.Subscript):
            found += _named(node.slice, names)
        elif isinstance(node, ast.MatchValue):
            found += _named(node.value, names)
        elif (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Attribute)
            and node.func.attr in _LOOKUPS
            and node.args
        ):
            found += _named(node.args[0], names)
    return sorted((n.lineno, str(n.value)) for n in found)


def _writer_names() -> frozenset[str]:
    from flickervideo.io.writers import WRITERS

    return FORMAT_NAMES | frozenset(WRITERS)


def test_no_format_name_is_tested_outside_the_writers():
    """What to make, check, record or estimate is asked of the registry, never of a name."""
    names = _writer_names()
    bad = [
        f"{name}:{line}: {fmt!r}"
        for name, path in MODULES.items()
        if not name.startswith("flickervideo.io.writers")
        for line, fmt in _format_tests(path.read_text(encoding="utf-8"), names)
    ]
    assert not bad, "\n".join(bad)


def test_the_format_check_finds_each_kind_of_test():
    # the forms the orchestrator, the limits, the imaging and the dataset used before the
    # writers declared their needs, checks and sizes
    source = '''
"""A docstring naming exr, mp4 and mkv is no test."""
a = "mp4" in fmts
b = f == "mkv" or f != 'exr'
c = {"exr": 24.0, "mp4": 0.5, "other": 1}
d = WRITERS["mkv"].output
e = fmt in ("exr", "mp4")
g = contents.get("mp4")
match fmt:
    case "exr":
        pass
h = ParameterError("format 'mkv' stores raw.e0 as 16-bit codes")
i = write(formats=["exr", "mp4"])
'''
    assert _format_tests(source, FORMAT_NAMES) == [
        (3, "mp4"), (4, "exr"), (4, "mkv"), (5, "exr"), (5, "mp4"), (6, "mkv"), (7, "exr"),
        (7, "mp4"), (8, "mp4"), (10, "exr"),
    ]  # fmt: skip


# -- the lazy top-level package -------------------------------------------------------------


def _stub_subpackages() -> set[str]:
    """The names ``flickervideo/__init__.pyi`` imports with ``from . import (...)``."""
    tree = ast.parse((ROOT / "__init__.pyi").read_text(encoding="utf-8"))
    return {
        a.name
        for node in tree.body
        if isinstance(node, ast.ImportFrom) and node.level == 1 and node.module is None
        for a in node.names
    }


def test_the_lazy_stub_lists_every_public_subpackage():
    packages = {
        p.parent.name for p in ROOT.glob("*/__init__.py") if not p.parent.name.startswith("_")
    }
    assert packages <= _stub_subpackages(), sorted(packages - _stub_subpackages())
    assert {"sweep", "dataset"} <= packages


def test_subpackages_load_on_first_use():
    """``import flickervideo`` loads no subpackage (nor Dask); ``flickervideo.sweep`` loads it."""
    import subprocess
    import sys

    code = (
        "import sys, flickervideo\n"
        "before = sorted(m for m in sys.modules if m.startswith(('flickervideo.', 'dask')))\n"
        "names = [flickervideo.sweep.__name__, flickervideo.dataset.__name__]\n"
        "print(before, names, 'dask' in sys.modules)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    ).stdout
    assert out == "[] ['flickervideo.sweep', 'flickervideo.dataset'] False\n"


# -- a new format is one writer class and nothing else --------------------------------------


@pytest.fixture
def sum_writer():
    """A toy format, registered for one test and removed after: each frame's sum of Y."""
    import numpy as np

    from flickervideo.io.writers import WRITERS, Writer, register

    class SumWriter(Writer):
        format = "toy"
        output = "sums.txt"
        record_key = "sums.txt"
        needs = frozenset({"planes"})
        summary = "frame sums"

        def open(self, plan):
            self._path, self._lines = plan.folder / self.output, []

        def write(self, k, planes):
            total = float(np.sum(planes.channels["Y"], dtype=np.float64))
            self._lines.append(f"{k} {total!r}")

        def close(self):
            self._path.write_text("\n".join(self._lines) + "\n", encoding="utf-8")

        def abort(self):
            self._lines.clear()

    register(SumWriter)
    try:
        yield SumWriter
    finally:
        del WRITERS["toy"]
    assert "toy" not in WRITERS


def _never(*args, **kwargs):
    raise AssertionError("a product no writer of the render needs was made")


def test_a_registered_writer_is_rendered_with_no_other_change(tmp_path, monkeypatch, sum_writer):
    import json

    import numpy as np
    import OpenEXR

    from flickervideo.render import render
    from flickervideo.render.imaging import AuImaging
    from flickervideo.scene import scene_from_dict

    scene = scene_from_dict(
        {
            "camera": {"width": 32, "height": 24, "fps": 30, "frames": 4, "exposure_ms": 5},
            "background": {"level": 0.1},
            "lights": [
                {
                    "name": "led",
                    "rect": [4, 4, 12, 10],
                    "source": {"kind": "pwm", "frequency_hz": 70, "duty_cycle": 0.3},
                }
            ],
        },
        name="toy",
    )
    render(scene, tmp_path / "exr", formats=["exr"], threads=1)  # the frames, read back below
    # the toy needs the planes alone: no display or lossless frame is made for it
    monkeypatch.setattr(AuImaging, "display", _never)
    monkeypatch.setattr(AuImaging, "lossless", _never)
    res = render(scene, tmp_path / "toy", formats=["toy"], threads=2)
    assert res.files == ("sums.txt", "run.json", "rois.json", "groundtruth.csv")
    assert sorted(p.name for p in (tmp_path / "toy").iterdir()) == sorted(res.files)
    expected = []
    for k in range(4):  # OpenEXR's own reader of the EXR render's frames
        with OpenEXR.File(str(tmp_path / "exr" / "frames" / f"{k:06d}.exr")) as fh:
            y = np.asarray(fh.channels()["Y"].pixels)
        expected.append(f"{k} {float(np.sum(y, dtype=np.float64))!r}")
    assert (tmp_path / "toy" / "sums.txt").read_text(encoding="utf-8").splitlines() == expected
    outputs = json.loads((tmp_path / "toy" / "run.json").read_text(encoding="utf-8"))["outputs"]
    assert outputs == {
        "formats": ["toy"],
        "exr_compression": "zip",
        "frames": None,
        "video.mp4": None,
        "video_lossless.mkv": None,
        "sums.txt": {"planes": "float32 channel Y, linear, au"},
    }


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


# -- citations: the design by its sections, rules rather than tracker numbers ---------------

REPO = Path(__file__).resolve().parents[1]
DESIGN_DOC = REPO / "docs" / "design.md"
#: The outside sketch's name, spelt in two pieces so that this file does not cite it.
_SKETCH = "DES" + "IGN"
_CITED_TEXT = (".py", ".pyi", ".md", ".yaml", ".yml", ".toml")
_SKIP_DIRS = {".git", ".venv", "outputs", "node_modules", "__pycache__"}
#: ``docs/design.md, "Heading"``, with or without backticks around the path.
_SECTION_CITE = re.compile(r'docs/design\.md`*,\s*"([^"]+)"')
#: Any design.md not under docs/ (the sketch's DESIGN.md, ../shared/DESIGN.md, a bare design.md).
_OTHER_DESIGN = re.compile(r"(?<!docs/)design\.md", re.IGNORECASE)
#: The sketch cited by its bare name (DESIGN "Phase", DESIGN eq. 4, DESIGN's registry).
_BARE_SKETCH = re.compile(rf"\b{_SKETCH}\b")
#: A tracker number: the word issue(s) or ticket(s), an optional hash and digits; and a hash
#: followed by digits, in comments and docstrings.
_TRACKER = re.compile(r"\b(?:issue|ticket)s?\s*#?\d+\b", re.IGNORECASE)
_HASH_NUMBER = re.compile(r"(?<![\w&#/])#\d{1,4}\b")


def _repo_texts() -> dict[str, str]:
    """Every text file of the repository that can cite the design, by its relative path."""
    out = {}
    for p in sorted(REPO.rglob("*")):
        rel = p.relative_to(REPO)
        if p.suffix in _CITED_TEXT and p.is_file() and not _SKIP_DIRS & set(rel.parts[:-1]):
            if not any(part.startswith(".") for part in rel.parts):
                out[rel.as_posix()] = p.read_text(encoding="utf-8", errors="replace")
    # this file holds the checks' patterns and the cases that show them failing
    out.pop("tests/test_architecture.py", None)
    return out


def _headings(markdown: str) -> set[str]:
    """The headings of a Markdown page (any level), as written."""
    return {m.group(1).strip() for m in re.finditer(r"(?m)^#{1,6}\s+(.+?)\s*#*$", markdown)}


def _line(text: str, pos: int) -> int:
    return text.count("\n", 0, pos) + 1


def _design_citations(texts: dict[str, str], headings: set[str]) -> list[str]:
    """Citations of the design that are not ``docs/design.md, "a heading it has"``."""
    bad = []
    for name, text in texts.items():
        for m in _OTHER_DESIGN.finditer(text):
            bad.append(f"{name}:{_line(text, m.start())}: cites {m.group(0)} without docs/")
        for m in _BARE_SKETCH.finditer(text):
            bad.append(f"{name}:{_line(text, m.start())}: cites the sketch as {_SKETCH}")
        for m in _SECTION_CITE.finditer(text):
            section = " ".join(m.group(1).split())  # a citation may wrap onto the next line
            if section not in headings:
                bad.append(f"{name}:{_line(text, m.start())}: no section {section!r}")
    return sorted(bad)


def _comments_and_docstrings(source: str) -> list[tuple[int, str]]:
    """(first line, text) of every comment and docstring of a Python source."""
    found = [
        (tok.start[0], tok.string.lstrip("#"))
        for tok in tokenize.generate_tokens(io.StringIO(source).readline)
        if tok.type == tokenize.COMMENT
    ]
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                if isinstance(body[0].value.value, str):
                    found.append((body[0].lineno, body[0].value.value))
    return found


def _tracker_citations(sources: dict[str, str]) -> list[str]:
    """Comments and docstrings that cite a tracker number (:data:`_TRACKER`) for a rule."""
    bad = []
    for name, source in sources.items():
        for line, text in _comments_and_docstrings(source):
            for m in (*_TRACKER.finditer(text), *_HASH_NUMBER.finditer(text)):
                bad.append(f"{name}:{line + _line(text, m.start()) - 1}: cites {m.group(0)!r}")
    return sorted(bad)


def test_the_design_is_cited_by_its_sections():
    """No file cites the outside sketch; every ``docs/design.md, "X"`` names a heading there."""
    headings = _headings(DESIGN_DOC.read_text(encoding="utf-8"))
    assert {"Conventions", "Rolling-shutter windows", "Adding a sensor model"} <= headings
    texts = _repo_texts()
    assert "flickervideo/timing.py" in texts and "README.md" in texts  # the scan sees them
    assert _design_citations(texts, headings) == []


def test_the_design_citation_check_finds_each_kind():
    """The check itself can fail: the sketch by name, by path, bare, and an unknown section."""
    texts = {
        "a.py": f'"""Windows as {_SKETCH}.md fixes them."""\n',
        "b.md": f"From ../shared/{_SKETCH}.md and design.md.\n",
        "c.py": f'# {_SKETCH} "Phase": a positive phase delays the light\n',
        "d.py": '"""See ``docs/design.md``, "Exposure placement", and docs/design.md,\n"PWM"."""\n',
        "e.yaml": '# docs/design.md, "Rolling-shutter\n#   windows"\n',
    }
    assert _design_citations(texts, {"PWM", "Rolling-shutter windows"}) == [
        f"a.py:1: cites {_SKETCH}.md without docs/",
        f"a.py:1: cites the sketch as {_SKETCH}",
        f"b.md:1: cites {_SKETCH}.md without docs/",
        "b.md:1: cites design.md without docs/",
        f"b.md:1: cites the sketch as {_SKETCH}",
        f"c.py:1: cites the sketch as {_SKETCH}",
        "d.py:1: no section 'Exposure placement'",
        "e.yaml:1: no section 'Rolling-shutter # windows'",  # a comment must not wrap one
    ]


def test_no_comment_cites_a_tracker_number():
    """Comments and docstrings state the rule, not the issue that asked for it."""
    sources = {n: t for n, t in _repo_texts().items() if n.endswith((".py", ".pyi"))}
    assert "flickervideo/light/batch.py" in sources and "benchmarks/bench_sweep.py" in sources
    assert _tracker_citations(sources) == []


def test_the_tracker_check_finds_each_kind():
    """The check itself can fail: "issue N" in a docstring and a comment, "#N" in a comment;
    a number in code, a colour and a ``#`` that is no comment are not citations."""
    n = "8"
    source = (
        f'"""Batches of lights (issue {n})."""\n'
        "\n"
        f"x = 1  # see Issues {n} and #1{n}\n"
        f'colour = "#{n}{n}{n}"  # the {n}th entry\n'
        "\n"
        "def f():\n"
        f'    """Targets of ticket #{n}:\n    the render.\n\n    Fixes #{n}.\n    """\n'
    )
    assert _tracker_citations({"m.py": source}) == [
        f"m.py:10: cites '#{n}'",
        f"m.py:1: cites 'issue {n}'",
        f"m.py:3: cites '#1{n}'",
        f"m.py:3: cites 'Issues {n}'",
        f"m.py:7: cites '#{n}'",
        f"m.py:7: cites 'ticket #{n}'",
    ]  # sorted as text: line 10 before line 1:
