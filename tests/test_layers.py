"""The package layers (issue 9, docs/ARCHITECTURE.md), read from the sources with ``ast``: nothing is imported.

* no import cycle between the project's modules (module-level imports: a cycle there is an import
  order that can break); cycles through imports made inside functions are listed in
  :data:`KNOWN_FUNCTION_CYCLES` (a new one fails, a removed one asks for the list to shrink);
* every import of another project package is declared in the importing package's package.xml, and
  the package.xml dependencies between project packages form no cycle (colcon needs that);
* uav_sim and iot_field import nothing from hdrl_planner, nor from each other; hdrl_interfaces
  imports no other project package;
* only the ROS modules (:data:`ROS_MODULES`) import rclpy or a message package at module level,
  directly or through a project module they import at module level.

Edges: ``import a.b.c`` and ``from a.b import c`` point at the deepest project module they name
(``a.b.c`` when it is a module, else ``a.b``); the parent packages' ``__init__`` are not counted
(none of them imports its children back, except the ``__init__`` re-exports checked like any module).
``if TYPE_CHECKING:`` blocks are skipped.  Run ``python tests/test_layers.py`` for the report.
"""

from __future__ import annotations

import ast
import fnmatch
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SRC = REPO / "src"

#: Top-level import names that are ROS (a ROS-free module may import none of them at module level).
ROS_IMPORTS = {"rclpy", "rcl_interfaces", "builtin_interfaces", "std_msgs", "geometry_msgs", "nav_msgs",
               "sensor_msgs", "visualization_msgs", "rosgraph_msgs", "launch", "launch_ros",
               "ament_index_python", "rosidl_runtime_py"}
#: The modules that may import ROS at module level (fnmatch patterns); every other module is ROS-free:
#: hdrl_interfaces below its ROS line, the uav_sim / iot_field cores, mission, policies, learning/ ...
ROS_MODULES = ("hdrl_interfaces.topics", "hdrl_interfaces.records", "hdrl_interfaces.fastwait",
               "hdrl_interfaces.runtime", "uav_sim.node", "iot_field.node", "hdrl_planner.ros.?*")
#: package -> project packages it must never import (besides the package.xml check).
FORBIDDEN = {"hdrl_interfaces": {"uav_sim", "iot_field", "hdrl_planner"},
             "uav_sim": {"hdrl_planner", "iot_field"},
             "iot_field": {"hdrl_planner", "uav_sim"}}
#: Cycles through function-level imports that exist today (each as its sorted module tuple): lazy
#: imports that keep the CLI and replay fast to start, not import-order hazards.  None left: the
#: policy registry names the oracle by a "module:Class" string (issue 9).
KNOWN_FUNCTION_CYCLES: set[tuple[str, ...]] = set()


@dataclass(frozen=True)
class Import:
    source: str  # importing module
    target: str  # imported project module, or the top-level name of a non-project import
    top: str  # top-level name of the import
    line: int
    function_level: bool  # inside a def (runs when called, not at import)


