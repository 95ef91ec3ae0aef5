"""Open-loop simulation of passive and driven plants, with the closed loop's result type."""

import numpy as np
import pytest
import sympy as sp

from pfaffian.benchmarks.chaplygin import closed_form
from pfaffian.mechanics import ConstrainedSystem, reduce_system
from pfaffian.models.chaplygin_sleigh import chaplygin_sleigh_system
from pfaffian.sim.open_loop import simulate_open_loop
from pfaffian.sim.plant import NominalPlant
from pfaffian.sim.simulate import Settings, SimulationDivergedError


@pytest.fixture(scope="module")
def passive_sleigh():
    """The sleigh described with no inputs at all (a passive system)."""
    s = chaplygin_sleigh_system()
    passive = ConstrainedSystem(
        s.coordinates,
        mass_matrix=s.mass_matrix,
        constraints=s.constraints,
        inputs=sp.zeros(3, 0),
        parameters=s.parameters,
        velocities=s.velocities,
    )
    theta = s.coordinates[2]
    N = sp.Matrix([[sp.cos(theta), 0], [sp.sin(theta), 0], [0, 1]])
    reduced = reduce_system(passive, null_basis=N)
    assert reduced.verify().p == 0 and reduced.B_r.shape == (2, 0)
    return NominalPlant(reduced.numeric(backend="python"))


def test_passive_system_matches_the_closed_form(passive_sleigh, tmp_path):
    run = simulate_open_loop(
        passive_sleigh, np.zeros(3), np.array([0.2, 1.5]),
        Settings(dt_s=1e-3, steps=1000, integrator="rk4"),
    )  # fmt: skip
    v, omega = closed_form(run.time, 0.2, 1.5)
    np.testing.assert_allclose(run["eta"], np.column_stack([v, omega]), atol=1e-13)
    assert run["tau"].shape == (1001, 0)
    assert run.names["quasi_velocity"] == ["eta_1", "eta_2"]
    # the closed loop's writers apply unchanged
    assert run.to_csv(tmp_path / "run.csv").exists()
    np.testing.assert_allclose(run["q_full"], run["q"], atol=0)


def test_euler_is_first_order(passive_sleigh):
    errors = []
    for dt in (2e-3, 1e-3):
        run = simulate_open_loop(
            passive_sleigh, np.zeros(3), np.array([0.2, 1.5]),
            Settings(dt_s=dt, steps=round(1.0 / dt), integrator="euler"),
        )  # fmt: skip
        v, _ = closed_form(run.time, 0.2, 1.5)
        errors.append(abs(run["eta"][-1, 0] - v[-1]))
    assert 1.8 < errors[0] / errors[1] < 2.2


def test_driven_plant_and_divergence():
    from pfaffian.models.chaplygin_sleigh import chaplygin_sleigh

    plant = NominalPlant(chaplygin_sleigh(look_ahead=False).numeric(backend="python"))
    push = simulate_open_loop(
        plant, np.zeros(3), np.zeros(2), Settings(dt_s=1e-3, steps=100, integrator="rk4"),
        input_law=lambda t, q, eta: np.array([2.0, 0.0]),
    )  # fmt: skip
    # F = m v̇ from rest along the heading: v = F t / m = 2·0.1/2
    np.testing.assert_allclose(push["eta"][-1], [0.1, 0.0], atol=1e-12)
    with pytest.raises(SimulationDivergedError, match="non-finite"):
        simulate_open_loop(
            plant, np.zeros(3), np.zeros(2), Settings(steps=10),
            input_law=lambda t, q, eta: np.array([np.nan, 0.0]),
        )  # fmt: skip
