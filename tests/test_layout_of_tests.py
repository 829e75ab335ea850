"""The tests mirror the packages (issue 9, docs/ARCHITECTURE.md): every test module sits in the
folder of the package it tests, and this file is the only test module directly in tests/.

pytest imports the test modules with its default ``prepend`` import mode, and there is no
``__init__.py`` under tests/: every folder's modules share one namespace, so two modules with the
same name in two folders would clash.  That is checked here too (conftest.py files excepted:
pytest imports each of them on its own)."""

from __future__ import annotations

from pathlib import Path

TESTS = Path(__file__).resolve().parent
#: tests/<folder>/ for each package (hdrl_planner is split as its sub-packages are) and scripts/
FOLDERS = ("interfaces", "uav_sim", "iot_field", "planner", "learning", "ros", "scripts")
ROOT_TESTS = (Path(__file__).name,)


def _python_files(root: Path) -> list[Path]:
    return sorted(p for p in root.rglob("*.py") if "__pycache__" not in p.parts)


def misplaced(root: Path) -> list[str]:
    """What is wrong with the layout of the test tree ``root`` (one line per problem)."""
    problems = []
    files = _python_files(root)
    for path in files:
        rel = path.relative_to(root)
        if path.name == "__init__.py":
            problems.append(f"{rel}: no __init__.py under tests/ (the folders are not packages)")
        if not path.name.startswith("test_"):
            continue
        if len(rel.parts) == 1:
            if path.name not in ROOT_TESTS:
                problems.append(f"{rel}: a test module directly in tests/; move it to tests/<folder>/, "
                                f"the folder of the package it tests ({', '.join(FOLDERS)})")
        elif len(rel.parts) != 2 or rel.parts[0] not in FOLDERS:
            problems.append(f"{rel}: not in a package folder of tests/ ({', '.join(FOLDERS)})")
    by_name: dict[str, list[str]] = {}
    for path in files:
        if path.name not in ("conftest.py", "__init__.py"):
            by_name.setdefault(path.name, []).append(str(path.relative_to(root)))
    problems += [f"{name}: one module name in {len(paths)} places ({', '.join(paths)}); pytest imports "
                 "them as one module" for name, paths in sorted(by_name.items()) if len(paths) > 1]
    return problems


def test_every_test_module_is_in_its_package_folder():
    assert misplaced(TESTS) == []


def test_every_package_folder_has_tests():
    assert [f for f in FOLDERS if not list((TESTS / f).glob("test_*.py"))] == []


def test_the_layout_check_can_fail(tmp_path):
    for rel in (Path(__file__).name, "planner/test_ok.py", "ros/helpers.py", "ros/conftest.py", "conftest.py",
                "test_stray.py", "elsewhere/test_x.py", "planner/deep/test_y.py", "learning/test_ok.py",
                "scripts/helpers.py", "data/__init__.py"):
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text("")
    problems = misplaced(tmp_path)
    assert [p.split(":")[0] for p in problems] == ["data/__init__.py", "elsewhere/test_x.py",
                                                  "planner/deep/test_y.py", "test_stray.py", "helpers.py",
                                                  "test_ok.py"]
    assert "ros/helpers.py, scripts/helpers.py" in problems[-2]


def test_test_folders_do_not_shadow_the_packages():
    # tests/uav_sim and tests/iot_field share their packages' names, and pytest puts tests/ on
    # sys.path; the pyproject's pytest `pythonpath` puts the source folders first, so a lookup
    # (importlib.util.find_spec, as ros/graph.package_data_dir does) finds the real package.  The
    # path-based finder is asked directly: find_spec would answer from sys.modules once imported.
    import importlib.machinery
    from pathlib import Path

    src = Path(__file__).resolve().parents[1] / "src"
    for name in ("uav_sim", "iot_field", "hdrl_interfaces", "hdrl_planner"):
        spec = importlib.machinery.PathFinder.find_spec(name)
        assert spec is not None and spec.origin is not None, name  # not a namespace package
        assert Path(spec.origin).resolve().is_relative_to(src), (name, spec.origin)
