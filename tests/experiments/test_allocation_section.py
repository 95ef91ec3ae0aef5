"""The [allocation] section: validation, both engines, and the infeasibility metric."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from pfaffian import cli
from pfaffian.control.allocation import PseudoInverseAllocator
from pfaffian.control.traction import LoadWeightedAllocator, TractionAllocator
from pfaffian.errors import ValidationError
from pfaffian.experiments.case import build_case, case_engine, run_case
from pfaffian.experiments.scenario import load_scenario, parse_scenario
from pfaffian.sim.metrics import UNITS

ROOT = Path(__file__).resolve().parents[2]
SHORT = {
    "simulation": {"duration_s": 0.1},
    "metrics": {"steady_state_start_s": 0.0, "speed_window_start_s": 0.0},
}


def paper(method: str, **sections):
    """The paper's rover, 0.1 s, with an allocation method and changed sections."""
    changes = {**SHORT, "allocation": {"method": method}, **sections}
    return load_scenario(ROOT / "scenarios" / "paper.toml").with_changes(changes)


def test_default_is_the_pseudo_inverse():
    assert parse_scenario({}).values["allocation"] == {"method": "pseudo_inverse"}


@pytest.mark.parametrize(
    ("raw", "fragment"),
    [
        ({"allocation": {"method": "magic"}}, "pseudo_inverse | load_weighted | traction"),
        ({"allocation": {"method": 3}}, "pseudo_inverse | load_weighted | traction"),
        (
            {"vehicle": {"name": "chaplygin-sleigh"}, "reference": {"kind": "lane-change"},
             "allocation": {"method": "traction"}},
            "no wheel contact description",
        ),
    ],
)  # fmt: skip
def test_bad_methods_name_the_field(raw, fragment):
    with pytest.raises(ValidationError) as info:
        parse_scenario(raw)
    assert info.value.field == "allocation.method"
    assert fragment in str(info.value) and "\n" not in str(info.value)
    with pytest.raises(ValidationError) as unknown:
        parse_scenario({"allocation": {"solver": "osqp"}})
    assert unknown.value.field == "allocation.solver"


def test_the_case_gets_the_allocator_of_its_method():
    kinds = {
        "pseudo_inverse": PseudoInverseAllocator,
        "load_weighted": LoadWeightedAllocator,
        "traction": TractionAllocator,
    }
    for method, kind in kinds.items():
        case = build_case(paper(method, actuators={"input_limit": 30.0}), "ors")
        assert type(case.tracker.allocator) is kind
        assert case_engine(case) == ("compiled" if method == "pseudo_inverse" else "reference")
    traction = case.tracker.allocator.traction
    # the rover: six wheels, each driven by its own spin input (1/R), steering drives none
    assert traction.drive.shape == (6, 8)
    np.testing.assert_allclose(np.sort(np.abs(traction.drive).sum(axis=1)), np.full(6, 1 / 0.3))
    assert traction.loads().sum() == pytest.approx(traction.mass * 1.636)
    assert np.all(traction.torque_limits == 30.0)


def test_compiled_engine_refuses_a_traction_allocation_in_one_line(tmp_path, capsys):
    case = build_case(paper("traction"), "ors")
    with pytest.raises(ValidationError) as info:
        run_case(case, "compiled")
    assert info.value.field == "allocation.method"
    scenario = tmp_path / "traction.toml"
    text = (ROOT / "scenarios" / "paper.toml").read_text()
    for key, value in (("duration_s", 0.1), ("steady_state_start_s", 0.0),
                       ("speed_window_start_s", 0.0)):  # fmt: skip
        text = "\n".join(
            f"{key} = {value}" if line.startswith(f"{key} =") else line
            for line in text.splitlines()
        )
    scenario.write_text(text + '\n[allocation]\nmethod = "traction"\n')
    status = cli.main(
        ["simulate", str(scenario), "--controller", "ors", "--out", str(tmp_path / "o")]
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2
    assert err[-1].startswith("pfaffian: error: allocation.method") and "reference" in err[-1]


def test_reference_engine_counts_infeasible_updates():
    # μ = 0.05 under lunar g carries ≈ 4.5 N·m per wheel: the start-up (0.5 m off the path)
    # asks for more at most updates; at μ = 1 the demand fits
    low = run_case(build_case(paper("traction", contact={"friction_coefficient": 0.05}), "ors"),
                   "reference")[1]  # fmt: skip
    high = run_case(build_case(paper("traction"), "ors"), "reference")[1]
    plain = run_case(build_case(paper("pseudo_inverse"), "ors"), "reference")[1]
    assert 0.5 < low.allocation_infeasible_fraction <= 1.0
    assert high.allocation_infeasible_fraction == 0.0
    assert plain.allocation_infeasible_fraction is None
    assert UNITS["allocation_infeasible_fraction"] == "1"
    assert json.loads(json.dumps(low.to_dict()))["allocation_infeasible_fraction"] > 0.5


def test_without_active_bounds_traction_equals_load_weighted_in_a_run():
    wide = {"contact": {"friction_coefficient": 10.0}}
    weighted, _ = run_case(build_case(paper("load_weighted", **wide), "ors"), "reference")
    traction, _ = run_case(build_case(paper("traction", **wide), "ors"), "reference")
    np.testing.assert_allclose(traction["tau"], weighted["tau"], rtol=1e-8, atol=1e-9)


def test_slip_plant_runs_the_traction_allocation():
    scenario = paper("traction", contact={"model": "slip", "friction_coefficient": 0.05})
    scenario = scenario.with_changes({"simulation": {"duration_s": 0.03}})
    result, metrics = run_case(build_case(scenario, "ors"), "reference")
    assert 0.5 < metrics.allocation_infeasible_fraction <= 1.0
    assert metrics.max_traction_utilisation is not None
    assert "allocation_infeasible" not in result.attributes  # a count, turned into the metric


def test_cli_exits_2_on_an_unknown_method(tmp_path, capsys):
    scenario = tmp_path / "magic.toml"
    text = (ROOT / "scenarios" / "paper.toml").read_text()
    scenario.write_text(text + '\n[allocation]\nmethod = "magic"\n')
    status = cli.main(["simulate", str(scenario), "--controller", "ors"])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2 and len(err) == 1
    assert err[0].startswith("pfaffian: error: allocation.method")
    assert "pseudo_inverse | load_weighted | traction" in err[0]
