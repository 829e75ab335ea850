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
``if TYPE_CHECKING:`` blocks are skipped.  Run ``python tests/planner/test_layers.py`` for the report.

One home per concept (issue 9), read from the sources too: every algorithm of the registry
``hdrl_planner.learning.algorithms.ALGORITHMS`` has its own module there, no module outside that
package compares with an algorithm's name or lists the names again, and the policy registry is
defined in ``hdrl_planner.policies`` alone.  The registries themselves are imported once, in a
fresh interpreter, to check that importing them loads neither torch nor rclpy.
"""

from __future__ import annotations

import ast
import fnmatch
import json
import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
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


# ---- one home per concept (issue 9) --------------------------------------------------------------
ALGORITHMS_PACKAGE = "hdrl_planner.learning.algorithms"


def algorithm_names(tree: Tree) -> dict[str, str]:
    """name -> module of every class in the algorithms package that declares ``algo = "<name>"``."""
    out: dict[str, str] = {}
    for module, path in tree.modules.items():
        if not module.startswith(ALGORITHMS_PACKAGE + "."):
            continue
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.ClassDef):
                for stmt in node.body:
                    if (isinstance(stmt, ast.Assign) and [getattr(t, "id", None) for t in stmt.targets] == ["algo"]
                            and isinstance(stmt.value, ast.Constant) and isinstance(stmt.value.value, str)):
                        out[stmt.value.value] = module
    return out


def algorithm_name_uses(tree: Tree, names: set[str], home: str = ALGORITHMS_PACKAGE) -> list[str]:
    """Where a module outside ``home`` compares with an algorithm's name (``algo == "tbh-ddpg"``,
    ``algo in ("tbh-ddpg", ...)``) or lists two or more of the names (a second list of algorithms)."""

    def strings(node: ast.AST) -> list[str]:
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            return [node.value]
        if isinstance(node, (ast.Tuple, ast.List, ast.Set)):
            return [e.value for e in node.elts if isinstance(e, ast.Constant) and isinstance(e.value, str)]
        return []

    out = []
    for module, path in sorted(tree.modules.items()):
        if module == home or module.startswith(home + "."):
            continue
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Compare):
                hit = sorted({v for side in (node.left, *node.comparators) for v in strings(side)} & names)
                if hit:
                    out.append(f"{module}:{node.lineno} compares with {', '.join(hit)}")
            elif isinstance(node, (ast.Tuple, ast.List, ast.Set)):
                hit = sorted(set(strings(node)) & names)
                if len(hit) >= 2:
                    out.append(f"{module}:{node.lineno} lists {', '.join(hit)}")
    return out


def definitions(tree: Tree, names: set[str]) -> dict[str, list[str]]:
    """name -> the modules that define it at module level: a def or class, or an assignment of
    anything but another name (``ALGORITHMS = ALGOS`` is an alias, not a second home)."""
    out: dict[str, list[str]] = {n: [] for n in names}
    for module, path in sorted(tree.modules.items()):
        for node in ast.parse(path.read_text(), str(path)).body:
            if isinstance(node, (ast.FunctionDef, ast.ClassDef)) and node.name in names:
                out[node.name].append(module)
            targets = (node.targets if isinstance(node, ast.Assign)
                       else [node.target] if isinstance(node, ast.AnnAssign) and node.value is not None else [])
            value = getattr(node, "value", None)
            if value is not None and not isinstance(value, (ast.Name, ast.Attribute)):
                for t in targets:
                    if isinstance(t, ast.Name) and t.id in names:
                        out[t.id].append(module)
    return out


def test_every_algorithm_has_its_own_module_in_the_registry_package():
    tree = Tree.read(SRC)
    found = algorithm_names(tree)
    assert {"tbh-ddpg", "tbjn-ddpg", "tbh-sac", "tdma-ddpg"} <= set(found)  # the paper's four (section 4)
    for name, module in found.items():
        assert module == f"{ALGORITHMS_PACKAGE}.{name.replace('-', '_')}", (name, module)
    assert len(set(found.values())) == len(found)  # one module each
    # the registry lists each of them: what a fresh interpreter finds (see _registry_facts)
    facts = _registry_facts()
    assert facts["algorithms"] == found


def test_no_algorithm_name_is_compared_or_listed_outside_the_algorithms_package():
    tree = Tree.read(SRC)
    assert algorithm_name_uses(tree, set(algorithm_names(tree))) == []


def test_one_policy_registry_and_one_algorithm_list():
    tree = Tree.read(SRC)
    homes = definitions(tree, {"load_policy", "register_policy_loader", "policy_names", "make_policy", "POLICIES",
                               "REFERENCE_POLICIES", "_LOADERS"})
    assert all(where == ["hdrl_planner.policies"] for where in homes.values()), homes
    homes = definitions(tree, {"ALGORITHMS", "ALGOS", "algorithm_levels", "make_agent", "LearnedPolicy",
                               "default_model_path", "NUM_LAYERS", "OUTSIDE_VALUE", "REPLAY_TOPICS"})
    assert homes["ALGORITHMS"] == homes["ALGOS"] == [ALGORITHMS_PACKAGE], homes  # cost.py, algos.py: aliases
    assert homes["make_agent"] == [ALGORITHMS_PACKAGE]
    assert homes["LearnedPolicy"] == homes["default_model_path"] == ["hdrl_planner.learning.learned"]
    assert homes["OUTSIDE_VALUE"] == homes["NUM_LAYERS"] == ["hdrl_planner.observation"]
    assert homes["REPLAY_TOPICS"] == ["hdrl_interfaces.topics"]
    facts = _registry_facts()
    assert facts["ros_policy_is_the_registry"] and facts["learned_is_a_string"]


def test_the_registries_import_neither_torch_nor_rclpy():
    facts = _registry_facts()
    assert facts["loaded"] == {"torch": False, "rclpy": False}, facts
    # and what the actors-file checks read off the registry, torch-free
    assert facts["lower_actor"].items() >= {"tbh-ddpg": True, "tbjn-ddpg": False, "tbh-sac": True,
                                            "tdma-ddpg": False}.items()
    assert facts["upper_learner"].items() >= {"tbh-ddpg": "DDPGLearner", "tbjn-ddpg": "DDPGLearner",
                                              "tbh-sac": "SACLearner", "tdma-ddpg": "DDPGLearner"}.items()


_FACTS: dict | None = None
_FACTS_SCRIPT = """
import json, sys
from hdrl_planner.learning.algorithms import ALGORITHMS
from hdrl_planner import policies
from hdrl_planner.learning import actors_file, learned
from hdrl_planner.ros import policy as ros_policy
from hdrl_planner.cli import build_parser
build_parser()  # every command group registered: the CLI starts without torch
print(json.dumps({
    "algorithms": {name: cls.__module__ for name, cls in ALGORITHMS.items()},
    "lower_actor": {name: cls.has_lower_actor() for name, cls in ALGORITHMS.items()},
    "upper_learner": {name: cls.upper_learner() for name, cls in ALGORITHMS.items()},
    "ros_policy_is_the_registry": ros_policy.load_policy is policies.load_policy
        and ros_policy.register_policy_loader is policies.register_policy_loader,
    "learned_is_a_string": policies._LOADERS["learned"] == "hdrl_planner.learning.learned:load",
    "loaded": {m: m in sys.modules for m in ("torch", "rclpy")},
}))
"""


def _registry_facts() -> dict:
    """What a fresh interpreter sees after importing the registries (run once per session)."""
    global _FACTS
    if _FACTS is None:
        out = subprocess.run([sys.executable, "-c", _FACTS_SCRIPT], capture_output=True, text=True, timeout=120,
                             env=os.environ.copy(), check=True)
        _FACTS = json.loads(out.stdout)
    return _FACTS


def test_the_concept_checks_can_fail(tmp_path):
    src = tmp_path / "src"
    _package(src, "hdrl_planner", {
        "__init__.py": "", "learning/__init__.py": "", "learning/algorithms/__init__.py": "",
        "learning/algorithms/mine.py": 'class Mine:\n    algo = "mine"\n',
        "learning/algorithms/other.py": 'class Other:\n    algo = "other"\n',
        "train.py": 'def f(algo):\n    if algo == "mine":\n        return 1\n    return algo in ("x", "other")\n',
        "names.py": 'NAMES = ("mine", "other")\nONE = ("mine", 1)\n',
        "policies.py": "def load_policy():\n    pass\n", "ros_policy.py": "def load_policy():\n    pass\n"})
    tree = Tree.read(src)
    names = algorithm_names(tree)
    assert names == {"mine": "hdrl_planner.learning.algorithms.mine", "other": "hdrl_planner.learning.algorithms.other"}
    assert algorithm_name_uses(tree, set(names)) == ["hdrl_planner.names:1 lists mine, other",
                                                     "hdrl_planner.train:2 compares with mine",
                                                     "hdrl_planner.train:4 compares with other"]
    assert definitions(tree, {"load_policy", "NAMES"}) == {
        "load_policy": ["hdrl_planner.policies", "hdrl_planner.ros_policy"], "NAMES": ["hdrl_planner.names"]}


if __name__ == "__main__":
    r = check(SRC)
    for title, rows in (("module-level cycles", r.module_cycles), ("function-level cycles", r.function_cycles),
                        ("undeclared", r.undeclared), ("forbidden", r.forbidden),
                        ("package cycles", r.package_cycles), ("ROS in ROS-free modules", r.ros_in_core)):
        print(f"{title}: {len(rows)}")
        for row in rows:
            print("   ", row)
