"""Differential-drive robot: classification, restriction and reduced dynamics (issue 2, test 1)."""

import numpy as np
import pytest
import sympy as sp

from pfaffian.errors import ValidationError
from pfaffian.mechanics import reduce_system
from pfaffian.models.differential_drive import (
    R,
    c,
    differential_drive_system,
    phi_L,
    phi_R,
    theta,
)


def test_closure_and_counts(drive):
    classification = drive.classification
    assert classification.closure.numeric_dimension == 4
    assert classification.closure.certified_dimension == 4
    assert classification.closure.constant_rank
    assert (classification.p, classification.m, classification.n) == (1, 2, 4)


def test_detects_the_heading_constraint(drive):
    (constraint,) = drive.holonomic_constraints
    assert constraint.source == "detected"
    expected = theta - R / (2 * c) * (phi_R - phi_L)
    assert sp.simplify(constraint.function - expected) == 0
    assert constraint.combination == (0, -1 / (2 * c), 1 / (2 * c))


def test_restriction(drive):
    x, y = drive.system.coordinates[:2]
    assert drive.coordinates == (x, y, phi_L, phi_R)
    assert sp.simplify(drive.inclusion[2] - R / (2 * c) * (phi_R - phi_L)) == 0
    assert drive.E.shape == (2, 3)
    assert (drive.A * drive.N).applyfunc(sp.simplify) == sp.zeros(2, 2)
    assert [str(s) for s in drive.quasi_velocities] == ["phi_L_dot", "phi_R_dot"]


def test_reduced_dynamics_match_hand_derivation(drive):
    """Textbook equations of a differential drive with the center of mass d ahead of the axle."""
    d, m, I_z, I_w = sp.symbols("d m I_z I_w", positive=True)
    I_o = I_z + m * d**2
    a = R**2 * m / 4 + R**2 * I_o / (4 * c**2) + I_w
    b = R**2 * m / 4 - R**2 * I_o / (4 * c**2)
    assert (drive.M_r - sp.Matrix([[a, b], [b, a]])).applyfunc(sp.simplify) == sp.zeros(2, 2)
    wl, wr = drive.quasi_velocities
    v = R * (wl + wr) / 2
    omega = R * (wr - wl) / (2 * c)
    # forward: m v̇ − m d ω² = (τ_L + τ_R)/R; yaw: I_o ω̇ + m d v ω = c(τ_R − τ_L)/R
    forward, yaw = -m * d * omega**2, m * d * v * omega
    expected = sp.Matrix([R / 2 * forward - R / (2 * c) * yaw, R / 2 * forward + R / (2 * c) * yaw])
    assert (drive.bias - expected).applyfunc(sp.simplify) == sp.zeros(2, 1)
    assert drive.B_r == sp.eye(2)


def test_verify_returns_classification(drive):
    assert drive.verify() is drive.classification
    assert "holonomic constraints p = 1" in drive.classification.summary()


def test_given_holonomic_function_is_verified():
    system = differential_drive_system()
    good = reduce_system(system, holonomic=[theta - R / (2 * c) * (phi_R - phi_L)], detect=False)
    assert good.classification.holonomic[0].source == "given"
    bad = reduce_system(system, holonomic=[theta - phi_R], detect=False)
    with pytest.raises(ValidationError, match="does not annihilate") as info:
        bad.holonomic_constraints
    assert info.value.field == "holonomic[0]"


def test_missing_holonomic_constraint_is_reported():
    reduced = reduce_system(differential_drive_system(), detect=False)
    with pytest.raises(ValidationError, match="p = 1") as info:
        reduced.holonomic_constraints
    assert info.value.field == "holonomic"


def test_holonomic_constant_must_be_zero():
    system = differential_drive_system()
    shifted = reduce_system(system, holonomic=[theta - R / (2 * c) * (phi_R - phi_L) - 1])
    with pytest.raises(ValidationError, match="Assumption 12"):
        shifted.holonomic_constraints


