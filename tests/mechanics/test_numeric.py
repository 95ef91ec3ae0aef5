"""The compiled model: one compile entry point, typed kernels, the uncertainty on a public API."""

import numpy as np
import pytest
import sympy as sp

from pfaffian.errors import ValidationError
from pfaffian.mechanics import NumericModel, compile_reduced_system
from pfaffian.mechanics.numeric import KernelAttribute
from pfaffian.mechanics.uncertainty import Uncertainty, reduce_uncertainty
from pfaffian.models.differential_drive import differential_drive
from pfaffian.models.vehicle import vehicle_by_name


@pytest.fixture(scope="module")
def drive():
    """The differential drive's vehicle, reduction and uncertainty (default variant)."""
    vehicle = vehicle_by_name("differential-drive")
    reduced = vehicle.reduce(vehicle.default_parameters())
    return reduced, vehicle.uncertainty(reduced.system, vehicle.variants[0], {})


def test_kernels_are_declared_typed_attributes():
    assert isinstance(NumericModel.__dict__["M_r"], KernelAttribute)
    model = differential_drive(look_ahead=False).numeric(backend="python")
    assert model.M_r(np.zeros(model.n)).shape == (model.n_eta, model.n_eta)
    with pytest.raises(ValidationError, match="from a reduction with an output") as error:
        model.F
    assert error.value.field == "model.F"
    with pytest.raises(ValidationError, match="with an uncertainty"):
        model.delta_M_r
    assert not model.has_uncertainty and model.uncertainty_parameters == []


def test_one_entry_point_compiles_the_uncertain_terms(drive):
    reduced, uncertainty = drive
    model = compile_reduced_system(reduced, uncertainty, backend="python")
    assert model.has_uncertainty
    assert model.uncertainty_parameters == [str(p) for p in uncertainty.parameters]
    np.testing.assert_array_equal(model.uncertainty_defaults, list(uncertainty.parameters.values()))
    q, eta = np.zeros(model.n), np.full(model.n_eta, 0.3)
    theta = model.uncertainty_defaults
    terms = reduce_uncertainty(reduced, uncertainty)
    at = dict(zip(reduced.coordinates, q, strict=True)) | {uncertainty.time: 0.0}
    at |= dict(zip(uncertainty.parameters, theta, strict=True)) | reduced.system.parameters
    expected = np.array(terms.delta_M_r.xreplace(at).evalf(), dtype=float)
    np.testing.assert_allclose(model.delta_M_r(q, 0.0, theta), expected, rtol=1e-12, atol=1e-12)
    assert model.delta_bias(q, eta, 0.0, theta).shape == (model.n_eta,)
    # ReducedSystem.numeric is the same entry point
    assert reduced.numeric(uncertainty=uncertainty, backend="python").source == model.source


def test_an_uncertainty_of_another_system_is_refused(drive):
    reduced, _ = drive
    other = differential_drive(look_ahead=False).system
    with pytest.raises(ValidationError, match="different system") as error:
        reduce_uncertainty(reduced, Uncertainty(other, time=sp.Symbol("t", real=True)))
    assert error.value.field == "uncertainty"
