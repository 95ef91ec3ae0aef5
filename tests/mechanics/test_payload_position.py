"""An uncertainty's payload position: validated, compiled to a kernel, part of the key."""

import numpy as np
import pytest
import sympy as sp

from pfaffian.errors import ValidationError
from pfaffian.mechanics.uncertainty import Uncertainty

t, a, w = sp.symbols("t a w", real=True)


def sleigh():
    from pfaffian.models.chaplygin_sleigh import chaplygin_sleigh_system

    return chaplygin_sleigh_system()


def test_payload_position_may_use_only_time_and_runtime_parameters():
    system = sleigh()
    good = Uncertainty(
        system, time=t, parameters={a: 0.5, w: 1.0}, payload_position=[a * sp.cos(w * t), 0]
    )
    assert good.payload_position.shape == (2, 1)
    with pytest.raises(ValidationError) as info:
        Uncertainty(
            system, time=t, parameters={a: 0.5}, payload_position=[system.coordinates[0], 0]
        )
    assert info.value.field == "uncertainty.payload_position"
    with pytest.raises(ValidationError) as info:
        Uncertainty(system, time=t, payload_position=[0, 0, 0])
    assert info.value.field == "uncertainty.payload_position"


def test_payload_position_changes_the_fingerprint():
    system = sleigh()
    plain = Uncertainty(system, time=t, parameters={a: 0.5})
    moving = Uncertainty(system, time=t, parameters={a: 0.5}, payload_position=[a, 0])
    assert plain.fingerprint != moving.fingerprint


def test_the_planar_payload_kernel_evaluates_its_time_law():
    from pfaffian.models.chaplygin_sleigh import POSE, chaplygin_sleigh
    from pfaffian.models.planar_uncertainty import (
        PAYLOAD_RANGES,
        payload_defaults,
        payload_uncertainty,
    )
    from pfaffian.sim.compiled import compile_plant_model

    values = payload_defaults(1.0, (0.2, 0.1), (0.1, 0.05), 0.0, 0.5, x_l_mean=0.3)
    reduced = chaplygin_sleigh()
    model = compile_plant_model(reduced, payload_uncertainty(reduced.system, POSE, values))
    theta = np.array([values[name] for name in model.metadata["uncertainty_parameters"]])
    assert set(model.metadata["uncertainty_parameters"]) == set(PAYLOAD_RANGES)
    for time in (0.0, 1.3, 7.0):
        expected = [0.3 - 0.2 * np.cos(time / 3), 0.1 * np.sin(time / 3)]
        np.testing.assert_allclose(model.payload_position(time, theta), expected, atol=1e-12)
