"""Input–output linearization (eqs 11, 18–26): relative degree, det F, ÿ = w + Fμ, feedback."""

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from pfaffian.analysis import (
    decoupling_determinant,
    linearizing_feedback,
    output_acceleration_check,
    reduced_force_target,
    relative_degree,
)
from pfaffian.analysis.evaluation import CompiledColumns, numeric_parameters
from pfaffian.errors import SingularityError, ValidationError
from pfaffian.models.differential_drive import differential_drive
from pfaffian.models.rover import R_w, l


def test_rover_relative_degree_and_det_F(rover_analysis):
    assert rover_analysis.relative_degree == [2, 2]
    assert sp.simplify(rover_analysis.det_F - l * R_w) == 0
    assert str(rover_analysis.det_F) == "R_w*l"


def test_rover_output_acceleration_identity(rover_analysis):
    """ÿ by the chain rule along q̇ = Nη, η̇ = μ equals w + Fμ (eq. 24) and w equals eq. (21)."""
    check = rover_analysis.output_acceleration
    assert check.samples == 8
    assert check.scale > 0.1
    assert check.residual < 1e-12
    assert check.residual_eq21 < 1e-12
    assert check.decoupling_residual < 1e-12


def test_differential_drive_io(drive_analysis, drive):
    assert drive_analysis.relative_degree == [2, 2]
    R, c, l_ = sp.symbols("R c l", positive=True)
    assert sp.simplify(drive_analysis.det_F - R**2 * l_ / (2 * c)) == 0
    assert output_acceleration_check(drive, samples=5, seed=3).relative < 1e-12


@pytest.fixture(scope="module")
def rover_io(rover):
    """Compiled F(q), w(q, η) of the core and the independent chain-rule ÿ(q, η, μ)."""
    q = sp.Matrix(rover.coordinates)
    eta = sp.Matrix(rover.quasi_velocities)
    mu = sp.Matrix(sp.symbols("mu_1 mu_2", real=True))
    ydot = rover.output.jacobian(q) * rover.N * eta
    yddot = ydot.jacobian(q) * rover.N * eta + ydot.jacobian(eta) * mu
    values = numeric_parameters(rover)
    x = (*rover.state, *mu)
    return (
        CompiledColumns(list(rover.F.xreplace(values)), x),
        CompiledColumns(list(rover.w.xreplace(values)), x),
        CompiledColumns(list(yddot.xreplace(values)), x),
    )


angle = st.floats(-3.0, 3.0)
rate = st.floats(-3.0, 3.0)
accel = st.floats(-5.0, 5.0)


@settings(max_examples=60, deadline=None)
@given(
    q=st.lists(angle, min_size=7, max_size=7),
    eta=st.lists(rate, min_size=2, max_size=2),
    u=st.lists(accel, min_size=2, max_size=2),
)
def test_linearizing_feedback_gives_double_integrator(rover_io, q, eta, u):
    """Property: μ = F⁻¹(u − w) (eq. 25) gives ÿ = u (eq. 26) at any rover state."""
    F_fn, w_fn, yddot_fn = rover_io
    q[6] = float(np.clip(q[6], -1.4, 1.4))  # steering angle away from ±π/2 (Ackermann tan)
    point = np.array([[*q, *eta, 0.0, 0.0]])
    F = F_fn(point).real.reshape(2, 2)
    w = w_fn(point).real[0]
    mu = linearizing_feedback(F, w, u, state=[*q, *eta])
    point[0, 9:] = mu
    np.testing.assert_allclose(yddot_fn(point).real[0], u, atol=1e-9 * (1 + np.abs(w).max()))


def test_singular_F_names_the_state():
    with pytest.raises(SingularityError, match="decoupling matrix F") as info:
        linearizing_feedback([[1.0, 2.0], [2.0, 4.0]], [0, 0], [1, 1], state=[0.5, -1.25])
    assert "x = [0.5, -1.25]" in str(info.value)
    with pytest.raises(SingularityError, match=r"delta_p = 0\.3"):
        linearizing_feedback(np.zeros((2, 2)), [0, 0], [0, 0], state={"delta_p": 0.3})
    with pytest.raises(SingularityError, match="at the given state"):
        linearizing_feedback(np.zeros((2, 2)), [0, 0], [0, 0])


def test_nearly_singular_F_of_a_model_is_rejected():
    """A differential drive whose look-ahead point sits on the axle (l → 0) has det F → 0."""
    drive = differential_drive({"l": 1e-13})
    values = numeric_parameters(drive)
    F = np.array(drive.F.xreplace(values).xreplace(dict.fromkeys(drive.coordinates, 0.1)), float)
    with pytest.raises(SingularityError, match="condition number"):
        linearizing_feedback(F, [0.0, 0.0], [1.0, 0.0], state=[0.1] * 6)


@pytest.mark.parametrize(
    ("F", "w", "u", "field"),
    [
        ([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], [0, 0], [0, 0], "F"),
        ("abc", [0, 0], [0, 0], "F"),
        (np.eye(2), [0, 0, 0], [0, 0], "w"),
        (np.eye(2), [0, 0], [np.nan, 0], "u"),
    ],
)
def test_linearizing_feedback_validation(F, w, u, field):
    with pytest.raises(ValidationError) as info:
        linearizing_feedback(F, w, u)
    assert info.value.field == field


def test_reduced_force_target_realizes_mu(drive):
    """B_r τ = b (eq. 11) with the drive's B_r = I gives η̇ = M_r⁻¹(B_r τ − C_r η − g_r) = μ."""
    values = numeric_parameters(drive)
    point = dict(zip(drive.state, [0.3, -0.2, 0.7, -0.4, 1.5, -2.0], strict=True))
    M_r, C_r, g_r, B_r, bias = (
        np.array(getattr(drive, k).xreplace(values).xreplace(point), float)
        for k in ("M_r", "C_r", "g_r", "B_r", "bias")
    )
    eta = np.array([1.5, -2.0])
    mu = np.array([0.25, -0.75])
    b = reduced_force_target(M_r, C_r, g_r.ravel(), eta, mu)
    tau = np.linalg.solve(B_r, b)
    np.testing.assert_allclose(np.linalg.solve(M_r, B_r @ tau - bias.ravel()), mu, atol=1e-12)


@pytest.mark.parametrize(
    ("args", "field"),
    [
        ((np.ones((2, 3)), np.eye(2), [0, 0], [0, 0], [0, 0]), "M_r"),
        ((np.eye(2), np.eye(3), [0, 0], [0, 0], [0, 0]), "C_r"),
        ((np.eye(2), np.eye(2), [0], [0, 0], [0, 0]), "g_r"),
        ((np.eye(2), np.eye(2), [0, 0], [np.inf, 0], [0, 0]), "eta"),
        ((np.eye(2), np.eye(2), [0, 0], [0, 0], [0, 0, 1]), "mu"),
    ],
)
def test_reduced_force_target_validation(args, field):
    with pytest.raises(ValidationError) as info:
        reduced_force_target(*args)
    assert info.value.field == field


@pytest.mark.parametrize(
    "analysis",
    [relative_degree, decoupling_determinant, output_acceleration_check],
)
def test_missing_output_is_a_validation_error(drive_without_output, analysis):
    with pytest.raises(ValidationError, match="no output") as info:
        analysis(drive_without_output)
    assert info.value.field == "output"
