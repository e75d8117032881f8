"""The package's layers, written down once, and every import of ``src/gaitopt`` checked
against them.

:data:`LAYERS` is the one place the layers are written: each layer, the modules it
holds, what it is, and the layers it may import. Low layers know nothing of the
ones above them: the optimisers know no robot, the simulation no experiment, the
experiments no robot lab, no report and no command line. The import graph is read
from the source with :mod:`ast`, every ``import`` counted wherever it stands (inside
functions and under ``TYPE_CHECKING`` too: a deferred import is a dependency all
the same), and the tests fail on

- a module that belongs to no layer (place it in the table),
- an import of a layer the importer's layer may not import (an upward import, or
  one between independent layers such as ``sim`` and ``optim``),
- a circle of imports between modules, or between packages,
- an ``import argparse`` outside the command-line package ``gaitopt.cli``, or an
  import of that package from outside its layer.

The checks themselves are tested on small made-up graphs and a made-up package, so
that a broken check cannot pass silently.
"""

from __future__ import annotations

import ast
import textwrap
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = "gaitopt"


@dataclass(frozen=True)
class Layer:
    """One layer of the package.

    Attributes:
        name: the layer's name.
        modules: dotted module names relative to the package (``"params"``,
            ``"sim"``); a package stands for all of its modules. A module whose own
            name is given belongs to that layer even inside a package of another
            (``"lab.serve"`` is in ``cli``, not ``lab``).
        what: what the layer is, in one sentence.
        may_import: the other layers its modules may import.
    """

    name: str
    modules: tuple[str, ...]
    what: str
    may_import: tuple[str, ...] = ()


_SIMULATION = ("base", "robots", "definition", "gait", "sim")
_ENGINE = (*_SIMULATION, "optim", "experiments")

LAYERS = (
    Layer(
        "base",
        (
            "",  # the package's __init__
            "params",
            "space",
            "fitness",
            "limits",
            "physics",
            "numbering",
            "outputs",
            "terminal",
            "versions",
            "cputime",
            "columns",
            "inputs",
            "names",
        ),
        "The vocabulary every layer shares: Table I's gait parameters and their search "
        "spaces, the fitness, the allowed range of every number a user gives, the "
        "physics steps per control tick, the numbering people see, atomic output "
        "files, terminal progress lines, the versions of the libraries a result "
        "depends on, the CPU clock, the columns of a stored trial, the reading of the "
        "files a user gives, the message for a name it does not know.",
    ),
    Layer(
        "robots",
        ("robots",),
        "Robot descriptions as data (dimensions, masses, servos, actuator order, "
        "sensor and body names), Jupp the first.",
        ("base",),
    ),
    Layer(
        "gait",
        ("gait",),
        "The open-loop gait engine and its feedback: pure maths, no simulator.",
        ("base", "robots"),
    ),
    Layer(
        "definition",
        ("definition",),
        "What a trial is, as data: the robot, its world, the objective, distance and "
        "limits, the feedback switches, the physics steps.",
        ("base", "robots"),
    ),
    Layer(
        "sim",
        ("sim",),
        "The simulated robot in MuJoCo and one walking trial on it.",
        ("base", "robots", "definition", "gait"),
    ),
    Layer(
        "optim",
        ("optim",),
        "Ask/tell optimisers on [0, 1]^N and their synthetic problems, independent of "
        "the robot, its gait and its simulation.",
        ("base",),
    ),
    Layer(
        "experiments",
        ("experiments",),
        "Configurations, the store, the engine that runs optimisers on trials, "
        "re-evaluations, archives and exports.",
        (*_SIMULATION, "optim"),
    ),
    Layer(
        "lab",
        ("lab",),
        "Runs on a real robot: the operator's session, tracks, measurements and the "
        "lab's tables in the store.",
        _ENGINE,
    ),
    Layer(
        "bench",
        ("bench",),
        "What a trial, a batch and an episode cost on this machine (``gaitopt bench``).",
        _ENGINE,
    ),
    Layer(
        "stress",
        ("stress",),
        "Gaits walked over a ladder of robot variants and worlds on shared seeds "
        "(``gaitopt stress``): each condition's falls and speed.",
        _ENGINE,
    ),
    Layer(
        "report",
        ("report",),
        "Figures, videos, HTML pages and findings, drawn from the store.",
        (*_ENGINE, "lab", "stress"),
    ),
    Layer(
        "cli",
        ("cli", "lab.bridge", "lab.serve"),
        "The ways in: the ``gaitopt`` command (the package ``cli``: each subcommand's "
        "arguments and printed results) and the field server (``gaitopt robot serve``: "
        "its JSON steps over HTTP); the work is in the layers below.",
        (*_ENGINE, "lab", "bench", "stress", "report"),
    ),
)
"""The layers, lowest first; a layer may import only those it names (and itself)."""


