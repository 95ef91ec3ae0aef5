"""Shared pieces of the fault catalogue: a short paper scenario and a user's vehicle folder."""

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

#: A sleigh whose output is the contact point itself: F = [[cos θ, 0], [sin θ, 0]], det F ≡ 0.
SINGULAR_VEHICLE = """
import dataclasses

import sympy as sp

from pfaffian.mechanics import reduce_system
from pfaffian.models import chaplygin_sleigh as cs
from pfaffian.models.vehicle import vehicle_by_name


def _reduce(values):
    N = sp.Matrix([[sp.cos(cs.theta), 0], [sp.sin(cs.theta), 0], [0, 1]])
    system = cs.chaplygin_sleigh_system(values)
    return reduce_system(system, null_basis=N, output=[cs.x, cs.y])


vehicle = dataclasses.replace(
    vehicle_by_name("chaplygin-sleigh"), name="contact-point-sleigh", reduce=_reduce
)
"""

#: A working vehicle module of a user's.
GLIDER = """
import dataclasses
from pfaffian.models.vehicle import vehicle_by_name

vehicle = dataclasses.replace(vehicle_by_name("chaplygin-sleigh"), name="faults-glider")
"""

SHORT_RUN = "[simulation]\nduration_s = 2.0\n[metrics]\nsteady_state_start_s = 1.0\n"


@pytest.fixture(scope="session")
def short(tmp_path_factory):
    """The paper scenario shortened to 2 s (steady state from 1 s)."""
    path = tmp_path_factory.mktemp("scenario") / "short.toml"
    text = (ROOT / "scenarios" / "paper.toml").read_text()
    text = text.replace("duration_s = 120.0", "duration_s = 2.0")
    text = text.replace("steady_state_start_s = 15.0", "steady_state_start_s = 1.0")
    path.write_text(text)
    return str(path)


@pytest.fixture
def user_folder(tmp_path):
    """A folder with vehicle modules of a user's and one scenario per module."""
    modules = {
        "faults_boom": 'raise RuntimeError("boom at import")\n',
        "faults_broken": "def f(:\n    pass\n",
        "faults_glider": GLIDER,
        "faults_singular": SINGULAR_VEHICLE,
    }
    for name, text in modules.items():
        (tmp_path / f"{name}.py").write_text(text)
        (tmp_path / f"{name}.toml").write_text(f'model = "{name}:vehicle"\n{SHORT_RUN}')
    (tmp_path / "misspelt.toml").write_text(f'model = "faults_glider:vehicl"\n{SHORT_RUN}')
    return tmp_path


@pytest.fixture
def sleigh_scenario(tmp_path):
    """A 2 s lane change of the shipped Chaplygin sleigh."""
    path = tmp_path / "sleigh.toml"
    path.write_text(
        'model = "chaplygin-sleigh"\n[reference]\nkind = "lane-change"\nspeed_mps = 1.0\n'
        + SHORT_RUN
    )
    return path
