"""pfaffian.interop sits on top: it imports the core, and nothing in the core imports it."""

import ast
from pathlib import Path

import pfaffian

ROOT = Path(pfaffian.__file__).parent
#: Layers the interop package may use (DESIGN.md: describe, analyse, control, simulate).
ALLOWED = {"errors", "mechanics", "analysis", "control", "sim", "interop"}


def imported_pfaffian_modules(path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module]
        elif isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        else:
            continue
        for name in names:
            if name == "pfaffian" or name.startswith("pfaffian."):
                yield name


def test_core_does_not_import_interop():
    offenders = [
        str(path.relative_to(ROOT))
        for path in ROOT.rglob("*.py")
        if "interop" not in path.relative_to(ROOT).parts
        and any(m.startswith("pfaffian.interop") for m in imported_pfaffian_modules(path))
    ]
    assert not offenders


def test_interop_imports_only_lower_layers():
    used = {
        module.split(".")[1]
        for path in (ROOT / "interop").rglob("*.py")
        for module in imported_pfaffian_modules(path)
        if "." in module
    }
    assert used <= ALLOWED, used - ALLOWED
