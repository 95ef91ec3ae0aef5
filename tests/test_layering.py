"""Every layer imports only the layers to its left, and nothing below the presentation prints.

The layers and what each may import (docs/architecture.md); checked on every import
statement of every module (including imports inside functions), parsed, not executed.
"""

import ast
from pathlib import Path

import pytest

import pfaffian

ROOT = Path(pfaffian.__file__).parent
BASE = {"errors", "checks", "schema", "files", "folders", "_lazy", "metric_names"}
CORE = BASE | {"mechanics", "analysis", "control", "sim"}
#: Layer → the pfaffian layers it may import (besides itself).
ALLOWED = {
    "errors": set(),
    "checks": {"errors"},
    "schema": {"errors", "checks"},
    "files": {"errors"},
    "folders": {"errors", "files"},
    "_lazy": set(),
    "metric_names": set(),
    "mechanics": BASE,
    "analysis": BASE | {"mechanics"},
    "control": BASE | {"mechanics"},
    "sim": BASE | {"mechanics", "control"},
    "models": CORE,
    "benchmarks": CORE | {"models", "interop"},
    "interop": BASE | {"mechanics", "analysis", "control", "sim"},
    "plants": CORE | {"models"},
    "experiments": CORE | {"models", "plants"},
    "plotting": CORE | {"models", "plants", "experiments"},
    "report": CORE | {"models", "plants", "experiments", "plotting"},
    "console": {"errors"},
    "cli": CORE
    | {"models", "benchmarks", "plants", "experiments", "plotting", "report", "interop", "console"},
}
#: Layers that may write to the terminal.
PRESENTATION = {"cli", "console"}


def layer_of(path):
    parts = path.relative_to(ROOT).parts
    return parts[0] if len(parts) > 1 else path.stem


def modules_by_layer():
    layers = {}
    for path in sorted(ROOT.rglob("*.py")):
        if path.relative_to(ROOT) != Path("__init__.py"):  # the facade names every layer
            layers.setdefault(layer_of(path), []).append(path)
    return layers


LAYERS = modules_by_layer()


def imported_layers(path):
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module]
        elif isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        else:
            continue
        for name in names:
            if name.startswith("pfaffian."):
                yield name.split(".")[1]


def test_every_layer_is_in_the_table():
    assert set(LAYERS) == set(ALLOWED)


@pytest.mark.parametrize("layer", sorted(ALLOWED))
def test_layer_imports_only_the_layers_to_its_left(layer):
    offenders = {
        f"{path.relative_to(ROOT)} imports pfaffian.{used}"
        for path in LAYERS[layer]
        for used in imported_layers(path)
        if used != layer and used not in ALLOWED[layer]
    }
    assert not offenders, sorted(offenders)


@pytest.mark.parametrize("layer", sorted(set(ALLOWED) - PRESENTATION))
def test_nothing_below_the_presentation_prints(layer):
    printing = [
        f"{path.relative_to(ROOT)}:{node.lineno}"
        for path in LAYERS[layer]
        for node in ast.walk(ast.parse(path.read_text()))
        if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "print"
    ]
    assert not printing