# --- the import graph ------------------------------------------------------------------


def module_files(src: Path, package: str) -> dict[str, Path]:
    """Every module of ``package`` under ``src``: dotted name -> file (packages by their
    ``__init__.py``, named as the package)."""
    files = {}
    for path in sorted((src / package).rglob("*.py")):
        parts = path.relative_to(src).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        files[".".join(parts)] = path
    return files


def _imported(node: ast.AST, module: str, is_package: bool) -> Iterable[str]:
    """The dotted names one import statement imports (``from a import b``: ``a`` and
    ``a.b``, of which the caller keeps those that are modules)."""
    if isinstance(node, ast.Import):
        yield from (alias.name for alias in node.names)
    elif isinstance(node, ast.ImportFrom):
        if node.level:
            here = module.split(".") if is_package else module.split(".")[:-1]
            base = here[: len(here) - node.level + 1]
            origin = ".".join(base + ([node.module] if node.module else []))
        else:
            origin = node.module or ""
        yield origin
        yield from (f"{origin}.{alias.name}" for alias in node.names)


def import_graph(src: Path, package: str) -> dict[str, set[str]]:
    """The package's imports: module -> the package's modules it imports, anywhere in
    its source (module level, functions, ``TYPE_CHECKING`` blocks).

    An import of ``a.b.c`` counts as one of module ``a.b.c`` (not of the packages
    ``a`` and ``a.b`` on its way); ``from a import b`` as one of module ``a.b`` where
    that is a module, else of ``a``.
    """
    files = module_files(src, package)
    graph: dict[str, set[str]] = {}
    for module, path in files.items():
        is_package = path.name == "__init__.py"
        targets: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
            if not isinstance(node, ast.Import | ast.ImportFrom):
                continue
            names = list(_imported(node, module, is_package))
            if isinstance(node, ast.ImportFrom):
                submodules = [n for n in names[1:] if n in files]
                names = submodules + ([names[0]] if len(submodules) < len(names) - 1 else [])
            targets.update(n for n in names if n in files)
        targets.discard(module)
        graph[module] = targets
    return graph


def importers(src: Path, package: str, name: str) -> set[str]:
    """The modules of ``package`` whose source imports the module ``name`` or one of
    its submodules (``import argparse``, ``from argparse import X``), anywhere in it."""
    found = set()
    for module, path in module_files(src, package).items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and not node.level:
                names = [node.module or ""]
            else:
                continue
            if any(n == name or n.startswith(name + ".") for n in names):
                found.add(module)
    return found


# --- the checks ------------------------------------------------------------------------


def layer_of(module: str, layers: Iterable[Layer], package: str = PACKAGE) -> str | None:
    """The layer ``module`` (a dotted name in ``package``) belongs to: the layer that
    names the longest prefix of it; None if no layer does."""
    relative = module.removeprefix(package).removeprefix(".")
    best: tuple[int, str] | None = None
    for layer in layers:
        for name in layer.modules:
            if relative == name or (name and relative.startswith(name + ".")):
                length = len(name.split(".")) if name else 0
                if best is None or length > best[0]:
                    best = (length, layer.name)
    return None if best is None else best[1]


