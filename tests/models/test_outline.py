"""Top views of the vehicles: rigid placement, steered wheels, every catalogue vehicle."""

import numpy as np
import pytest

from pfaffian.models.outline import Outline, Wheel, pointed_body
from pfaffian.models.vehicle import VEHICLE_NAMES, vehicle_by_name

SQUARE = Outline(
    body=((1.0, -0.5), (1.0, 0.5), (-1.0, 0.5), (-1.0, -0.5)),
    wheels=(Wheel(1.0, 0.5, 0.2, 0.1, "delta"), Wheel(-1.0, 0.5, 0.2, 0.1)),
    payload_size_m=0.3,
)


def test_placement_is_a_rigid_motion():
    body, front, rear = SQUARE.placed(3.0, -2.0, 0.7, {"delta": 0.0})
    reference = SQUARE.placed(0.0, 0.0, 0.0, {"delta": 0.0})
    for moved, still in zip((body, front, rear), reference, strict=True):
        d_moved = np.linalg.norm(moved[:, None] - moved[None], axis=-1)
        d_still = np.linalg.norm(still[:, None] - still[None], axis=-1)
        np.testing.assert_allclose(d_moved, d_still, atol=1e-12)
    np.testing.assert_allclose(body.mean(axis=0), [3.0, -2.0], atol=1e-12)


def test_heading_turns_the_forward_axis():
    body = SQUARE.placed(0.0, 0.0, np.pi / 2, {})[0]
    np.testing.assert_allclose(body[0], [0.5, 1.0], atol=1e-12)  # (1, -0.5) turned by 90°


def test_steering_turns_only_its_wheel_about_its_center():
    straight = SQUARE.placed(0.0, 0.0, 0.0, {"delta": 0.0})
    steered = SQUARE.placed(0.0, 0.0, 0.0, {"delta": 0.4})
    np.testing.assert_allclose(steered[0], straight[0])
    np.testing.assert_allclose(steered[2], straight[2])
    assert not np.allclose(steered[1], straight[1])
    np.testing.assert_allclose(steered[1].mean(axis=0), [1.0, 0.5], atol=1e-12)
    edge = steered[1][0] - steered[1][1]  # the wheel's long edge, 2 r along its heading
    np.testing.assert_allclose(np.arctan2(edge[1], edge[0]), 0.4, atol=1e-12)


def test_pointed_body_spans_its_ends():
    body = np.array(pointed_body(2.0, -1.0, 0.5))
    assert body[:, 0].min() == -1.0 and body[:, 0].max() == 2.0
    assert np.abs(body[:, 1]).max() == 0.5


@pytest.mark.parametrize("name", VEHICLE_NAMES)
def test_every_shipped_vehicle_has_an_outline_from_its_parameters(name):
    vehicle = vehicle_by_name(name)
    values = vehicle.default_parameters()
    outline = vehicle.outline(values)
    steered = {w.steering for w in outline.wheels if w.steering}
    assert steered == set(vehicle.steering)
    assert len(outline.body) >= 3 and outline.payload_size_m > 0
    bigger = vehicle.outline({k: 2 * v if k != "y_cm" else v for k, v in values.items()})
    assert np.ptp(np.array(bigger.body)[:, 0]) > np.ptp(np.array(outline.body)[:, 0])


def test_rover_wheels_sit_where_its_constraints_put_them():
    """Module docstring of pfaffian.models.rover: front (L, ±c), center (0, ±c), rear (−L0, ±c)."""
    values = vehicle_by_name("rover").default_parameters()
    wheels = vehicle_by_name("rover").outline(values).wheels
    L, L0, c = values["L"], values["L0"], values["c"]
    centers = sorted((w.x_m, w.y_m) for w in wheels)
    assert centers == sorted([(x, s * c) for x in (L, 0.0, -L0) for s in (1, -1)])
    by_steering = {w.steering: (w.x_m, w.y_m) for w in wheels if w.steering}
    assert by_steering == {"delta_p": (L, c), "delta_s": (L, -c)}  # port is +y
