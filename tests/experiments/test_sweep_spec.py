"""Sweep specifications: validation (every error names its field), expansion, draws."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pfaffian.errors import ValidationError
from pfaffian.experiments.sweep_spec import (
    drawable,
    load_sweep_spec,
    parse_distribution,
    parse_sweep_spec,
    physical_check,
)
from pfaffian.models.rover_uncertainty import PAPER_UNCERTAINTY
from pfaffian.models.vehicle import vehicle_by_name

ROVER = vehicle_by_name("rover")
ROVER_RANGES = drawable(ROVER)

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"

BASE = {
    "name": "unit",
    "scenario": "paper.toml",
    "samples": 3,
    "seed": 11,
    "duration_s": 2.0,
    "overrides": {"metrics": {"steady_state_start_s": 0.5}},
    "grid": {"controller": ["opid", "ors"], "kappa": [0.2, 0.55], "tf_s": [5.0, 10.0]},
    "distributions": {
        "m_l": {
            "kind": "truncated_normal",
            "mean": 250.0,
            "std": 30.0,
            "low": 200.0,
            "high": 300.0,
        },
        "friction": {"kind": "uniform", "low": 100.0, "high": 180.0},
    },
}


DELETE = object()


def modified(changes):
    """BASE with changes; ``a__b__c`` keys address nested tables, DELETE removes a key."""
    raw = copy.deepcopy(BASE)
    for dotted, value in changes.items():
        *path, last = dotted.split("__")
        target = raw
        for part in path:
            target = target.setdefault(part, {})
        if value is DELETE:
            target.pop(last)
        else:
            target[last] = value
    return raw


def spec_with(**changes):
    return modified(changes)


def parse(raw):
    return parse_sweep_spec(raw, SCENARIOS)


# --------------------------------------------------------------------------- validation
INVALID = [
    ({"sampels": 3}, "sampels"),
    ({"scenario": DELETE}, "scenario"),
    ({"scenario": 3}, "scenario"),
    ({"scenario": "missing.toml"}, "scenario"),
    ({"samples": 0}, "samples"),
    ({"samples": "3"}, "samples"),
    ({"samples": 2.5}, "samples"),
    ({"seed": -1}, "seed"),
    ({"duration_s": 5000.0}, "duration_s"),
    ({"duration_s": "long"}, "duration_s"),
    ({"overrides__metrics__steady_state_start_s": 5.0}, "duration_s"),
    ({"overrides__controller": {"eps1": 0.5}}, "overrides.controller.eps1"),
    ({"overrides__bogus": {"x": 1}}, "overrides.bogus"),
    ({"overrides__vehicle": {"wheels": 6}}, "overrides.vehicle.wheels"),
    ({"grid__gamma": [1.0]}, "grid.gamma"),
    ({"grid__kappa": []}, "grid.kappa"),
    ({"grid__kappa": 0.5}, "grid.kappa"),
    ({"grid__kappa": [0.2, -1.0]}, "grid.kappa[1]"),
    ({"grid__kappa": [0.2, 0.2]}, "grid.kappa[1]"),
    ({"grid__eps1": [0.5]}, "grid.eps1[0]"),
    ({"grid__tf_s": [0.0]}, "grid.tf_s[0]"),
    ({"grid__Kv": [[1.0, -1.0]]}, "grid.Kv[0]"),
    ({"grid__Ke": [[1.0, 1.0, 1.0]]}, "grid.Ke[0]"),
    ({"grid__controller": ["pid"]}, "grid.controller[0]"),
    ({"grid__uncertainty_scale": [-0.5]}, "grid.uncertainty_scale[0]"),
    ({"grid__uncertainty_scale": [1000.0]}, "grid.uncertainty_scale[0]"),
    ({"distributions__m_q": {"kind": "uniform", "low": 0.0, "high": 1.0}}, "distributions.m_q"),
    ({"distributions__g_u": {"kind": "uniform", "low": 1.0, "high": 2.0}}, "distributions.g_u"),
    ({"distributions__m_l": 250.0}, "distributions.m_l"),
    ({"distributions__m_l": {"kind": "lognormal"}}, "distributions.m_l.kind"),
    ({"distributions__m_l": {"kind": "uniform", "low": 1.0}}, "distributions.m_l.high"),
    (
        {"distributions__m_l": {"kind": "uniform", "low": 1.0, "high": 2.0, "mean": 1.5}},
        "distributions.m_l.mean",
    ),
    (
        {"distributions__m_l": {"kind": "uniform", "low": -1.0, "high": 2.0}},
        "distributions.m_l.low",
    ),
    (
        {"distributions__m_l": {"kind": "uniform", "low": 3.0, "high": 2.0}},
        "distributions.m_l.high",
    ),
    (
        {"distributions__m_l": {"kind": "normal", "mean": 250.0, "std": 0.0}},
        "distributions.m_l.std",
    ),
    (
        {"distributions__m_l": {"kind": "normal", "mean": "heavy", "std": 1.0}},
        "distributions.m_l.mean",
    ),
    ({"distributions": {}, "samples": 2}, "samples"),
    ({"batch_size": 0}, "batch_size"),
    ({"report__tracking_tolerance_m": 0.0}, "report.tracking_tolerance_m"),
    ({"report__error_metric": "max_torque"}, "report.error_metric"),
    ({"report__chattering_metric": "noise"}, "report.chattering_metric"),
    ({"report__colour": "red"}, "report.colour"),
    ({"name": 5}, "name"),
]


@pytest.mark.parametrize(("changes", "field"), INVALID, ids=[f for _, f in INVALID])
def test_invalid_spec_names_the_field(changes, field):
    with pytest.raises(ValidationError) as info:
        parse(modified(changes))
    assert info.value.field == field
    assert str(info.value).startswith(field)


def test_range_errors_state_the_allowed_range():
    for changes, field in [
        ({"grid__eps1": [0.5]}, "grid.eps1[0]"),
        (
            {"distributions__m_l": {"kind": "uniform", "low": -1.0, "high": 2.0}},
            "distributions.m_l.low",
        ),
        ({"samples": 0}, "samples"),
    ]:
        with pytest.raises(ValidationError) as info:
            parse(spec_with(**changes))
        assert info.value.field == field
        assert info.value.allowed


def test_load_errors(tmp_path):
    with pytest.raises(ValidationError) as info:
        load_sweep_spec(tmp_path / "none.toml")
    assert info.value.field == "spec"
    broken = tmp_path / "broken.toml"
    broken.write_text("samples = [\n")
    with pytest.raises(ValidationError) as info:
        load_sweep_spec(broken)
    assert info.value.field == "spec"


def test_scenario_path_is_relative_to_the_spec(tmp_path):
    path = tmp_path / "sub" / "spec.toml"
    path.parent.mkdir()
    path.write_text(f'scenario = "{SCENARIOS / "paper.toml"}"\nduration_s = 20.0\n')
    spec = load_sweep_spec(path)
    assert spec.name == "spec"
    assert spec.base.values["simulation"]["duration_s"] == 20.0
    relative = tmp_path / "rel.toml"
    (tmp_path / "copy.toml").write_text((SCENARIOS / "paper.toml").read_text())
    relative.write_text('scenario = "copy.toml"\n')
    assert (
        load_sweep_spec(relative).base.values
        == load_sweep_spec(path).base.with_changes({"simulation": {"duration_s": 120.0}}).values
    )


def test_demo_spec_is_valid():
    spec = load_sweep_spec(SCENARIOS / "sweep-demo.toml")
    assert 15 <= len(spec.cases) <= 30
    assert set(spec.grid["controller"]) == {"opid", "ors"}
    assert len(spec.grid["kappa"]) > 1


# --------------------------------------------------------------------------- expansion
def test_points_and_cases():
    spec = parse(BASE)
    # OPID ignores kappa: 2 tf values; ORS: 2 kappa x 2 tf
    assert len(spec.points) == 2 + 4
    assert len(spec.cases) == 6 * 3
    assert [c.index for c in spec.cases] == list(range(18))
    opid = [p for p in spec.points if p["controller"] == "opid"]
    assert all(p["kappa"] is None and p["beta0"] is None for p in opid)
    assert spec.varying_axes == ("controller", "kappa", "tf_s")
    keys = [c.key for c in spec.cases]
    assert len(set(keys)) == len(keys)
    first = spec.cases[0]
    assert "kappa" not in first.changes["controller"]
    assert first.changes["controller"]["Kv"] == [1.0, 1.0]


def test_fingerprint_depends_on_cases_only():
    spec = parse(BASE)
    assert parse(copy.deepcopy(BASE)).fingerprint == spec.fingerprint
    assert parse(spec_with(batch_size=7)).fingerprint == spec.fingerprint
    assert parse(spec_with(report__tracking_tolerance_m=0.2)).fingerprint == spec.fingerprint
    assert parse(spec_with(seed=12)).fingerprint != spec.fingerprint
    assert parse(spec_with(samples=4)).fingerprint != spec.fingerprint


def test_draws_are_common_across_points_and_reproducible():
    spec = parse(BASE)
    by_sample = {}
    for case in spec.cases:
        drawn = (case.uncertainty["m_l"], case.uncertainty["friction"])
        by_sample.setdefault(case.sample, set()).add(drawn)
    assert all(len(values) == 1 for values in by_sample.values())
    assert len({next(iter(v)) for v in by_sample.values()}) == spec.samples
    again = parse(copy.deepcopy(BASE))
    assert [c.uncertainty for c in again.cases] == [c.uncertainty for c in spec.cases]
    other = parse(spec_with(seed=12))
    assert other.cases[0].uncertainty["m_l"] != spec.cases[0].uncertainty["m_l"]


def test_draws_of_a_parameter_do_not_depend_on_the_others():
    spec = parse(BASE)
    extra = spec_with(distributions__R_u={"kind": "uniform", "low": 0.2, "high": 0.4})
    more = parse(extra)
    assert [c.uncertainty["m_l"] for c in more.cases] == [c.uncertainty["m_l"] for c in spec.cases]
    assert len({c.uncertainty["R_u"] for c in more.cases}) == spec.samples


def test_uncertainty_scale_multiplies_magnitudes_and_keeps_rates_consistent():
    spec = parse(spec_with(grid__uncertainty_scale=[0.0, 1.0, 2.0], distributions={}, samples=1))
    by_scale = {c.settings["uncertainty_scale"]: c.uncertainty for c in spec.cases}
    one, two, zero = by_scale[1.0], by_scale[2.0], by_scale[0.0]
    assert one == {k: v for k, v in PAPER_UNCERTAINTY.items()}
    for name in ROVER.scaled_uncertainties:
        assert two[name] == pytest.approx(2 * one[name])
        assert zero[name] == 0.0
    for rate in ROVER.derived_rates:
        assert two[rate] == pytest.approx(2 * one[rate])  # amplitude doubled, frequency not
    for name in ("x_l_frequency", "R_u", "g_u"):
        assert two[name] == one[name]


def test_printed_rates_follow_drawn_frequencies():
    raw = spec_with(
        distributions={"x_l_frequency": {"kind": "uniform", "low": 0.5, "high": 0.6}}, samples=2
    )
    case = parse(raw).cases[0]
    base = PAPER_UNCERTAINTY
    expected = base["x_l_rate_printed"] * case.uncertainty["x_l_frequency"] / base["x_l_frequency"]
    assert case.uncertainty["x_l_rate_printed"] == pytest.approx(expected)
    assert case.uncertainty["y_l_rate_printed"] == base["y_l_rate_printed"]


def test_scalar_gain_grid_means_both_diagonal_entries():
    spec = parse(spec_with(grid={"controller": ["ors"], "Kv": [0.5, [1.0, 2.0]]}))
    assert spec.grid["Kv"] == ((0.5, 0.5), (1.0, 2.0))
    assert spec.cases[0].changes["controller"]["Kv"] == [0.5, 0.5]


# --------------------------------------------------------------------------- distributions
@settings(max_examples=40, deadline=None)
@given(
    mean=st.floats(0.0, 500.0),
    std=st.floats(0.01, 200.0),
    low=st.floats(0.0, 400.0),
    width=st.floats(0.01, 100.0),
    seed=st.integers(0, 2**32 - 1),
)
def test_truncated_normal_stays_in_bounds(mean, std, low, width, seed):
    dist = parse_distribution(
        "m_l",
        {"kind": "truncated_normal", "mean": mean, "std": std, "low": low, "high": low + width},
        ROVER_RANGES,
    )
    value = dist.sample(np.random.default_rng(seed))
    assert low <= value <= low + width
    assert math.isfinite(value)


def test_distribution_moments():
    rng = np.random.default_rng(3)
    uniform = parse_distribution(
        "friction", {"kind": "uniform", "low": 100.0, "high": 200.0}, ROVER_RANGES
    )
    normal = parse_distribution("m_l", {"kind": "normal", "mean": 250.0, "std": 10.0}, ROVER_RANGES)
    u = np.array([uniform.sample(rng) for _ in range(4000)])
    n = np.array([normal.sample(rng) for _ in range(4000)])
    assert u.min() >= 100 and u.max() <= 200 and abs(u.mean() - 150) < 3
    assert abs(n.mean() - 250) < 1 and abs(n.std() - 10) < 0.5
    assert uniform.to_dict() == {"kind": "uniform", "low": 100.0, "high": 200.0}


def test_physical_check():
    physical_check("m_l", 0.0, ROVER_RANGES)
    with pytest.raises(ValidationError) as info:
        physical_check("m_l", -1.0, ROVER_RANGES)
    assert info.value.field == "distributions.m_l"
    assert set(ROVER_RANGES) == set(PAPER_UNCERTAINTY) - {"g_u", *ROVER.derived_rates}
    assert set(drawable(vehicle_by_name("car"))) == set(vehicle_by_name("car").uncertainty_defaults)


def test_any_vehicle_can_be_swept_with_its_own_parameters():
    spec = load_sweep_spec(SCENARIOS / "car-sweep.toml")
    assert spec.base.model == "car"
    case = spec.cases[0]
    assert "drag" in case.uncertainty and "m_u_mean" not in case.uncertainty
    assert len(spec.cases) == 16
    scaled = spec.uncertainty(spec.draws(0), 2.0)
    assert scaled["drag"] == 2.0 * spec.base.values["uncertainty"]["drag"]
    raw = {
        "scenario": "car-lane-change.toml",
        "distributions": {"m_u_mean": {"kind": "uniform", "low": 0.1, "high": 0.2}},
    }
    with pytest.raises(ValidationError) as info:
        parse_sweep_spec(raw, SCENARIOS / "vehicles")
    assert info.value.field == "distributions.m_u_mean"
    assert "drag" in info.value.allowed and "m_u_mean" not in info.value.allowed
