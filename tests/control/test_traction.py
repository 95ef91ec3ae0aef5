"""Traction-aware allocation (pfaffian.control.traction): the weighted and constrained forms."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import lsq_linear

from pfaffian.control.allocation import PseudoInverseAllocator
from pfaffian.control.loads import plane_loads
from pfaffian.control.traction import (
    LoadWeightedAllocator,
    TractionAllocator,
    WheelTraction,
    box_qp,
)
from pfaffian.errors import ValidationError

SQUARE = np.array([[1.0, 0.8], [1.0, -0.8], [-1.0, 0.8], [-1.0, -0.8]])


def wheels(height: float = 0.0, mu: float = 0.6, limit: float = np.inf) -> WheelTraction:
    """Four wheels of radius 0.5 m, one motor each, and a steering input driving no wheel."""
    drive = np.zeros((4, 5))
    drive[np.arange(4), np.arange(4)] = 1 / 0.5
    return WheelTraction(drive, SQUARE, 400.0, (0.0, 0.0, height), 1.6, mu, np.full(5, limit))


def kkt_residuals(W, B, b, upper, tau):
    """Stationarity (projected), equality and box residuals of min ½τᵀWτ, Bτ=b, |τ| ≤ u."""
    lam = np.linalg.lstsq(B.T[~_active(tau, upper)], (W @ tau)[~_active(tau, upper)], rcond=None)[0]
    gradient = W @ tau - B.T @ lam
    active = _active(tau, upper)
    free_residual = np.abs(gradient[~active]).max(initial=0.0)
    # an active upper bound needs gradient ≤ 0, a lower one ≥ 0
    sign_violation = np.max(np.sign(tau[active]) * gradient[active], initial=0.0)
    return free_residual, sign_violation, np.abs(B @ tau - b).max(), np.max(np.abs(tau) - upper)


def _active(tau, upper):
    return np.isfinite(upper) & (np.abs(tau) >= upper * (1 - 1e-9))


def test_equal_loads_without_active_bounds_equal_the_pseudo_inverse():
    rng = np.random.default_rng(3)
    B = rng.normal(size=(2, 5))
    b = rng.normal(size=2)
    traction = wheels()  # centre at ground level: no load transfer, equal loads
    assert np.allclose(traction.loads(np.ones(5)), 160.0)
    expected = PseudoInverseAllocator().allocate(B, b)
    tau_weighted, met_weighted = LoadWeightedAllocator(traction).allocate_checked(B, b)
    tau, met = TractionAllocator(traction).allocate_checked(B, b)
    assert met and met_weighted
    assert np.abs(expected).max() < traction.bounds(traction.loads()).min()  # no bound active
    np.testing.assert_allclose(tau_weighted, expected, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(tau, expected, rtol=1e-10, atol=1e-10)


def test_load_transfer_weights_the_unloaded_axle():
    traction = wheels(height=0.5)
    B = np.array([[1.0, 1.0, 1.0, 1.0, 0.0], [0.0, 0.0, 0.0, 0.0, 1.0]])
    b = np.array([40.0, 1.0])
    loads = traction.loads(np.array([10.0, 10.0, 10.0, 10.0, 0.0]))
    assert loads.sum() == pytest.approx(400.0 * 1.6)
    assert loads[2] > loads[0]  # accelerating forward loads the rear wheels
    np.testing.assert_allclose(loads, plane_loads(SQUARE, 640.0, (-80 / 400 * 0.5 / 1.6, 0.0)))
    tau = LoadWeightedAllocator(traction).allocate(B, b)
    np.testing.assert_allclose(B @ tau, b, atol=1e-12)
    assert tau[2] > tau[0]  # the heavier rear wheels take more torque


def test_bounded_solution_meets_demand_and_every_bound():
    traction = wheels(height=0.5, mu=0.3, limit=25.0)
    B = np.array([[1.0, 1.0, 1.0, 1.0, 0.0], [0.3, -0.3, 0.3, -0.3, 1.0]])
    b = np.array([88.0, 2.0])  # the loaded rear wheels would take more than their motors' 25
    tau, met = TractionAllocator(traction).allocate_checked(B, b)
    loads = traction.loads(tau)
    assert met
    np.testing.assert_allclose(B @ tau, b, rtol=0, atol=1e-10)
    upper = TractionAllocator(traction).traction.bounds(traction.loads(_first_pass(traction, B, b)))
    assert np.all(np.abs(tau) <= upper * (1 + 1e-12))
    assert np.abs(tau[2:4]) == pytest.approx(upper[2:4])  # the rear motors' limit is active
    assert np.all(np.abs(tau[:2]) < upper[:2])
    assert loads.sum() == pytest.approx(640.0)


def _first_pass(traction, B, b):
    allocator = TractionAllocator(traction)
    loads = traction.loads(None)
    tau, _ = allocator.solve(B, b, traction.weights(loads), traction.bounds(loads))
    return tau


def test_infeasible_demand_gives_the_best_boxed_fit_and_says_so():
    traction = wheels(mu=0.3, limit=20.0)
    B = np.array([[1.0, 1.0, 1.0, 1.0, 0.0], [0.0, 0.0, 0.0, 0.0, 1.0]])
    b = np.array([500.0, 1.0])  # far beyond 4 × μN R
    tau, met = TractionAllocator(traction).allocate_checked(B, b)
    assert not met
    upper = traction.bounds(traction.loads())
    reference = lsq_linear(B, b, bounds=(-upper, upper), method="bvls")
    assert np.linalg.norm(B @ tau - b) == pytest.approx(np.linalg.norm(B @ reference.x - b), 1e-9)
    np.testing.assert_allclose(np.abs(tau[:4]), upper[:4], rtol=1e-12)
    assert tau[4] == pytest.approx(1.0)


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    rows=st.integers(1, 3),
    columns=st.integers(3, 7),
    slack=st.floats(0.05, 0.95),
)
def test_box_qp_satisfies_kkt_on_random_feasible_problems(seed, rows, columns, slack):
    rng = np.random.default_rng(seed)
    columns = max(columns, rows + 1)
    B = rng.normal(size=(rows, columns))
    W = np.diag(rng.uniform(0.2, 5.0, columns))
    upper = rng.uniform(0.5, 2.0, columns)
    upper[rng.uniform(size=columns) < 0.2] = np.inf
    inside = rng.uniform(-1, 1, columns) * np.where(np.isfinite(upper), upper, 3.0) * slack
    b = B @ inside  # feasible by construction
    allocator = TractionAllocator(wheels())
    tau, met = allocator.solve(B, b, np.diag(W), upper)
    assert met
    stationarity, signs, equality, box = kkt_residuals(W, B, b, upper, tau)
    scale = 1 + np.abs(W @ tau).max()
    assert stationarity <= 1e-8 * scale
    assert signs <= 1e-8 * scale
    assert equality <= 1e-9 * (1 + np.abs(b).max())
    assert box <= 1e-12
    # no boxed point with B x = b has a lower weighted norm: the KKT point is the minimum
    objective = tau @ W @ tau
    for _ in range(20):
        direction = rng.normal(size=columns)
        direction -= np.linalg.pinv(B) @ (B @ direction)  # stay on B x = b
        for step in (1e-3, 1e-2, 1e-1):
            trial = tau + step * direction
            if np.all(np.abs(trial) <= upper):
                assert trial @ W @ trial >= objective - 1e-9 * (1 + objective)


def test_box_qp_fit_phase_matches_scipy_bvls():
    rng = np.random.default_rng(11)
    for _ in range(30):
        B = rng.normal(size=(2, 5))
        b = rng.normal(size=2) * 10
        upper = rng.uniform(0.1, 1.0, 5)
        fit = box_qp(B.T @ B + 1e-12 * np.eye(5), B.T @ b, np.zeros((0, 5)), np.zeros(0),
                     upper, np.zeros(5))  # fmt: skip
        reference = lsq_linear(B, b, bounds=(-upper, upper), method="bvls")
        assert np.linalg.norm(B @ fit - b) <= np.linalg.norm(B @ reference.x - b) + 1e-9


def test_wheel_traction_rejects_bad_numbers():
    with pytest.raises(ValidationError, match=r"allocation\.friction_coefficient"):
        WheelTraction(np.eye(4), SQUARE, 400.0, (0, 0, 0), 1.6, 0.0, np.full(4, np.inf))
    with pytest.raises(ValidationError, match=r"actuators\.input_limit"):
        WheelTraction(np.eye(4), SQUARE, 400.0, (0, 0, 0), 1.6, 0.5, np.full(3, np.inf))


SIX = np.array([[1.2, 0.9], [1.2, -0.9], [0.0, 0.9], [0.0, -0.9], [-1.2, 0.9], [-1.2, -0.9]])


def test_a_steady_turn_moves_load_outward_and_takes_its_share_of_the_friction_circle():
    # m = 500 kg at (0.1, 0, 0.6) m, lunar g, μ = 0.6, a left turn at a_n = 0.5 m/s²; the
    # rear pair has no lateral friction (as the rover's): eqs T5–T6, A3–A4 in closed form
    m, g, h, a_n, mu = 500.0, 1.636, 0.6, 0.5, 0.6
    drive = np.zeros((6, 7))
    drive[np.arange(6), np.arange(6)] = 1 / 0.3
    lateral = np.array([1, 1, 1, 1, 0, 0], dtype=bool)
    traction = WheelTraction(drive, SIX, m, (0.1, 0.0, h), g, mu, np.full(7, np.inf), lateral)
    loads = traction.loads(None, a_n)
    assert loads.sum() == pytest.approx(m * g, rel=1e-12)  # vertical balance
    # roll moment: Σ N y = m g y_c − m a_n h; pitch: Σ N x = m g x_c (no a_x)
    assert loads @ SIX[:, 1] == pytest.approx(-m * a_n * h, rel=1e-12)
    assert loads @ SIX[:, 0] == pytest.approx(m * g * 0.1, rel=1e-12)
    # the plane through 3 rows × 2 sides: each right (outer) wheel gains m a_n h / (6 · 0.9)
    static = traction.loads()
    np.testing.assert_allclose(loads - static, np.tile([-1, 1], 3) * m * a_n * h / (6 * 0.9))
    # the lateral force m a_n on the four front wheels in proportion to their loads (A4)
    budgets = traction.budgets(loads, a_n)
    side = np.where(lateral, loads * m * a_n / loads[lateral].sum(), 0.0)
    assert side.sum() == pytest.approx(m * a_n, rel=1e-12)
    np.testing.assert_allclose(budgets**2 + side**2, (mu * loads) ** 2, rtol=1e-12)
    np.testing.assert_allclose(budgets[~lateral], mu * loads[~lateral], rtol=1e-15)
    # the box of eq. (A2) shrinks accordingly; on a straight (a_n = 0) it is μ N R
    np.testing.assert_allclose(traction.bounds(loads, a_n)[:6], budgets * 0.3, rtol=1e-12)
    np.testing.assert_allclose(traction.bounds(static)[:6], mu * static * 0.3, rtol=1e-12)
    # beyond the grip (m a_n > μ Σ_lat N) the lateral wheels have no longitudinal budget
    hard = traction.budgets(traction.loads(None, 1.2), 1.2)
    assert np.all(hard[lateral] == 0.0) and np.all(hard[~lateral] > 0.0)


def test_the_tracker_passes_the_reference_lateral_acceleration():
    from pfaffian.control.loads import lateral_acceleration

    # a circle of radius 8 m at 2 m/s, counterclockwise: a_n = v²/ρ = 0.5 m/s² (left)
    angle = 0.7
    v = 2.0 * np.array([-np.sin(angle), np.cos(angle)])
    a = -0.5 * np.array([np.cos(angle), np.sin(angle)])
    assert lateral_acceleration(*v, *a) == pytest.approx(0.5, rel=1e-12)
    assert lateral_acceleration(*-v, *a) == pytest.approx(-0.5, rel=1e-12)  # clockwise
    assert lateral_acceleration(0.0, 0.0, 1.0, 1.0) == 0.0  # at rest: no direction
