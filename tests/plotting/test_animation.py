"""The film engine: frames spread over the run, the vehicle drawn where it is, a GIF written."""

import numpy as np
import pytest

from pfaffian.models.outline import Outline, Wheel
from pfaffian.models.vehicle import vehicle_by_name
from pfaffian.plotting.animation import (
    _film,
    close_up_half_width,
    payload_square,
    write_animation,
)
from pfaffian.sim.result import SimulationResult

NAMES = ["x", "y", "theta", "delta_L", "delta_R", "psi_RL", "psi_RR", "psi_FL", "psi_FR"]


def _straight_run(length_m, payload=False):
    time = np.linspace(0.0, 4.0, 41)
    q_full = np.zeros((time.size, len(NAMES)))
    q_full[:, 0] = np.linspace(0.0, length_m, time.size)
    q_full[:, 3:5] = 0.2  # steered wheels
    series = {"q_full": q_full, "q_full_desired": q_full + np.array([0.0, 0.1] + [0.0] * 7)}
    if payload:
        series["payload"] = np.column_stack([np.sin(time), np.zeros_like(time)])
    return SimulationResult(time, series, {"full_coordinate": NAMES})


def _outline():
    car = vehicle_by_name("car")
    return car.outline(car.default_parameters())


def _frame(figure):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(figure)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()


def test_frames_are_spread_over_the_run_and_the_vehicle_moves():
    results = {"ORS": _straight_run(5.0, payload=True), "OPID": _straight_run(4.0)}
    figure, update, count = _film(results, _outline(), ("x", "y"), "car", frames=5)
    assert count == 5
    first = (update(0), _frame(figure))
    last = (update(count - 1), _frame(figure))
    # per run: its point, body + 4 wheels; the first run also its payload square
    assert len(first[0]) == 2 * (1 + 5) + 1 == len(last[0])
    assert not np.array_equal(first[1], last[1])
    close = figure.axes[1]
    assert close.get_xlim()[0] == pytest.approx(5.0 - close_up_half_width(_outline(), 5.0))


def test_without_an_outline_only_the_positions_are_drawn():
    _figure, update, count = _film({"ORS": _straight_run(5.0)}, None, ("x", "y"), "", 3)
    assert count == 3 and len(update(1)) == 1


def test_close_up_and_payload_square():
    outline = Outline(((1.0, 0.5), (-1.0, 0.5), (-1.0, -0.5), (1.0, -0.5)),
                      (Wheel(0.8, 0.6, 0.3, 0.2),), 0.4)  # fmt: skip
    assert close_up_half_width(outline, 100.0) == pytest.approx(2.2 * 1.1)
    assert close_up_half_width(outline, 1.0) == pytest.approx(1.1)  # at least the vehicle
    assert close_up_half_width(None, 100.0) == 5.0
    np.testing.assert_allclose(payload_square(outline, 1.0, 0.0).mean(axis=0), [1.0, 0.0])
    np.testing.assert_allclose(np.ptp(payload_square(outline, 0.0, 0.0), axis=0), [0.4, 0.4])


def test_a_gif_with_the_frames_asked_for(tmp_path):
    from PIL import Image

    path = write_animation(tmp_path / "run.gif", {"ORS": _straight_run(200.0)}, _outline(),
                           ("x", "y"), "car", frames=3)  # fmt: skip
    with Image.open(path) as film:
        assert film.n_frames == 3
    assert [p.name for p in tmp_path.iterdir()] == ["run.gif"]
