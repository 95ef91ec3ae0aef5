"""from_kane keeps its result in the kernel cache: a warm call skips KanesMethod (issue 15)."""

import logging

import numpy as np
import pytest
import sympy as sp
from sympy.physics.mechanics import Point, ReferenceFrame, RigidBody, dynamicsymbols, inertia

from pfaffian.interop import kane_mechanics
from pfaffian.interop.kane_fingerprint import kane_inputs_key
from pfaffian.interop.kane_mechanics import from_kane


def _knife_edge(mass=2.0, inertia_scale=1):
    """A knife edge in Kane form: forward speed v without a coordinate, w dependent."""
    th, w_z, v, w = dynamicsymbols("theta omega v w")
    m, I_c, F, T = sp.symbols("m I_c F T")
    N = ReferenceFrame("N")
    B = N.orientnew("B", "Axis", (th, N.z))
    B.set_ang_vel(N, w_z * N.z)
    P = Point("P")
    P.set_vel(N, v * B.x + w * B.y)
    body = RigidBody("body", P, B, m, (inertia(B, 0, 0, inertia_scale * I_c), P))
    return dict(
        frame=N, bodies=[body], loads=[(P, F * B.x), (B, T * N.z)], q_ind=[th], u_ind=[w_z, v],
        kd_eqs=[th.diff() - w_z], u_dependent=[w], velocity_constraints=[P.vel(N).dot(B.y)],
        inputs=[F, T], parameters={m: mass, I_c: 0.3},
    )  # fmt: skip


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("PFAFFIAN_CACHE_DIR", str(tmp_path))
    return tmp_path / "kernels"


def _refuse_kanes_method(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("KanesMethod was run")

    monkeypatch.setattr(kane_mechanics, "KanesMethod", refuse)


def _rates(model):
    x = np.array([0.3, 0.7, 1.2])
    return model.rates(x, np.array([0.5, 0.06]))


def test_a_second_call_is_restored_without_kanes_method(cache_dir, monkeypatch):
    built = from_kane(**_knife_edge())
    expected = _rates(built)
    _refuse_kanes_method(monkeypatch)
    restored = from_kane(**_knife_edge())  # new sympy objects, same model: the same key
    assert restored.state == built.state and restored.kane_form
    assert restored.system.n_speeds == 3
    np.testing.assert_array_equal(_rates(restored), expected)
    # θ̇ = ω, ω̇ = T/I_c, v̇ = F/m: the restored model is the knife edge
    np.testing.assert_allclose(_rates(restored), [0.7, 0.06 / 0.3, 0.5 / 2.0], rtol=1e-12)
    with pytest.raises(AssertionError, match="KanesMethod was run"):
        from_kane(**_knife_edge(mass=3.0))  # another parameter value: another key


def test_a_truncated_cache_entry_is_rebuilt_quietly(cache_dir, caplog):
    expected = _rates(from_kane(**_knife_edge()))
    records = [p for p in cache_dir.glob("source_*") if '"kane_form"' in p.read_text()]
    assert len(records) == 1
    text = records[0].read_text()
    records[0].write_text(text[: len(text) // 2])
    with caplog.at_level(logging.WARNING):
        again = from_kane(**_knife_edge())
    assert "damaged" in caplog.text
    np.testing.assert_array_equal(_rates(again), expected)
    assert '"kane_form"' in records[0].read_text()  # stored again, whole


def _key(**changes):
    model = _knife_edge(**changes)
    frame, bodies, loads = model.pop("frame"), model.pop("bodies"), model.pop("loads")
    return kane_inputs_key(frame, bodies, loads, model)


def test_the_key_follows_the_model_not_the_objects():
    assert _key() == _key()  # rebuilt sympy objects
    assert _key(inertia_scale=2) != _key()  # the body's inertia
    assert _key(mass=3.0) != _key()  # a parameter value