def placeless(graph: Mapping[str, Iterable[str]], layers: Iterable[Layer]) -> list[str]:
    """The modules of ``graph`` that belong to no layer."""
    layers = tuple(layers)
    return sorted(m for m in graph if layer_of(m, layers) is None)


def forbidden_imports(
    graph: Mapping[str, Iterable[str]], layers: Iterable[Layer]
) -> list[tuple[str, str]]:
    """Each (importer, imported) where the importer's layer may not import the imported
    one's: an upward import, or one between independent layers."""
    layers = tuple(layers)
    allowed = {layer.name: {layer.name, *layer.may_import} for layer in layers}
    bad = []
    for module, targets in sorted(graph.items()):
        mine = layer_of(module, layers)
        for target in sorted(targets):
            theirs = layer_of(target, layers)
            if mine is not None and theirs is not None and theirs not in allowed[mine]:
                bad.append((module, target))
    return bad


def circles(graph: Mapping[str, Iterable[str]]) -> list[list[str]]:
    """The import circles of ``graph``: each set of nodes that import each other in a
    circle (a strongly connected component of more than one node), sorted.

    Tarjan's algorithm, iterative (no recursion limit on long chains).
    """
    nodes = sorted(set(graph) | {t for ts in graph.values() for t in ts})
    edges = {n: sorted(graph.get(n, ())) for n in nodes}
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    found = []
    for root in nodes:
        if root in index:
            continue
        work = [(root, iter(edges[root]))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is None:
                work.pop()
                if work:
                    parent = work[-1][0]
                    low[parent] = min(low[parent], low[node])
                if low[node] == index[node]:
                    component = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.append(member)
                        if member == node:
                            break
                    if len(component) > 1:
                        found.append(sorted(component))
            elif child not in index:
                index[child] = low[child] = len(index)
                stack.append(child)
                on_stack.add(child)
                work.append((child, iter(edges[child])))
            elif child in on_stack:
                low[node] = min(low[node], index[child])
    return sorted(found)


def package_graph(
    graph: Mapping[str, Iterable[str]], layers: Iterable[Layer] = LAYERS
) -> dict[str, set[str]]:
    """``graph`` with each module of a subpackage merged into the subpackage
    (``gaitopt.sim.trial`` -> ``gaitopt.sim``); top-level modules stay themselves, and
    so does a module of another layer than its package's (as
    is ``gaitopt.lab.serve``, the field server in the package of the lab)."""
    layers = tuple(layers)

    def unit(module: str) -> str:
        package = ".".join(module.split(".")[:2])
        return package if layer_of(module, layers) == layer_of(package, layers) else module

    merged: dict[str, set[str]] = {}
    for module, targets in graph.items():
        merged.setdefault(unit(module), set()).update(unit(t) for t in targets)
    for key, targets in merged.items():
        targets.discard(key)
    return merged


def layer_circles(layers: Iterable[Layer]) -> list[list[str]]:
    """Circles in the table itself: layers that may import each other."""
    return circles({layer.name: set(layer.may_import) for layer in layers})


# --- the package as it is ----------------------------------------------------------------


@pytest.fixture(scope="module")
def graph() -> dict[str, set[str]]:
    return import_graph(SRC, PACKAGE)


def _listed(pairs: Iterable[tuple[str, str]]) -> str:
    return "\n".join(
        f"  {a} ({layer_of(a, LAYERS)}) imports {b} ({layer_of(b, LAYERS)})" for a, b in pairs
    )


def test_the_layers_are_a_hierarchy():
    names = [layer.name for layer in LAYERS]
    assert len(set(names)) == len(names)
    assert all(set(layer.may_import) <= set(names) for layer in LAYERS)
    assert layer_circles(LAYERS) == []
    # each layer may import what the layers it may import may import
    allowed = {layer.name: set(layer.may_import) for layer in LAYERS}
    for name, lower in allowed.items():
        for below in lower:
            assert allowed[below] <= lower, (name, below)


def test_every_module_belongs_to_a_layer(graph):
    assert len(graph) > 50  # the graph was read from the package's source
    assert placeless(graph, LAYERS) == []


def test_no_module_imports_a_layer_it_may_not(graph):
    bad = forbidden_imports(graph, LAYERS)
    assert not bad, "imports against the layers (tests/test_architecture.py):\n" + _listed(bad)


def test_no_import_circle_between_modules(graph):
    assert circles(graph) == []


def test_no_import_circle_between_packages(graph):
    assert circles(package_graph(graph)) == []


def test_the_optimisers_know_no_robot(graph):
    """Said by optim's own docstring; the table says it too (``optim`` imports ``base`` only)."""
    optim = [m for m in graph if layer_of(m, LAYERS) == "optim"]
    assert "gaitopt.optim.base" in optim
    reached = set(optim)
    todo = list(optim)
    while todo:  # everything an optimiser module imports, directly or not
        for target in graph[todo.pop()]:
            if target not in reached:
                reached.add(target)
                todo.append(target)
    assert {layer_of(m, LAYERS) for m in reached} <= {"optim", "base"}


def _in_cli_package(module: str) -> bool:
    return module == f"{PACKAGE}.cli" or module.startswith(f"{PACKAGE}.cli.")


def test_only_the_command_line_package_parses_arguments():
    """argparse is imported in ``gaitopt.cli`` and nowhere else: every subcommand's
    parser is there, the layers below take typed arguments."""
    parsing = importers(SRC, PACKAGE, "argparse")
    assert {f"{PACKAGE}.cli", f"{PACKAGE}.cli.options"} <= parsing  # the scan found them
    assert sorted(m for m in parsing if not _in_cli_package(m)) == []


def test_nothing_below_the_command_line_imports_it(graph):
    assert layer_of(f"{PACKAGE}.cli.walk", LAYERS) == "cli"
    callers = {
        (module, target)
        for module, targets in graph.items()
        for target in targets
        if _in_cli_package(target) and not _in_cli_package(module)
    }
    assert sorted(c for c in callers if layer_of(c[0], LAYERS) != "cli") == []
    assert not any(m.endswith(".cli") and not _in_cli_package(m) for m in graph)


# --- the checks, tested -------------------------------------------------------------------

TOY = (
    Layer("low", ("", "a", "b"), "the bottom"),
    Layer("left", ("left",), "one side", ("low",)),
    Layer("right", ("right",), "the other side", ("low",)),
    Layer("top", ("top", "left.cli"), "the top", ("low", "left", "right")),
)


def test_layer_of_takes_the_longest_name():
    assert layer_of("gaitopt", TOY) == "low"
    assert layer_of("gaitopt.a", TOY) == "low"
    assert layer_of("gaitopt.left.engine", TOY) == "left"
    assert layer_of("gaitopt.left.cli", TOY) == "top"
    assert layer_of("gaitopt.left.client", TOY) == "left"  # a name, not a text prefix
    assert layer_of("gaitopt.elsewhere", TOY) is None


def test_an_upward_import_and_one_between_independent_layers_are_found():
    graph = {
        "gaitopt.a": {"gaitopt.left.engine"},  # upward
        "gaitopt.left.engine": {"gaitopt.a", "gaitopt.right.x"},  # across: right
        "gaitopt.right.x": {"gaitopt.b"},
        "gaitopt.left.cli": {"gaitopt.left.engine", "gaitopt.right.x"},  # allowed
        "gaitopt.top": {"gaitopt.left.cli"},  # within its layer
    }
    assert forbidden_imports(graph, TOY) == [
        ("gaitopt.a", "gaitopt.left.engine"),
        ("gaitopt.left.engine", "gaitopt.right.x"),
    ]
    del graph["gaitopt.a"]
    graph["gaitopt.left.engine"] = {"gaitopt.a"}
    assert forbidden_imports(graph, TOY) == []


def test_a_module_outside_every_layer_is_named():
    assert placeless({"gaitopt.a": set(), "gaitopt.new": set()}, TOY) == ["gaitopt.new"]


def test_circles_are_found_and_only_circles():
    assert circles({"a": {"b"}, "b": {"c"}, "c": set(), "d": {"b"}}) == []
    assert circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": {"e"}}) == [
        ["a", "b", "c"]
    ]
    assert circles({"a": {"b"}, "b": {"a"}, "c": {"d"}, "d": {"c", "a"}}) == [
        ["a", "b"],
        ["c", "d"],
    ]
    long = {str(i): {str(i + 1)} for i in range(5000)} | {"5000": {"0"}}
    assert len(circles(long)[0]) == 5001


