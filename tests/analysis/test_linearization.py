"""Complex-step linearization about equilibria and steady motions, and its error paths."""

import numpy as np
import pytest

from pfaffian.analysis.linearization import complex_step_jacobian, linearize
from pfaffian.errors import ValidationError
from pfaffian.mechanics import ImplicitReduction
from pfaffian.models.chaplygin_sleigh import chaplygin_sleigh


@pytest.fixture(scope="module")
def sleigh():
    system = chaplygin_sleigh(look_ahead=False).system
    xd, _, thd = system.velocities
    return ImplicitReduction(system, holonomic=[], dependent=[], quasi_velocities=[xd, thd])


def test_complex_step_is_exact_to_rounding():
    def f(z):
        return np.array([np.sin(z[0]) * np.exp(z[1]), z[0] ** 3])

    J = complex_step_jacobian(f, np.array([0.3, -0.2]))
    expected = [[np.cos(0.3) * np.exp(-0.2), np.sin(0.3) * np.exp(-0.2)], [3 * 0.09, 0.0]]
    np.testing.assert_allclose(J, expected, rtol=1e-15, atol=1e-16)


def test_steady_motion_of_the_sleigh(sleigh):
    lin = linearize(sleigh, [0, 0, 0, 1.0, 0], keep=["theta", "x_dot", "theta_dot"])
    rate = 2.0 * 0.4 / (0.3 + 2.0 * 0.4**2)  # m a v / (I_c + m a²)
    np.testing.assert_allclose(lin.A, [[0, 0, 1], [0, 0, 0], [0, 0, -rate]], atol=1e-14)
    # thrust accelerates x_dot by 1/m, the yaw moment θ̇ by 1/(I_c + m a²)
    np.testing.assert_allclose(lin.B, [[0, 0], [1 / 2.0, 0], [0, 1 / 0.62]], atol=1e-14)
    assert lin.inputs == ("F_thrust", "M_yaw")


@pytest.mark.parametrize(
    ("reference", "inputs", "keep", "field"),
    [
        ([0, 0, 0, 1.0], None, None, "reference"),
        ([0, 0, 0, np.nan, 0], None, None, "reference"),
        ([0, 0, 0, 1.0, 0], [1.0], None, "inputs"),
        ([0, 0, 0, 1.0, 0], None, ["theta", "z"], "keep"),
        ([0, 0, 0, 1.0, 0], None, ["theta", "theta"], "keep"),
        ([0, 0, 0, 1.0, 0], None, ["theta"], "keep"),  # θ̇ = ω: ω may not be dropped
        ([0, 0, 0, 1.0, 0], None, None, "reference"),  # x drifts: not an equilibrium
        ([0, 0, 0, 0.0, 0], [1.0, 0.0], None, "reference"),  # pushed: not stationary
    ],
)
def test_errors_name_the_field(sleigh, reference, inputs, keep, field):
    with pytest.raises(ValidationError) as error:
        linearize(sleigh, reference, inputs, keep=keep)
    assert error.value.field == field
