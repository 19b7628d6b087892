"""The package as a whole: the lazy top-level names keep their real signatures; every module
imports, and no chain of imports comes back to where it started."""

from __future__ import annotations

import ast
import importlib
import sys
from collections.abc import Iterator
from pathlib import Path

from mypy import api

import peoplepose


def test_lazy_top_level_names_are_typed(tmp_path: Path) -> None:
    snippet = tmp_path / "use_api.py"
    snippet.write_text(
        "import peoplepose as pp\nreveal_type(pp.open_recording)\nreveal_type(pp.make_detector)\n"
    )
    out, err, status = api.run(["--strict", str(snippet)])
    assert status == 0, out + err
    assert "-> peoplepose.io.recording.Recording" in out, out
    assert "-> peoplepose.detectors.base.Detector" in out, out
    assert "Any" not in out.replace("**params: Any", ""), out


def module_names(root: Path) -> dict[str, Path]:
    """Every module of the package at ``root`` by dotted name (packages by their own name)."""
    names = {}
    for path in sorted(root.rglob("*.py")):
        parts = path.relative_to(root.parent).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        names[".".join(parts)] = path
    return names


def _runtime_imports(body: list[ast.stmt]) -> Iterator[ast.Import | ast.ImportFrom]:
    """The import statements a module runs when it is imported: its top level, and the
    branches of its top-level if/try blocks, but not ``if TYPE_CHECKING:`` nor functions."""
    for node in body:
        if isinstance(node, ast.Import | ast.ImportFrom):
            yield node
        elif isinstance(node, ast.If):
            if not (isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING"):
                yield from _runtime_imports(node.body)
            yield from _runtime_imports(node.orelse)
        elif isinstance(node, ast.Try):
            for block in (node.body, node.orelse, node.finalbody, *(h.body for h in node.handlers)):
                yield from _runtime_imports(block)


def import_graph(root: Path) -> dict[str, set[str]]:
    """Module -> the package's modules it imports when it is imported (``from P import m``
    names module ``P.m`` when there is one, else ``P`` itself)."""
    modules = module_names(root)
    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in _runtime_imports(ast.parse(path.read_text(), str(path)).body):
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            else:
                base = node.module or ""
                if node.level:
                    anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join([*anchor, base] if base else anchor)
                targets = [
                    f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base
                    for a in node.names
                ]
            graph[name] |= {t for t in targets if t in modules and t != name}
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of the graph as the modules along it (first repeated last), or None."""
    done: set[str] = set()
    path: list[str] = []
    on_path: set[str] = set()

    def visit(node: str) -> list[str] | None:
        path.append(node)
        on_path.add(node)
        for target in sorted(graph[node]):
            if target in on_path:
                return [*path[path.index(target) :], target]
            if target not in done and (cycle := visit(target)) is not None:
                return cycle
        on_path.discard(path.pop())
        done.add(node)
        return None

    for start in sorted(graph):
        if start not in done and (cycle := visit(start)) is not None:
            return cycle
    return None


def _write_package(root: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(text)
    return root / "pkg"


def test_the_cycle_check_finds_a_cycle_through_a_package_and_a_relative_import(
    tmp_path: Path,
) -> None:
    pkg = _write_package(
        tmp_path,
        {
            "pkg/__init__.py": "from pkg.a import A\n",
            "pkg/a.py": "from typing import TYPE_CHECKING\nfrom .sub import b\nA = 1\n"
            "if TYPE_CHECKING:\n    import pkg.c\n",
            "pkg/sub/__init__.py": "",
            "pkg/sub/b.py": "def f():\n    import pkg.c\nfrom pkg import A\n",
            "pkg/c.py": "import pkg.a\n",
        },
    )
    graph = import_graph(pkg)
    assert graph["pkg.a"] == {"pkg.sub.b"}
    assert graph["pkg.sub.b"] == {"pkg"}
    assert find_cycle(graph) == ["pkg", "pkg.a", "pkg.sub.b", "pkg"]
    (pkg / "sub" / "b.py").write_text("def f():\n    from pkg import A\n")
    assert find_cycle(import_graph(pkg)) is None


def test_no_module_of_peoplepose_imports_itself_back() -> None:
    root = Path(peoplepose.__file__).parent
    graph = import_graph(root)
    assert len(graph) > 100
    assert graph["peoplepose.detectors.base"] >= {
        "peoplepose.detectors.fusion",
        "peoplepose.detectors.params",
    }
    assert find_cycle(graph) is None, " -> ".join(find_cycle(graph) or [])


def test_every_module_imports() -> None:
    root = Path(peoplepose.__file__).parent
    names = sorted(set(module_names(root)) - {"peoplepose.__main__"})
    for name in names:
        importlib.import_module(name)
    assert all(name in sys.modules for name in names)
