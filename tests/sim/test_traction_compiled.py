"""The compiled traction allocation equals pfaffian.control.traction (box_qp, both allocators)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

from pfaffian.control.traction import (
    LoadWeightedAllocator,
    TractionAllocator,
    WheelTraction,
    box_qp,
)
from pfaffian.errors import SingularityError, ValidationError
from pfaffian.sim.traction_compiled import compiled_allocate, compiled_box_qp
from pfaffian.sim.traction_layout import AllocationMethod, wheel_allocation

TOLERANCE = 1e-9
SQUARE = np.array([[1.0, 0.8], [1.0, -0.8], [-1.0, 0.8], [-1.0, -0.8]])
SIX = np.array([[1.2, 0.9], [1.2, -0.9], [0.0, 0.9], [0.0, -0.9], [-1.2, 0.9], [-1.2, -0.9]])


def close(a: np.ndarray, b: np.ndarray) -> float:
    """Largest difference relative to the size of the answer."""
    return float(np.max(np.abs(a - b), initial=0.0) / (1.0 + np.max(np.abs(b), initial=0.0)))


def wheels(positions, centre, mu, limits, drive=None) -> WheelTraction:
    """One motor per wheel (radius 0.3 m) and a steering input that drives none."""
    n = len(positions)
    if drive is None:
        drive = np.zeros((n, n + 1))
        drive[np.arange(n), np.arange(n)] = 1 / 0.3
    return WheelTraction(drive, positions, 500.0, centre, 1.636, mu, limits)


problems = st.fixed_dictionaries(
    {
        "seed": st.integers(0, 2**31 - 1),
        "rows": st.integers(1, 3),
        "layout": st.sampled_from(["square", "six"]),
        "mu": st.sampled_from([0.02, 0.05, 0.3, 0.6, 1.0, 10.0]),
        "scale": st.sampled_from([0.1, 1.0, 30.0, 300.0]),
        "forward": st.floats(-3.0, 3.0),  # a centre far forward lifts the rear wheels off
        "height": st.floats(0.0, 2.0),
        "limited": st.floats(0.0, 1.0),
        "rank_deficient": st.booleans(),
    }
)


def build(p):
    """A random allocation problem: the wheels and (B_r, b)."""
    rng = np.random.default_rng(p["seed"])
    positions = SQUARE if p["layout"] == "square" else SIX
    s = len(positions) + 1
    limits = np.where(rng.random(s) < p["limited"], rng.uniform(0.5, 20.0, s), np.inf)
    traction = wheels(positions, (p["forward"], 0.1, p["height"]), p["mu"], limits)
    B = rng.normal(size=(p["rows"], s))
    if p["rank_deficient"] and p["rows"] > 1:
        B[-1] = 2.0 * B[0]  # rank-deficient B_r
    b = rng.normal(size=p["rows"]) * p["scale"]
    return traction, B, b


@seed(13)
@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems)
def test_compiled_allocators_equal_the_python_ones(p):
    traction, B, b = build(p)
    for kind in (LoadWeightedAllocator, TractionAllocator):
        allocator = kind(traction)
        record = wheel_allocation(allocator, B.shape[1], B.shape[0])
        try:
            expected, met = allocator.allocate_checked(B, b)
        except SingularityError:  # the load-weighted closed form needs full row rank
            assert kind is LoadWeightedAllocator
            assert compiled_allocate(record, B, b) is None
            continue
        outcome = compiled_allocate(record, B, b)
        assert outcome is not None
        tau, compiled_met = outcome
        assert close(tau, expected) <= TOLERANCE, (kind.__name__, tau, expected)
        assert compiled_met == met


@seed(7)
@settings(max_examples=150, deadline=None)
@given(
    st.integers(0, 2**31 - 1),
    st.integers(0, 3),
    st.integers(2, 7),
    st.sampled_from([0.0, 0.3, 1.0]),
    st.booleans(),
)
def test_compiled_box_qp_equals_box_qp(state, rows, s, bounded, degenerate):
    # both phases' forms: a fit without equality rows, an effort with rows (feasible start)
    rng = np.random.default_rng(state)
    rows = min(rows, s - 1)
    A = rng.normal(size=(s + 2, s))
    H = A.T @ A + 1e-3 * np.eye(s)
    g = rng.normal(size=s) * 10
    upper = np.where(rng.random(s) < bounded, rng.uniform(0.0, 2.0, s), np.inf)
    E = rng.normal(size=(rows, s))
    if degenerate and rows > 1:
        E[1] = E[0]  # a repeated row: every KKT matrix singular (the least-squares path)
    x0 = np.clip(rng.normal(size=s), -upper, upper)
    d = E @ x0
    expected = box_qp(H, g, E, d, upper, x0)
    x, converged = compiled_box_qp(H, g, E, d, upper, x0)
    assert converged
    assert close(x, expected) <= TOLERANCE


def test_degenerate_problems():
    # a wheel without load (far-forward centre: the rear pair lifts off), every bound active
    # (μ tiny, demand huge) and a rank-deficient B_r: the same answers
    lifted = wheels(SQUARE, (3.0, 0.0, 0.5), 0.3, np.full(5, np.inf))
    assert np.min(lifted.loads()) == 0.0
    rng = np.random.default_rng(1)
    B = rng.normal(size=(2, 5))
    cases = [
        (lifted, B, np.array([1.0, -2.0])),
        (wheels(SQUARE, (0.0, 0.0, 0.5), 0.01, np.full(5, 1.0)), B, np.array([1e3, 1e3])),
        (wheels(SQUARE, (0.0, 0.0, 0.5), 0.6, np.full(5, 3.0)), np.vstack([B[0], B[0]]),
         np.array([1.0, 1.0])),
    ]  # fmt: skip
    for traction, matrix, demand in cases:
        allocator = TractionAllocator(traction)
        expected, met = allocator.allocate_checked(matrix, demand)
        record = wheel_allocation(allocator, 5, 2)
        outcome = compiled_allocate(record, matrix, demand)
        assert outcome is not None
        assert close(outcome[0], expected) <= TOLERANCE
        assert outcome[1] == met
    everything = cases[1]
    tau, met = TractionAllocator(everything[0]).allocate_checked(everything[1], everything[2])
    upper = everything[0].bounds(everything[0].loads(tau))
    # every wheel at its bound (of the previous pass's loads, within the load update)
    assert not met and np.allclose(np.abs(tau[:4]), upper[:4], rtol=1e-3)


def test_the_record_of_each_method():
    traction = wheels(SQUARE, (0.0, 0.0, 0.5), 0.6, np.full(5, np.inf))
    assert wheel_allocation(LoadWeightedAllocator(traction), 5, 2).parameters.method == (
        AllocationMethod.LOAD_WEIGHTED
    )
    record = wheel_allocation(TractionAllocator(traction), 5, 2)
    assert record.parameters.method == AllocationMethod.TRACTION
    np.testing.assert_allclose(record.parameters.static, traction.loads())
    with pytest.raises(ValidationError) as info:
        wheel_allocation(TractionAllocator(traction), 4, 2)
    assert info.value.field == "tracker.allocator"
