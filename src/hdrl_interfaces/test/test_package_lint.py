"""Package lint, ament style (``colcon test`` runs it; ament_flake8/ament_copyright are not
available to this project, so this is a stdlib stand-in):

* every Python file of the package compiles (no SyntaxError, no SyntaxWarning), has a module
  docstring (the header the project uses instead of a copyright line), no tab indentation and no
  trailing whitespace;
* ``package.xml`` is a valid format-3 manifest of this package (name = directory, version,
  description, maintainer, license, ``ament_python`` build type);
* ``package.xml`` declares (depend / exec_depend) every non-stdlib module the package imports, by
  its ROS package name or its rosdep key (:data:`ROSDEP_KEYS`), except the imports listed in
  :data:`UNDECLARED` (none since hdrl_interfaces, issue 9).

This file is identical in every package of the workspace (``tests/ros/test_colcon.py`` checks it).
"""

from __future__ import annotations

import ast
import sys
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parents[1]
PACKAGE = PACKAGE_DIR.name
#: Python import name -> rosdep key (the others are ROS packages of the same name).
ROSDEP_KEYS = {"numpy": "python3-numpy", "yaml": "python3-yaml", "matplotlib": "python3-matplotlib",
               "torch": "python3-pytorch-pip", "gymnasium": "python3-gymnasium-pip",
               "rosbags": "python3-rosbags-pip", "ray": "python3-ray-pip"}
#: Imported only by setup.py (the build tool of ament_python).
BUILD_ONLY = {"setuptools"}
#: package -> imports it may not declare, with the reason.  Empty: the nodes' shared layer is the
#: hdrl_interfaces package (issue 9), so no package imports one that depends on it.
UNDECLARED: dict[str, dict[str, str]] = {}


def sources() -> list[Path]:
    return sorted(p for p in PACKAGE_DIR.rglob("*.py")
                  if not {"build", "install", "log"} & set(p.relative_to(PACKAGE_DIR).parts[:-1]))


def imported_modules() -> set[str]:
    """Top-level names of every absolute import in the package's sources (setup.py and tests aside)."""
    out: set[str] = set()
    for path in sources():
        if path.name == "setup.py" or path.relative_to(PACKAGE_DIR).parts[0] == "test":
            continue
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                out |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                out.add(node.module.split(".")[0])
    return out


def manifest() -> ET.Element:
    return ET.parse(PACKAGE_DIR / "package.xml").getroot()


def test_sources_compile_and_are_clean():
    files = sources()
    assert any(p.parent.name == PACKAGE for p in files), f"no modules found under {PACKAGE_DIR}"
    problems = []
    for path in files:
        text = path.read_text()
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # a SyntaxWarning (e.g. an invalid escape) fails too
            try:
                tree = compile(text, str(path), "exec", ast.PyCF_ONLY_AST)
            except (SyntaxError, SyntaxWarning) as exc:
                problems.append(f"{path}: {exc}")
                continue
        if not ast.get_docstring(tree):
            problems.append(f"{path}: no module docstring")
        for n, line in enumerate(text.splitlines(), 1):
            if line != line.rstrip():
                problems.append(f"{path}:{n}: trailing whitespace")
            if line[: len(line) - len(line.lstrip())].count("\t"):
                problems.append(f"{path}:{n}: tab indentation")
    assert not problems, "\n".join(problems)


def test_package_xml_is_a_valid_manifest():
    root = manifest()
    assert root.tag == "package" and root.get("format") == "3"
    assert root.findtext("name") == PACKAGE
    for tag in ("version", "description", "license"):
        assert (root.findtext(tag) or "").strip(), f"package.xml has no <{tag}>"
    assert root.find("maintainer") is not None and root.find("maintainer").get("email")
    assert root.findtext("export/build_type") == "ament_python"
    names = [e.text for e in root if e.tag.endswith("depend")]
    assert len(names) == len(set(names)), "a dependency is declared twice"


def test_package_xml_declares_every_import():
    root = manifest()
    declared = {e.text.strip() for e in root if e.tag in ("depend", "exec_depend")}
    stdlib = set(sys.stdlib_module_names)
    imports = imported_modules() - stdlib - BUILD_ONLY - {PACKAGE}
    allowed = UNDECLARED.get(PACKAGE, {})
    assert set(allowed) <= imports, f"{PACKAGE} no longer imports {set(allowed) - imports}: drop it from UNDECLARED"
    wanted = {ROSDEP_KEYS.get(m, m) for m in imports - set(allowed)}
    missing = sorted(wanted - declared)
    assert not missing, f"{PACKAGE}/package.xml does not declare: {', '.join(missing)}"
    assert not set(allowed) & declared, f"{PACKAGE}/package.xml declares {set(allowed) & declared}: a cycle"
