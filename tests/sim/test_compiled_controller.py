"""The compiled controller (control_update of the loop) against OutputTracker.evaluate."""

import numpy as np
import pytest

from pfaffian.control.allocation import WeightedPseudoInverseAllocator
from pfaffian.control.tracker import OutputTracker
from pfaffian.errors import ValidationError
from pfaffian.experiments.case import build_case
from pfaffian.sim.compiled import CompiledController
from pfaffian.sim.loop_layout import Signal

FIELDS = {
    "e": Signal.E,
    "e_dot": Signal.E_DOT,
    "s": Signal.S,
    "v_eq": Signal.V_EQ,
    "v_s": Signal.V_S,
    "u": Signal.U,
}


@pytest.mark.parametrize("controller", ["ors", "opid"])
def test_one_update_equals_the_tracker_at_perturbed_states(short_scenario, controller):
    case = build_case(short_scenario, controller)
    tracker, reference = case.tracker, case.reference
    compiled = CompiledController(tracker, reference)
    rng = np.random.default_rng(3)
    b = tracker.b
    for index in (0, 17, 2000, 9000):
        q = reference.q[index] + rng.normal(scale=0.05, size=case.q0.size)
        eta = case.eta0 + rng.normal(scale=0.2, size=b)
        integrals = rng.normal(scale=0.01, size=2 * b)
        y_d, y_dot_d, y_ddot_d = reference.at(index)
        expected = tracker.evaluate(q, eta, integrals[:b], integrals[b:], y_d, y_dot_d, y_ddot_d)
        compiled.update(index, q, eta, integrals)
        np.testing.assert_allclose(compiled.tau, expected.tau, rtol=1e-12, atol=1e-12)
        for name, row in FIELDS.items():
            np.testing.assert_allclose(
                compiled.sample[row], getattr(expected, name), rtol=1e-12, atol=1e-12
            )
        assert compiled.sample[Signal.BETA, 0] == pytest.approx(expected.beta, rel=1e-12)


def test_refuses_an_allocation_it_does_not_implement(ors_case):
    t = ors_case.tracker
    weighted = OutputTracker(
        t.model, t.manifold, t.switching, WeightedPseudoInverseAllocator(np.eye(t.model.n_inputs))
    )
    with pytest.raises(ValidationError, match=r"tracker\.allocator"):
        CompiledController(weighted, ors_case.reference)