def test_a_circle_between_packages_is_found_where_the_modules_have_none():
    graph = {
        "gaitopt.left.a": {"gaitopt.right.b"},
        "gaitopt.right.c": {"gaitopt.left.d"},
        "gaitopt.right.b": set(),
        "gaitopt.left.d": set(),
    }
    assert circles(graph) == []
    assert circles(package_graph(graph, TOY)) == [["gaitopt.left", "gaitopt.right"]]
    # a module of another layer than its package's is a unit of its own
    graph["gaitopt.left.cli"] = graph.pop("gaitopt.left.a")  # imports right.b
    assert circles(package_graph(graph, TOY)) == []
    assert circles(package_graph(graph, ())) == [["gaitopt.left", "gaitopt.right"]]


def test_a_circle_in_the_table_is_found():
    loop = (*TOY[:3], Layer("top", ("top",), "the top", ("low", "left")))
    loop = (*loop[:1], Layer("left", ("left",), "one side", ("low", "top")), *loop[2:])
    assert layer_circles(loop) == [["left", "top"]]


def test_the_graph_counts_every_kind_of_import(tmp_path):
    files = {
        "__init__.py": "",
        "a.py": "import toy.b\n",
        "b.py": textwrap.dedent(
            """
            from typing import TYPE_CHECKING
            if TYPE_CHECKING:
                from toy.sub.deep import Thing
            def later():
                from . import c
                from .sub import deep
            """
        ),
        "c.py": "from toy.sub import deep, NAME\nimport os\n",
        "sub/__init__.py": "NAME = 1\nfrom .deep import Thing\n",
        "sub/deep.py": "from ..a import something\nfrom toy import sub\nclass Thing: ...\n",
    }
    for name, text in files.items():
        path = tmp_path / "toy" / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    assert import_graph(tmp_path, "toy") == {
        "toy": set(),
        "toy.a": {"toy.b"},
        "toy.b": {"toy.sub.deep", "toy.c"},
        "toy.c": {"toy.sub.deep", "toy.sub"},
        "toy.sub": {"toy.sub.deep"},
        "toy.sub.deep": {"toy.a", "toy.sub"},
    }
    assert circles(import_graph(tmp_path, "toy")) == [
        ["toy.a", "toy.b", "toy.c", "toy.sub", "toy.sub.deep"]
    ]


def test_importers_finds_every_import_of_a_module(tmp_path):
    files = {
        "__init__.py": "",
        "a.py": "import argparse\n",
        "b.py": "def f():\n    from argparse import Namespace\n",
        "c.py": "import argparsefake\nfrom . import argparse\n",
        "d.py": "import os, argparse.x\n",
    }
    for name, text in files.items():
        path = tmp_path / "toy" / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    assert importers(tmp_path, "toy", "argparse") == {"toy.a", "toy.b", "toy.d"}
