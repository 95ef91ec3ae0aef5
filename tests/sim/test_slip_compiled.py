"""The compiled slip loop against the reference engine (the oracle), and what it refuses.

Motor limits and sampled control on the slip plant: ``test_slip_real_controller.py``.
"""

from pathlib import Path

import numpy as np
import pytest

from pfaffian.errors import SingularityError, ValidationError
from pfaffian.experiments.case import build_case, run_case, stream_case
from pfaffian.experiments.scenario import load_scenario
from pfaffian.sim.plant import weighted_least_squares

ROOT = Path(__file__).resolve().parents[2]

#: Metrics the two engines must agree on (the contact metrics of issue 13 among them).
METRICS = (
    "max_slip_ratio", "max_slip_angle_rad", "max_traction_utilisation",
    "traction_limited_fraction", "max_position_error_m", "rms_position_error_m",
    "max_output_error_m", "chattering_rms", "peak_wheel_input", "assumption9_fraction",
    "assumption11_fraction", "min_eps1_margin", "min_eps2_margin", "boundary_layer_fraction",
)  # fmt: skip


def _slip(path, mu, duration, log_every, stiffness=1.0):
    return load_scenario(ROOT / path).with_changes(
        {"contact": {"model": "slip", "friction_coefficient": mu,
                     "slip_stiffness_scale": stiffness},
         "simulation": {"duration_s": duration, "log_every": log_every},
         "metrics": {"steady_state_start_s": 0.0}}
    )  # fmt: skip


@pytest.mark.parametrize(
    ("path", "mu", "duration", "log_every", "controller"),
    [
        ("scenarios/paper.toml", 0.6, 0.3, 1, "ors"),
        ("scenarios/paper.toml", 0.05, 0.25, 5, "opid"),  # traction-limited: Dugoff saturated
        pytest.param(  # the car's slip model and loop compile cold in a test session: minutes
            "scenarios/vehicles/car.toml", 0.6, 0.3, 3, "ors", marks=pytest.mark.slow
        ),
    ],
)
def test_the_compiled_slip_loop_agrees_with_the_reference_engine(
    path, mu, duration, log_every, controller
):
    case = build_case(_slip(path, mu, duration, log_every), controller)
    compiled, metrics = run_case(case, "compiled")
    reference, expected = run_case(case, "reference")
    assert compiled.attributes["engine"] == "compiled"
    assert compiled.names == reference.names
    assert set(compiled.series) == set(reference.series)
    np.testing.assert_array_equal(compiled.time, reference.time)
    for name, values in reference.series.items():
        scale = max(1.0, float(np.max(np.abs(values))))
        np.testing.assert_allclose(compiled[name], values, rtol=0, atol=1e-9 * scale, err_msg=name)
    for name in METRICS:
        want, got = getattr(expected, name), getattr(metrics, name)
        if want is None:
            assert got is None, name
        else:
            assert got == pytest.approx(want, rel=1e-9, abs=1e-12), name
    assert metrics.stopped_at_s is None and expected.stopped_at_s is None
    if mu < 0.1:  # the run exercises the friction circle
        assert metrics.max_traction_utilisation > 0.9


def test_the_compiled_slip_loop_tends_to_the_rolling_loop_with_a_stiff_contact():
    """μ = 10 and 10⁴ × the stiffness: the compiled slip loop follows the compiled rolling one."""
    stiff = _slip("scenarios/paper.toml", 10.0, 0.3, 1, stiffness=1e4)
    rolling = stiff.with_changes({"contact": {"model": "rolling"}})
    slip_result, _ = run_case(build_case(stiff, "ors"), "compiled")
    rolling_result, _ = run_case(build_case(rolling, "ors"), "compiled")
    distance = np.abs(rolling_result["q_full"][:, :2] - slip_result["q_full"][:, :2])
    assert distance.max() < 1e-6


def test_the_streamed_loop_names_the_contact_model_it_does_not_cover():
    case = build_case(_slip("scenarios/paper.toml", 0.6, 0.05, 1), "ors")
    with pytest.raises(ValidationError) as info:
        stream_case(case, None)
    assert info.value.field == "contact.model"


def test_the_weighted_least_squares_is_the_weighted_solution():
    rng = np.random.default_rng(3)
    for rows, columns in ((13, 7), (13, 2), (5, 5)):
        A = rng.normal(size=(rows, columns))
        A[rng.random(A.shape) < 0.3] = 0.0  # the zero entries the scalar code skips
        A[np.arange(columns), np.arange(columns)] += 3.0  # full column rank
        b = rng.normal(size=rows)
        w = rng.uniform(1e-3, 2.0, size=rows)
        expected = np.linalg.lstsq(A * w[:, None], b * w, rcond=None)[0]
        np.testing.assert_allclose(weighted_least_squares(A, b, w), expected, atol=1e-10)
    with pytest.raises(SingularityError):
        weighted_least_squares(np.ones((4, 2)), np.ones(4), np.ones(4))