@dataclass
class Tree:
    """The project's packages (src/<pkg>/package.xml + src/<pkg>/<pkg>/) and their modules."""

    root: Path
    packages: dict[str, Path] = field(default_factory=dict)  # name -> package folder (holds package.xml)
    modules: dict[str, Path] = field(default_factory=dict)  # dotted name -> file
    depends: dict[str, set[str]] = field(default_factory=dict)  # package.xml depend / exec_depend

    @classmethod
    def read(cls, src: Path) -> "Tree":
        tree = cls(src)
        for xml in sorted(src.glob("*/package.xml")):
            root = ET.parse(xml).getroot()
            name = root.findtext("name").strip()
            tree.packages[name] = xml.parent
            tree.depends[name] = {e.text.strip() for e in root if e.tag in ("depend", "exec_depend") and e.text}
            for path in sorted((xml.parent / name).rglob("*.py")):
                rel = path.relative_to(xml.parent).with_suffix("")
                parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
                tree.modules[".".join(parts)] = path
        return tree

    def package_of(self, module: str) -> str:
        return module.split(".")[0]

    def is_package(self, module: str) -> bool:
        return self.modules.get(module, Path()).name == "__init__.py"

    def resolve(self, dotted: str) -> str:
        """The deepest project module that ``dotted`` names (or its first part if not a project name)."""
        parts = dotted.split(".")
        for n in range(len(parts), 0, -1):
            name = ".".join(parts[:n])
            if name in self.modules:
                return name
        return parts[0]

    def imports(self, module: str) -> list[Import]:
        path = self.modules[module]
        out: list[Import] = []
        package = module if self.is_package(module) else module.rpartition(".")[0]

        def add(dotted: str, line: int, fn: bool) -> None:
            out.append(Import(module, self.resolve(dotted), dotted.split(".")[0], line, fn))

        def visit(node: ast.AST, fn: bool) -> None:
            for child in ast.iter_child_nodes(node):
                if isinstance(child, ast.If) and _is_type_checking(child.test):
                    for c in child.orelse:
                        visit_stmt(c, fn)
                    continue
                visit_stmt(child, fn)

        def visit_stmt(child: ast.AST, fn: bool) -> None:
            if isinstance(child, ast.Import):
                for a in child.names:
                    add(a.name, child.lineno, fn)
            elif isinstance(child, ast.ImportFrom):
                if child.level:
                    base = package.split(".")
                    base = base[: len(base) - (child.level - 1)] if child.level > 1 else base
                    mod = ".".join(base + ([child.module] if child.module else []))
                else:
                    mod = child.module or ""
                for a in child.names:  # `from pkg import sub` names the submodule when it is one
                    sub = f"{mod}.{a.name}"
                    add(sub if sub in self.modules else mod, child.lineno, fn)
            else:
                visit(child, fn or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)))

        visit(ast.parse(path.read_text(), str(path)), False)
        return out

    def all_imports(self) -> list[Import]:
        return [i for m in self.modules for i in self.imports(m)]