def test_given_inclusion_is_verified():
    system = differential_drive_system()
    x, y = system.coordinates[:2]
    q = (x, y, phi_L, phi_R)
    iota = [x, y, R / (2 * c) * (phi_R - phi_L), phi_L, phi_R]
    assert reduce_system(system, inclusion=(q, iota)).coordinates == q
    wrong = [x, y, R / c * (phi_R - phi_L), phi_L, phi_R]
    with pytest.raises(ValidationError, match="does not satisfy") as info:
        reduce_system(system, inclusion=(q, wrong)).coordinates
    assert info.value.field == "inclusion"
    with pytest.raises(ValidationError, match="restricted coordinates") as info:
        reduce_system(system, inclusion=((x, y, phi_L), iota)).coordinates


@pytest.mark.parametrize(
    ("options", "field", "fragment"),
    [
        (dict(quasi_velocities=[sp.Symbol("nope")]), "quasi_velocities", "not velocities"),
        (dict(quasi_velocities=[sp.Symbol("phi_L_dot", real=True)]), "quasi_velocities", "entries"),
        (
            dict(quasi_velocities=[sp.Symbol("x_dot", real=True), sp.Symbol("y_dot", real=True)]),
            "quasi_velocities",
            "cannot be solved",
        ),
        (dict(null_basis=sp.ones(4, 2)), "null_basis", "kernel"),
        (dict(null_basis=sp.ones(3, 2)), "null_basis", "shape"),
        (dict(eliminate=[theta, phi_L]), "eliminate", "one distinct coordinate"),
    ],
)
def test_reduction_option_errors(options, field, fragment):
    reduced = reduce_system(differential_drive_system(), **options)
    with pytest.raises(ValidationError, match=fragment) as info:
        reduced.N
    assert info.value.field == field


def test_conflicting_options():
    system = differential_drive_system()
    with pytest.raises(ValidationError, match="not both"):
        reduce_system(system, inclusion=((), []), eliminate=[theta])


def test_output_required_for_F():
    with pytest.raises(ValidationError, match="no output") as info:
        reduce_system(differential_drive_system()).F
    assert info.value.field == "output"


def test_numeric_model_matches_symbolic(drive, drive_model):
    rng = np.random.default_rng(4)
    params = drive.system.parameters
    for _ in range(5):
        q = rng.uniform(-1, 1, 4)
        eta = rng.uniform(-3, 3, 2)
        subs = {**params, **dict(zip(drive.coordinates, q, strict=True))}
        subs.update(zip(drive.quasi_velocities, eta, strict=True))
        np.testing.assert_allclose(
            drive_model.M_r(q), np.array(drive.M_r.xreplace(subs), float), atol=1e-14
        )
        np.testing.assert_allclose(drive_model.N(q), np.array(drive.N.xreplace(subs), float))
        np.testing.assert_allclose(drive_model.constraint_residual(q, eta), 0, atol=1e-12)
        np.testing.assert_allclose(
            drive_model.kinetic_energy(q, eta), float(drive.kinetic_energy.xreplace(subs))
        )


@pytest.mark.parametrize(
    ("options", "fragment"),
    [
        (dict(output=[sp.Symbol("x", real=True)]), "components"),
        (dict(output=[sp.Symbol("zz") + phi_L, phi_R]), "without a value"),
    ],
)
def test_output_errors(options, fragment):
    reduced = reduce_system(differential_drive_system(), eliminate=[theta], **options)
    with pytest.raises(ValidationError, match=fragment) as info:
        reduced.F
    assert info.value.field == "output"


def test_reduce_system_rejects_unknown_options_and_string_outputs():
    with pytest.raises(ValidationError, match="not an option") as info:
        reduce_system(differential_drive_system(), foo=1)
    assert info.value.field == "foo"
    with pytest.raises(ValidationError, match="string"):
        reduce_system(differential_drive_system(), output="x")
