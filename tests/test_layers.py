"""Imports point one way: cli -> experiments, envs, control, learning, planning, datasets ->
sim, mechanics, logs -> build -> spec. Read from the source (every import statement, lazy ones
included), so a new module that reaches upwards fails here."""

import ast
from pathlib import Path

import pytest

import mjsoft

ROOT = Path(mjsoft.__file__).parent
TIERS = {  # a package may import its own tier and those below, never one above
    "spec": 0, "build": 1, "sim": 2, "mechanics": 2, "logs": 2,
    "experiments": 3, "envs": 3, "control": 3, "learning": 3, "planning": 3, "datasets": 3,
    "cli": 4,
}


def imported_packages(path: Path) -> set[str]:
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        names = [node.module] if isinstance(node, ast.ImportFrom) and node.module else \
            [a.name for a in node.names] if isinstance(node, ast.Import) else []
        for name in names:
            parts = name.split(".")
            if parts[0] == "mjsoft" and len(parts) > 1 and parts[1] in TIERS:
                found.add(parts[1])
    return found


@pytest.mark.parametrize("package", sorted(TIERS))
def test_a_package_imports_nothing_above_its_tier(package):
    upward = {f"{path.relative_to(ROOT)} imports mjsoft.{other}"
              for path in (ROOT / package).rglob("*.py")
              for other in imported_packages(path) if TIERS[other] > TIERS[package]}
    assert not upward, sorted(upward)


def test_the_check_sees_an_upward_import(tmp_path):
    module = tmp_path / "m.py"
    module.write_text("def f():\n    from mjsoft.cli.main import main\n")
    assert imported_packages(module) == {"cli"}
