"""Output paths: derivatives, start at rest, closure, the zero-dynamics table, errors."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pfaffian.errors import ValidationError
from pfaffian.models.differential_drive import differential_drive
from pfaffian.sim.paths import (
    FigureEightPath,
    LaneChangePath,
    output_path_table,
    ramped_progress,
    start_configuration,
)

PATHS = [FigureEightPath(3.0, 40.0, 5.0), LaneChangePath(2.0, 3.0, 6.0, 4.0, 1.5)]


@pytest.fixture(scope="module")
def drive_model():
    return differential_drive().numeric()


@pytest.mark.parametrize("path", PATHS, ids=["eight", "lane"])
@settings(max_examples=40, deadline=None)
@given(t=st.floats(0.0, 80.0))
def test_derivatives_are_consistent(path, t):
    h = 1e-5
    y, y_dot, y_ddot = path.output(np.array([t, t + h, t + 2 * h]))
    np.testing.assert_allclose((y[2] - y[0]) / (2 * h), y_dot[1], atol=1e-6)
    np.testing.assert_allclose((y_dot[2] - y_dot[0]) / (2 * h), y_ddot[1], atol=1e-5)


@pytest.mark.parametrize("path", PATHS, ids=["eight", "lane"])
def test_paths_start_at_rest_at_the_origin_heading_along_x(path):
    y, y_dot, y_ddot = path.output(np.array([0.0, 0.5]))
    np.testing.assert_array_equal(y[0], [0.0, 0.0])
    np.testing.assert_array_equal(y_dot[0], [0.0, 0.0])
    np.testing.assert_array_equal(y_ddot[0], [0.0, 0.0])
    assert y_dot[1, 0] > 0 and abs(y_dot[1, 1]) < 1e-6 * y_dot[1, 0]


def test_figure_eight_closes_every_period_once_up_to_speed():
    path = FigureEightPath(3.0, 40.0, 5.0)
    t = np.linspace(5.0, 30.0, 11)
    y, y_dot, _ = path.output(t)
    y_later, y_dot_later, _ = path.output(t + 40.0)
    np.testing.assert_allclose(y_later, y, atol=1e-9)
    np.testing.assert_allclose(y_dot_later, y_dot, atol=1e-9)
    assert np.max(np.abs(path.output(np.linspace(0, 80, 2001))[0])) <= 3.0 + 1e-12


def test_lane_change_moves_sideways_by_its_width():
    path = LaneChangePath(2.0, 3.0, 6.0, 4.0, 1.5)
    y, y_dot, _ = path.output(np.array([5.9, 10.1, 20.0]))
    assert y[0, 1] == 0.0 and y[1, 1] == pytest.approx(1.5) and y[2, 1] == pytest.approx(1.5)
    assert y_dot[2, 0] == pytest.approx(2.0)


def test_ramped_progress_reaches_its_rate():
    s, s_dot, s_ddot = ramped_progress(np.array([0.0, 2.0, 4.0, 10.0]), 3.0, 4.0)
    assert s[0] == 0.0 and s_dot[0] == 0.0
    np.testing.assert_allclose(s_dot[2:], 3.0)
    np.testing.assert_allclose(s_ddot[2:], 0.0, atol=1e-15)
    assert s[3] == pytest.approx(3.0 * 4.0 * 0.5 + 3.0 * 6.0)


@pytest.mark.parametrize("path", PATHS, ids=["eight", "lane"])
def test_table_follows_the_zero_dynamics_of_the_path(drive_model, path):
    y0 = path.output(np.zeros(1))[0][0]
    q0 = start_configuration(drive_model, (0, 1), y0)
    np.testing.assert_allclose(drive_model.output(q0), y0, atol=1e-12)
    table = output_path_table(drive_model, path, q0, 1e-2, 2000)
    assert table.samples == 4001
    for j in range(0, table.samples, 173):
        np.testing.assert_allclose(drive_model.output(table.q[j]), table.y[j], atol=1e-7)
        np.testing.assert_allclose(
            drive_model.F(table.q[j]) @ table.eta[j], table.y_dot[j], atol=1e-12
        )


def test_table_refuses_a_start_off_the_path(drive_model):
    with pytest.raises(ValidationError, match=r"path's start"):
        output_path_table(drive_model, PATHS[0], np.zeros(drive_model.n), 1e-2, 10)


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: FigureEightPath(size_m=0.0), "reference.size_m"),
        (lambda: FigureEightPath(period_s=float("nan")), "reference.period_s"),
        (lambda: FigureEightPath(ramp_s="slow"), "reference.ramp_s"),
        (lambda: LaneChangePath(duration_s=-1.0), "reference.duration_s"),
        (lambda: LaneChangePath(start_s=-1.0), "reference.start_s"),
        (lambda: LaneChangePath(width_m=True), "reference.width_m"),
    ],
)
def test_invalid_paths_name_the_field(make, field):
    with pytest.raises(ValidationError) as error:
        make()
    assert error.value.field == field


def test_table_refuses_a_near_singular_decoupling_matrix():
    # a look-ahead of 1 nm: det F = R² l / (2c) ≈ 2e-11, the output barely sees the heading
    model = differential_drive({"l": 1e-9}).numeric()
    path = PATHS[0]
    q0 = start_configuration(model, (0, 1), path.output(np.zeros(1))[0][0])
    with pytest.raises(ValidationError) as error:
        output_path_table(model, path, q0, 1e-2, 200)
    assert error.value.field == "reference" and "near-singular" in str(error.value)
