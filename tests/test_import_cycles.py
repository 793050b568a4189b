"""No import cycle in the package: the module-level imports of cdar form a graph without cycles."""

import ast
from pathlib import Path

import networkx as nx
import pytest

import cdar

PACKAGE = Path(cdar.__file__).resolve().parent


def _module_name(root: Path, path: Path) -> str:
    parts = list(path.relative_to(root.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _statements(body: list, lazy: bool) -> list:
    """The statements of ``body`` that run on import: the top level and the branches of ``if`` and ``try``
    (not ``if TYPE_CHECKING:``, which only type checkers read); with ``lazy``, function and class bodies too."""
    out = []
    for node in body:
        out.append(node)
        if isinstance(node, ast.If):
            test = node.test
            if not (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING"):
                out += _statements(node.body, lazy) + _statements(node.orelse, lazy)
        elif isinstance(node, ast.Try):
            out += _statements(node.body, lazy) + _statements(node.orelse, lazy)
            for handler in node.handlers:
                out += _statements(handler.body, lazy)
            out += _statements(node.finalbody, lazy)
        elif lazy and isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.With, ast.For)):
            out += _statements(node.body, lazy)
    return out


def import_graph(root: Path, lazy: bool = False) -> nx.DiGraph:
    """Module -> the package's modules it imports (``from a import b``: ``a.b`` if a module, else ``a``).

    Module-level imports; with ``lazy``, also those inside functions (a cycle hidden in a function is still one).
    """
    top = root.name
    modules = {_module_name(root, p): p for p in root.rglob("*.py")}
    graph = nx.DiGraph()
    graph.add_nodes_from(modules)
    for name, path in modules.items():
        is_package = path.name == "__init__.py"
        for node in _statements(ast.parse(path.read_text(), str(path)).body, lazy):
            targets = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:  # relative: from the module's own package upwards
                    base = name.split(".") if is_package else name.split(".")[:-1]
                    base = base[: len(base) - node.level + 1]
                    source = ".".join(base + ([node.module] if node.module else []))
                else:
                    source = node.module or ""
                # `from a import b` imports the module a.b when there is one; any other name is read from a.
                subs = [f"{source}.{alias.name}" for alias in node.names]
                targets = [t for t in subs if t in modules]
                if len(targets) < len(subs):
                    targets.append(source)
            for target in targets:
                if target in modules and target != name and target.split(".")[0] == top:
                    graph.add_edge(name, target)
    return graph


@pytest.mark.parametrize("lazy", [False, True], ids=["module-level", "with-imports-in-functions"])
def test_the_package_has_no_import_cycle(lazy):
    graph = import_graph(PACKAGE, lazy)
    assert len(graph) > 40 and graph.number_of_edges() > 80  # the walk did see the package
    cycles = sorted(nx.simple_cycles(graph), key=len)
    assert not cycles, "import cycles: " + "; ".join(" -> ".join(c + c[:1]) for c in cycles[:5])


def test_the_walk_finds_a_cycle_and_ignores_lazy_and_type_checking_imports(tmp_path):
    pkg = tmp_path / "toy"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "sub" / "__init__.py").write_text("from . import b\n")
    (pkg / "a.py").write_text("import toy.sub.b\n")
    (pkg / "sub" / "b.py").write_text("from toy import c\n")
    (pkg / "c.py").write_text("try:\n    from toy.a import x\nexcept ImportError:\n    pass\nfrom toy import sub\n")
    (pkg / "d.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    import toy.e\n")
    (pkg / "e.py").write_text("def f():\n    import toy.d\n")
    assert import_graph(pkg, lazy=True).has_edge("toy.e", "toy.d")
    graph = import_graph(pkg)
    assert set(graph.edges) == {
        ("toy.sub", "toy.sub.b"),
        ("toy.a", "toy.sub.b"),
        ("toy.sub.b", "toy.c"),
        ("toy.c", "toy.a"),
        ("toy.c", "toy.sub"),
    }
    assert not graph.has_edge("toy.d", "toy.e") and not graph.has_edge("toy.e", "toy.d")
    assert sorted(sorted(c) for c in nx.simple_cycles(graph)) == [
        ["toy.a", "toy.c", "toy.sub.b"],
        ["toy.c", "toy.sub", "toy.sub.b"],
    ]
