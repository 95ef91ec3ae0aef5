"""Open-loop export to python-control: linearizations as StateSpace, plants as nlsys."""

import control
import numpy as np
import pytest
import sympy as sp

from pfaffian.analysis.linearization import linearize
from pfaffian.benchmarks.chaplygin import closed_form
from pfaffian.benchmarks.rolling_disk import closed_form_eigenvalues, rolling_disk_system
from pfaffian.benchmarks.whipple import match_eigenvalues
from pfaffian.errors import ValidationError
from pfaffian.interop.open_loop_control import linearization_to_ss, open_loop_system
from pfaffian.mechanics import ImplicitReduction
from pfaffian.models.chaplygin_sleigh import chaplygin_sleigh
from pfaffian.sim.plant import NominalPlant


@pytest.fixture(scope="module")
def disk():
    system = rolling_disk_system()
    v = {str(s): s for s in system.velocities}
    return ImplicitReduction(
        system,
        holonomic=[],
        dependent=[],
        quasi_velocities=[v["theta_dot"], v["psi_dot"], v["phi_dot"]],
    )


def test_linearization_as_state_space():
    # the sleigh running straight at 1 m/s: ω decays at the rate m a / (I_c + m a²)
    system = chaplygin_sleigh(look_ahead=False).system
    xd, _, thd = system.velocities
    sleigh = ImplicitReduction(system, holonomic=[], dependent=[], quasi_velocities=[xd, thd])
    lin = linearize(sleigh, [0, 0, 0, 1.0, 0], keep=("theta", "x_dot", "theta_dot"))
    sys = linearization_to_ss(lin, outputs=["theta"], name="sleigh")
    assert sys.state_labels == ["theta", "x_dot", "theta_dot"]
    assert sys.output_labels == ["theta"] and sys.input_labels == ["F_thrust", "M_yaw"]
    rate = 2.0 * 0.4 / (0.3 + 2.0 * 0.4**2)
    assert match_eigenvalues(sys.poles(), np.array([0.0, 0.0, -rate])) < 1e-12
    np.testing.assert_allclose(sys.B, lin.B, atol=0)
    with pytest.raises(ValidationError, match="outputs"):
        linearization_to_ss(lin, outputs=["x"])
    with pytest.raises(ValidationError, match="linearization"):
        linearization_to_ss("A")


def test_passive_linearization_is_refused_by_name(disk):
    x0 = np.zeros(len(disk.state))
    x0[-1] = 12.0
    lin = linearize(disk, x0, keep=("theta", "theta_dot", "psi_dot"))
    assert match_eigenvalues(lin.eigenvalues(), closed_form_eigenvalues(12.0)) < 1e-12
    with pytest.raises(ValidationError, match="no inputs"):
        linearization_to_ss(lin)


def test_passive_plant_as_nlsys_matches_the_closed_form():
    plant = NominalPlant(chaplygin_sleigh(look_ahead=False).numeric(backend="python"))
    sys = open_loop_system(plant, name="sleigh")
    assert sys.ninputs == 2 and sys.nstates == 5
    T = np.linspace(0, 2, 21)
    response = control.input_output_response(
        sys, T, 0, [0, 0, 0, 0.2, 1.5], solve_ivp_kwargs={"rtol": 1e-11, "atol": 1e-12}
    )
    v, omega = closed_form(T, 0.2, 1.5)
    np.testing.assert_allclose(response.outputs[3], v, atol=1e-8)
    np.testing.assert_allclose(response.outputs[4], omega, atol=1e-8)


def test_implicit_plant_as_nlsys(disk):
    sys = open_loop_system(disk)
    assert sys.ninputs == 0
    x0 = np.zeros(len(disk.state))
    x0[-1] = 12.0
    np.testing.assert_allclose(sys.dynamics(0, x0, np.zeros(0)), disk.rates(x0), atol=0)
    with pytest.raises(ValidationError, match="plant"):
        open_loop_system(sp.eye(2))
