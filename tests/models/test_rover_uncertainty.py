"""The rover's uncertainty variants against eqs (98)–(101) (issue 3, errata E2–E5)."""

import numpy as np
import pytest
import sympy as sp

from pfaffian.errors import ValidationError
from pfaffian.models import rover as rv
from pfaffian.models import rover_uncertainty as ru
from pfaffian.sim.plant import UncertainPlant


@pytest.fixture(scope="module")
def variants(rover):
    return (
        ru.rover_uncertainty(rover.system, "paper"),
        ru.rover_uncertainty(rover.system, "derived"),
    )


def difference(variants, i, j):
    paper, derived = variants
    return sp.simplify(
        derived.delta_mass_matrix[i - 1, j - 1] - paper.delta_mass_matrix[i - 1, j - 1]
    )


def test_payload_and_spin_entries_agree(variants):
    for i, j in [(1, 1), (2, 2), (6, 6)]:
        assert difference(variants, i, j) == 0


def test_unbalanced_wheel_entries_differ_as_recorded(variants):
    """Errata E2: derived minus printed, entry by entry."""
    law = ru.time_laws()
    m_u, R_u, th, psi, c = law["m_u"], law["R_u"], rv.theta, rv.psi_1, rv.c
    expected = {
        (1, 6): -m_u * R_u * sp.sin(psi) * (sp.cos(th) - 1),
        (2, 6): -m_u * R_u * sp.sin(psi) * sp.sin(th),
        (3, 6): c * m_u * R_u * sp.sin(psi) * (1 - sp.cos(th)),
        (1, 3): -m_u * R_u * sp.cos(psi) * sp.sin(th),
        (2, 3): m_u * R_u * sp.cos(psi) * sp.cos(th),
        (3, 3): m_u * R_u**2 * sp.cos(psi) ** 2,
    }
    for (i, j), value in expected.items():
        assert sp.simplify(difference(variants, i, j) - value) == 0, (i, j)


def test_printed_rates_and_variants_by_name(rover, variants):
    paper, derived = variants
    assert not paper.is_lagrangian and derived.is_lagrangian
    assert ru.PAPER_UNCERTAINTY["x_l_rate_printed"] == 0.16
    exact = ru.PAPER_UNCERTAINTY["x_l_amplitude"] * ru.PAPER_UNCERTAINTY["x_l_frequency"]
    assert exact == pytest.approx(1 / 6)
    with pytest.raises(ValidationError, match="paper or derived") as info:
        ru.rover_uncertainty(rover.system, "measured")
    assert info.value.field == "uncertainty.variant"
    with pytest.raises(ValidationError, match="explicitly given"):
        paper.energy_function


@pytest.mark.parametrize(
    ("values", "field"),
    [
        ({"m_l": -1.0}, "uncertainty.m_l"),
        ({"m_u_amplitude": 0.2}, "uncertainty.m_u_amplitude"),
        ({"I_zl_amplitude": 100.0}, "uncertainty.I_zl_amplitude"),
        ({"gravity": 9.81}, "uncertainty.gravity"),
    ],
)
def test_uncertainty_parameter_validation(rover, values, field):
    with pytest.raises(ValidationError) as info:
        ru.rover_uncertainty(rover.system, "derived", values)
    assert info.value.field == field


def test_uncertain_plant_differs_from_nominal(paper_plant):
    plant = UncertainPlant(paper_plant)
    q = np.array([0.0, 0.0, 0.0, 0.3, -0.3, 0.0, 0.1])
    eta = np.array([20.0, 0.0])
    mass, bias = plant.mass_and_bias(5.0, q, eta)
    assert mass[0, 0] > paper_plant.M_r(q)[0, 0]
    assert not np.allclose(bias, paper_plant.bias(q, eta))
    with pytest.raises(ValidationError, match="shape") as info:
        UncertainPlant(paper_plant, theta=np.zeros(3))
    assert info.value.field == "plant.theta"


def test_plant_needs_an_uncertain_model(rover_model):
    with pytest.raises(ValidationError, match="without an uncertainty"):
        UncertainPlant(rover_model)