def _is_type_checking(test: ast.AST) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def cycles(edges: dict[str, set[str]]) -> list[tuple[str, ...]]:
    """Strongly connected components with more than one module, or a module importing itself (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[tuple[str, ...]] = []
    counter = [0]
    sys.setrecursionlimit(max(10_000, sys.getrecursionlimit()))

    def strong(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 or v in edges.get(v, ()):
                out.append(tuple(sorted(comp)))

    for v in sorted(edges):
        if v not in index:
            strong(v)
    return sorted(out)


def module_edges(tree: Tree, imports: list[Import], *, with_functions: bool) -> dict[str, set[str]]:
    edges: dict[str, set[str]] = {m: set() for m in tree.modules}
    for i in imports:
        if i.target in tree.modules and (with_functions or not i.function_level) and i.target != i.source:
            edges[i.source].add(i.target)
    return edges


@dataclass
class Report:
    module_cycles: list[tuple[str, ...]]
    function_cycles: list[tuple[str, ...]]  # cycles that need a function-level import
    undeclared: list[str]  # "pkg imports other (module:line) but package.xml does not declare it"
    forbidden: list[str]
    package_cycles: list[tuple[str, ...]]
    ros_in_core: list[str]


def check(src: Path, ros_modules: tuple[str, ...] = ROS_MODULES,
          forbidden: dict[str, set[str]] | None = None) -> Report:
    tree = Tree.read(src)
    imports = tree.all_imports()
    module_level = cycles(module_edges(tree, imports, with_functions=False))
    every = cycles(module_edges(tree, imports, with_functions=True))
    function_only = [c for c in every if not any(set(m) <= set(c) for m in module_level)]
    undeclared, bad = [], []
    forbidden = FORBIDDEN if forbidden is None else forbidden
    for i in imports:
        pkg, other = tree.package_of(i.source), i.top
        if other in tree.packages and other != pkg:
            where = f"{i.source}:{i.line}"
            if other not in tree.depends[pkg]:
                undeclared.append(f"{pkg} imports {other} ({where}) but its package.xml does not declare it")
            if other in forbidden.get(pkg, set()):
                bad.append(f"{pkg} must not import {other}: {where} imports {i.target}")
    pkg_edges = {p: {d for d in deps if d in tree.packages} for p, deps in tree.depends.items()}
    # a module imports ROS when it does so itself at module level, or through a project module it
    # imports at module level (why: the reason, a direct import or the module it goes through)
    why = {i.source: f"{i.source}:{i.line} imports {i.top} at module level" for i in reversed(imports)
           if i.top in ROS_IMPORTS and not i.function_level}
    edges = module_edges(tree, imports, with_functions=False)
    changed = True
    while changed:
        changed = False
        for m in sorted(edges):
            through = sorted(edges[m] & set(why))
            if m not in why and through:
                why[m] = f"{m} imports ROS through {through[0]}"
                changed = True
    ros = [w for m, w in why.items() if not any(fnmatch.fnmatchcase(m, pat) for pat in ros_modules)]
    return Report(module_level, function_only, sorted(set(undeclared)), sorted(set(bad)), cycles(pkg_edges),
                  sorted(set(ros)))


# ---- the project ---------------------------------------------------------------------------------
def test_the_project_has_its_four_packages():
    tree = Tree.read(SRC)
    assert set(tree.packages) == {"hdrl_interfaces", "uav_sim", "iot_field", "hdrl_planner"}
    assert {"hdrl_interfaces.config", "uav_sim.node", "iot_field.node", "hdrl_planner.ros.lockstep"} <= set(tree.modules)


def test_no_module_level_import_cycle():
    assert check(SRC).module_cycles == []


def test_function_level_cycles_are_the_known_ones():
    found = set(check(SRC).function_cycles)
    assert found - KNOWN_FUNCTION_CYCLES == set(), "new import cycle (through a function-level import)"
    assert KNOWN_FUNCTION_CYCLES - found == set(), "a known cycle is gone: drop it from KNOWN_FUNCTION_CYCLES"


def test_every_project_package_import_is_declared_and_the_packages_form_no_cycle():
    report = check(SRC)
    assert report.undeclared == []
    assert report.package_cycles == []


def test_cores_and_interfaces_import_downward_only():
    assert check(SRC).forbidden == []
    tree = Tree.read(SRC)
    assert tree.depends["hdrl_interfaces"] & set(tree.packages) == set()
    assert tree.depends["uav_sim"] & set(tree.packages) == {"hdrl_interfaces"}
    assert tree.depends["iot_field"] & set(tree.packages) == {"hdrl_interfaces"}
    assert tree.depends["hdrl_planner"] & set(tree.packages) == {"hdrl_interfaces", "uav_sim", "iot_field"}


def test_ros_free_modules_import_no_ros_at_module_level():
    assert check(SRC).ros_in_core == []


# ---- the checker can fail ------------------------------------------------------------------------
def _package(src: Path, name: str, modules: dict[str, str], depends: tuple[str, ...] = ()) -> None:
    deps = "".join(f"<exec_depend>{d}</exec_depend>" for d in depends)
    (src / name).mkdir(parents=True)
    (src / name / "package.xml").write_text(f'<package format="3"><name>{name}</name>{deps}</package>')
    for rel, text in modules.items():
        path = src / name / name / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)


def test_the_checker_finds_cycles_undeclared_imports_and_ros_in_a_core(tmp_path):
    src = tmp_path / "src"
    _package(src, "base", {"__init__.py": "", "a.py": "from . import b\n", "b.py": "from .c import X\n",
                           "c.py": "import base.a\nX = 1\n",
                           "lazy.py": "def f():\n    from base import lazy2\n",
                           "lazy2.py": "from .lazy import f\n",
                           "typed.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from . import typed2\n",
                           "typed2.py": "from . import typed\n",
                           "core.py": "import rclpy\n", "core2.py": "from .core import *\n",
                           "node.py": "from std_msgs.msg import String\n"})
    _package(src, "top", {"__init__.py": "", "x.py": "from base.a import b\nfrom other.y import z\n"},
             depends=("other",))
    _package(src, "other", {"__init__.py": "", "y.py": "def g():\n    import top.x\n"}, depends=("top",))
    report = check(src, ros_modules=("base.node",), forbidden={"other": {"top"}})
    assert report.module_cycles == [("base.a", "base.b", "base.c")]
    assert report.function_cycles == [("base.lazy", "base.lazy2"), ("other.y", "top.x")]  # typed: skipped
    assert report.undeclared == ["top imports base (top.x:1) but its package.xml does not declare it"]
    assert report.forbidden == ["other must not import top: other.y:2 imports top.x"]
    assert report.package_cycles == [("other", "top")]
    assert report.ros_in_core == ["base.core2 imports ROS through base.core", "base.core:1 imports rclpy at module level"]


if __name__ == "__main__":
    r = check(SRC)
    for title, rows in (("module-level cycles", r.module_cycles), ("function-level cycles", r.function_cycles),
                        ("undeclared", r.undeclared), ("forbidden", r.forbidden),
                        ("package cycles", r.package_cycles), ("ROS in ROS-free modules", r.ros_in_core)):
        print(f"{title}: {len(rows)}")
        for row in rows:
            print("   ", row)
