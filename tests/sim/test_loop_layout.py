"""The closed loop's layout: one table read by name on both sides (pfaffian.sim.loop_layout)."""

import ast
from pathlib import Path

import numpy as np
import pytest

import pfaffian.sim
from pfaffian.errors import ValidationError
from pfaffian.mechanics.codegen import STUB_HEADER, read_template
from pfaffian.sim.loop_layout import (
    INITIAL_SLOTS,
    LOOP_TERMS,
    ControlTerms,
    LoopSizes,
    Slot,
    Workspace,
    initial_metrics,
    make_logs,
    make_workspace,
    metric_blocks,
)

SIM = Path(pfaffian.sim.__file__).parent
TEMPLATES = [SIM / "closed_loop.py.tmpl", *sorted((SIM.parent / "mechanics").glob("*.py.tmpl"))]


def test_loop_terms_declaration_matches_the_table():
    stub = ast.parse((SIM / "generated_loop.pyi").read_text())
    functions = {node.name: node for node in stub.body if isinstance(node, ast.FunctionDef)}
    declaration = functions["loop_terms"]
    parameters = [a.arg for a in declaration.args.args]
    assert parameters == ["q", "q_dep", "eta", "t", "theta", *LOOP_TERMS]
    # each output is the work array it fills: the controller's terms, then the workspace's
    controller = len(ControlTerms._fields)
    assert LOOP_TERMS[:controller] == ControlTerms._fields
    assert set(LOOP_TERMS[controller:]) <= set(Workspace._fields)


def test_metric_blocks_follow_the_fixed_slots_without_overlap():
    blocks = metric_blocks(3, 8)
    assert blocks.angles == len(Slot) == max(Slot) + 1
    assert (blocks.peaks - blocks.angles, blocks.hp_sumsq - blocks.peaks) == (3, 8)
    assert (blocks.hp_peak - blocks.hp_sumsq, blocks.size - blocks.hp_peak) == (8, 8)
    metrics = initial_metrics(blocks)
    assert metrics.shape == (blocks.size,)
    for slot in Slot:
        assert metrics[slot] == INITIAL_SLOTS.get(slot, 0.0)


def test_work_arrays_and_logs_take_their_annotated_shapes():
    sizes = LoopSizes(n=7, b=2, s=8, nfull=9)
    ws = make_workspace(sizes)
    assert ws.z.shape == (sizes.nz,) and ws.kd.shape == (4, sizes.nz)
    assert ws.terms.B.shape == ws.measured.B.shape == (2, 8) and ws.N.shape == (7, 2)
    assert ws.scratch.G.shape == (2, 2) and ws.terms.B is not ws.measured.B
    logs = make_logs(sizes, 11)
    assert logs.z.shape == (11, 9) and logs.sample.shape == (11, 5, 2)
    arrays = [a for field in ws for a in (field if isinstance(field, tuple) else (field,))]
    assert all(isinstance(a, np.ndarray) and a.dtype == np.float64 for a in (*arrays, *logs))


@pytest.mark.parametrize("path", TEMPLATES, ids=lambda p: p.name)
def test_templates_lose_their_stub_header_at_generation(path):
    text = path.read_text()
    assert STUB_HEADER[0] in text and "noqa" not in text
    source = read_template(path)
    assert "TYPE_CHECKING" not in source and STUB_HEADER[0] not in source
    compile(source, path.name, "exec")


def test_a_template_without_a_stub_header_is_refused(tmp_path):
    path = tmp_path / "loop.py.tmpl"
    path.write_text("x = 1\n")
    with pytest.raises(ValidationError, match="no stub header") as error:
        read_template(path)
    assert error.value.field == "template"
