"""House rules on imports: only one module imports rerun; only the linearise and design
modules import python-control; the core of subsim_ctrl never imports controllers."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def imports_of(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module.split(".")[0])
    return names


def modules(package: str):
    return sorted((ROOT / package).rglob("*.py"))


def test_only_one_module_imports_rerun():
    users = [p.relative_to(ROOT).as_posix() for p in modules("subsim_ctrl") + modules("controllers")
             if "rerun" in imports_of(p)]
    assert len(users) <= 1, users
    assert all(u.startswith("subsim_ctrl/recording") for u in users), users


def test_only_linearise_and_design_modules_import_control():
    users = [p.relative_to(ROOT).as_posix() for p in modules("subsim_ctrl") + modules("controllers")
             if "control" in imports_of(p)]
    assert users, "python-control is used somewhere (nlsys at least)"
    assert all(u.startswith(("subsim_ctrl/linear/", "controllers/")) for u in users), users


def test_core_never_imports_controllers():
    users = [p.relative_to(ROOT).as_posix() for p in modules("subsim_ctrl")
             if "controllers" in imports_of(p) and p.name != "cli.py"]
    assert users == []
