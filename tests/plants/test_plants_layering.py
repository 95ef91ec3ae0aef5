"""pfaffian.plants sits above sim and models, below experiments (DESIGN.md)."""

import ast
from pathlib import Path

import pfaffian

ROOT = Path(pfaffian.__file__).parent
ALLOWED = {"errors", "files", "mechanics", "control", "sim", "models", "plants"}
BELOW = ("mechanics", "analysis", "control", "sim", "models")


def _imports(path):
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield node.module
        elif isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)


def test_plants_import_only_lower_layers():
    used = {
        module.split(".")[1]
        for path in (ROOT / "plants").rglob("*.py")
        for module in _imports(path)
        if module.startswith("pfaffian.")
    }
    assert used <= ALLOWED, used - ALLOWED


def test_lower_layers_do_not_import_plants_or_mujoco():
    offenders = [
        str(path.relative_to(ROOT))
        for layer in BELOW
        for path in (ROOT / layer).rglob("*.py")
        for module in _imports(path)
        if module.startswith("pfaffian.plants") or module.split(".")[0] == "mujoco"
    ]
    assert not offenders
