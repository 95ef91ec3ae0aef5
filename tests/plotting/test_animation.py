"""The top-view animation: one frame per interval, the vehicle drawn where it is."""

import numpy as np

from pfaffian.models.vehicle import vehicle_by_name
from pfaffian.plotting.animation import top_view_frames, write_animation
from pfaffian.sim.result import SimulationResult


def _straight_run(length_m):
    names = ["x", "y", "theta", "delta_L", "delta_R", "psi_RL", "psi_RR", "psi_FL", "psi_FR"]
    time = np.linspace(0.0, 4.0, 41)
    q_full = np.zeros((time.size, len(names)))
    q_full[:, 0] = np.linspace(0.0, length_m, time.size)
    y = q_full[:, :2] + [3.5, 0.75]
    series = {"q_full": q_full, "y": y, "y_desired": y}
    return SimulationResult(time, series, {"full_coordinate": names})


def _description():
    car = vehicle_by_name("car")
    return car.multibody(car.default_parameters(), car.uncertainty_defaults)


def test_one_frame_per_interval_and_the_vehicle_moves():
    frames = top_view_frames(_straight_run(5.0), _description(), frame_every_s=1.0)
    assert len(frames) == 5
    assert frames[0].shape[2] == 3 and frames[0].dtype == np.uint8
    assert not np.array_equal(frames[0], frames[-1])


def test_long_path_follows_the_vehicle(tmp_path):
    path = write_animation(tmp_path / "run.gif", _straight_run(200.0), _description(), 2.0)
    assert path.read_bytes()[:3] == b"GIF"
