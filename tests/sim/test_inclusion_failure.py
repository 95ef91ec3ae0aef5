"""Status.INCLUSION end to end: the closed loop's Newton for q_d fails, one line names the time.

A test-only vehicle (written next to its scenario file, where scenario files look for
vehicle modules first): the differential drive with its heading given by

    asin(θ/Θ) = asin(R(φ_R − φ_L)/(2c Θ)),   Θ = 1.05 rad,

whose only root is the explicit heading while |R(φ_R − φ_L)/(2c)| < Θ and which has no
root beyond (φ is not defined there). The sample points of the reduction have |θ| < 1 rad
(the coordinates drawn in (−1, 1)), so the reduction and the kernels are built. Started 1 m
beside its figure-eight, the robot turns hard towards it and its heading passes Θ after
about 1.2 s (the desired heading stays near 0, so the reference is valid), where the
compiled loop's Newton iteration for θ meets a non-finite residual and returns
``Status.INCLUSION``. ``run_case`` must raise the one-line
:class:`~pfaffian.errors.ConvergenceError` naming that time, and ``pfaffian simulate`` must
print it as one line with exit status 1 (a run that failed, the CLI's convention), never a
traceback or NaN results.
"""

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pfaffian.errors import ConvergenceError
from pfaffian.experiments.case import build_case, run_case
from pfaffian.experiments.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
LIMIT = 1.05  # rad

VEHICLE = f'''
"""Test vehicle: the differential drive with a heading constraint defined for |θ| < {LIMIT}."""
from dataclasses import replace

import sympy as sp

from pfaffian.mechanics.implicit_reduced import reduce_implicit
from pfaffian.models import differential_drive as dd
from pfaffian.models.vehicle import vehicle_by_name

NAME = "bounded_heading:vehicle"


def _f(angle):
    return sp.asin(angle / sp.Rational("{LIMIT}"))  # exact: the identity checks are exact


def reduce(parameters=None):
    system = dd.differential_drive_system(parameters)
    velocity = dict(zip(system.coordinates, system.velocities, strict=True))
    heading = dd.R * (dd.phi_R - dd.phi_L) / (2 * dd.c)
    return reduce_implicit(
        system,
        holonomic=[_f(dd.theta) - _f(heading)],
        dependent=[dd.theta],
        quasi_velocities=[velocity[dd.phi_L], velocity[dd.phi_R]],
        output=list(dd.look_ahead_output()),
    )


def vehicle():
    return replace(vehicle_by_name("differential-drive"), name=NAME, reduce=reduce)
'''


@pytest.fixture(scope="module")
def scenario_file(tmp_path_factory):
    folder = tmp_path_factory.mktemp("bounded")
    (folder / "bounded_heading.py").write_text(VEHICLE)
    text = (ROOT / "scenarios" / "vehicles" / "differential-drive.toml").read_text()
    for old, new in (
        ('name = "differential-drive"', 'name = "bounded_heading:vehicle"'),
        ("duration_s = 60.0", "duration_s = 3.0"),
        ("steady_state_start_s = 15.0", "steady_state_start_s = 2.0"),
        ("speed_window_start_s = 15.0", "speed_window_start_s = 2.0"),
        ("initial_lateral_offset_m = 0.2", "initial_lateral_offset_m = 1.0"),
    ):
        assert old in text
        text = text.replace(old, new, 1)
    path = folder / "bounded.toml"
    path.write_text(text)
    return path


@pytest.mark.slow
def test_failed_newton_is_one_convergence_error_naming_the_time(scenario_file, tmp_path):
    case = build_case(load_scenario(scenario_file), "ors")
    with pytest.raises(ConvergenceError) as error:
        run_case(case)
    message = str(error.value)
    assert "\n" not in message
    assert "dependent coordinates of ι_Q in the closed loop" in message
    assert "singular ∂φ/∂q_d or no root near the last step's values" in message
    time = float(re.search(r"at t = ([0-9.]+) s", message).group(1))
    assert 1.0 < time < 1.6  # while the robot turns hard towards the path
    # the explicit drive's heading crosses Θ then (the desired heading stays near 0)
    explicit = load_scenario(ROOT / "scenarios" / "vehicles" / "differential-drive.toml")
    explicit = explicit.with_changes(
        {
            "simulation": {"duration_s": 3.0, "log_every": 10},
            "metrics": {"steady_state_start_s": 2.0, "speed_window_start_s": 2.0},
            "reference": {"initial_lateral_offset_m": 1.0},
        }
    )
    result, _ = run_case(build_case(explicit, "ors"))
    heading, t = np.abs(result["q_full"][:, 2]), result.time
    after = (t > time + 0.02) & (t < time + 0.3)
    assert heading[t < time - 0.02].max() < LIMIT < heading[after].min()
    assert np.abs(result["q_full_desired"][:, 2]).max() < 0.1

    # the command line: one line on stderr, exit status 1, no result folder left behind
    out = tmp_path / "run"
    command = [sys.executable, "-m", "pfaffian.cli", "simulate", str(scenario_file)]
    done = subprocess.run(
        [*command, "--controller", "ors", "--out", str(out)],
        capture_output=True,
        text=True,
        env={**os.environ, "PFAFFIAN_DEBUG": ""},
        timeout=900,
        check=False,
    )
    assert done.returncode == 1, done.stderr
    lines = [line for line in done.stderr.splitlines() if line.startswith("pfaffian: error:")]
    assert len(lines) == 1 and f"at t = {time:.4f} s" in lines[0], done.stderr
    assert "Traceback" not in done.stderr
    assert not out.exists()
