"""Code generation: both backends, the description-keyed cache, invalidation, errors."""

import re
import uuid

import numpy as np
import pytest
import sympy as sp

from pfaffian.errors import ValidationError
from pfaffian.mechanics import codegen
from pfaffian.mechanics.codegen import JointKernel, Kernel, generate_source, load_module
from pfaffian.mechanics.numeric import compile_kernels
from pfaffian.models.differential_drive import differential_drive

a, b = sp.symbols("a b", real=True)
k = sp.Symbol("k", positive=True)


def test_backends_agree_and_into_writes_in_place():
    kernels = [
        Kernel(
            "f",
            (("x", (a, b)),),
            sp.Matrix([[sp.sin(a) * k, sp.sign(b)], [a**2, sp.Rational(1, 3)]]),
        ),
        Kernel("g", (("x", (a, b)),), sp.Matrix([a * b]), scalar=True),
    ]
    source = generate_source(kernels, {k: 2.0})
    fast = load_module(source, "numba")
    plain = load_module(source, "python")
    x = np.array([0.3, -2.0])
    expected = np.array([[2 * np.sin(0.3), -1.0], [0.09, 1 / 3]])
    np.testing.assert_allclose(fast.f(x), expected)
    np.testing.assert_allclose(plain.f(x), expected)
    out = np.zeros((2, 2))
    fast.f_into(x, out)
    np.testing.assert_allclose(out, expected)
    assert fast.g(x) == pytest.approx(-0.6)
    assert plain.g(np.array([0.0, 0.0])) == 0.0


def test_powers_and_tan_print_without_pow_tan_or_raising_branches():
    # negative integer powers as reciprocals, half-integer powers through sqrt, tan as
    # sin/cos: same values, no pow/tan calls, no numba zero-power raise paths
    half = sp.Rational(1, 2)
    exprs = [a**-2, (a + b) ** -3, a ** (3 * half), (a + 1) ** (-3 * half), a ** (5 * half)]
    exprs += [b / a ** (3 * half), sp.tan(a) * sp.cos(a) + sp.tan(b)]
    source = generate_source([Kernel("p", (("x", (a, b)),), sp.Matrix(exprs))])
    assert "**(-" not in source and "**(1.5)" not in source and "tan" not in source
    x = np.array([0.7, 1.9])
    expected = [float(e.subs({a: x[0], b: x[1]})) for e in exprs]
    for backend in ("numba", "python"):
        np.testing.assert_allclose(load_module(source, backend).p(x), expected, rtol=1e-14)


def test_sines_of_sums_of_other_arguments_use_the_angle_sum_identities():
    exprs = [sp.sin(a + b) * sp.cos(a - b), sp.sin(a) + sp.cos(b), sp.cos(3 * a)]
    source = generate_source([Kernel("p", (("x", (a, b)),), sp.Matrix(exprs))])
    calls = set(re.findall(r"math\.(?:sin|cos)\(([^()]*)\)", source))
    assert calls == {"a", "b", "3*a"}  # sin/cos of a ± b from those of a and b
    x = np.array([0.7, -1.9])
    expected = [float(e.subs({a: x[0], b: x[1]})) for e in exprs]
    np.testing.assert_allclose(load_module(source, "numba").p(x), expected, rtol=1e-14)


def test_joint_kernel_writes_every_output_from_python_and_from_compiled_callers():
    joint = JointKernel(
        "terms", (("x", (a, b)),), (("u", sp.Matrix([sp.sin(a) * b])), ("v", sp.Matrix([[b**2]])))
    )
    caller = "@jit\ndef call_terms(x, u, v):\n    terms(x, u, v)\n    return u[0] + v[0, 0]\n"
    source = generate_source([joint], extra=caller)
    assert "@jit_inline\ndef terms(" in source  # inlined into compiled callers
    x = np.array([0.4, 3.0])
    for backend in ("numba", "python"):
        module = load_module(source, backend)
        u, v = np.zeros(1), np.zeros((1, 1))
        module.terms(x, u, v)
        np.testing.assert_allclose([u[0], v[0, 0]], [3 * np.sin(0.4), 9.0])
        assert module.call_terms(x, u, v) == pytest.approx(3 * np.sin(0.4) + 9.0)


def test_unknown_symbol_is_an_error():
    with pytest.raises(ValidationError, match="neither arguments nor constants"):
        generate_source([Kernel("f", (("x", (a,)),), sp.Matrix([a * b]))])


def test_bad_backend_and_name():
    with pytest.raises(ValidationError, match="backend"):
        load_module("x = 1\n", "fortran")
    with pytest.raises(ValidationError, match="identifier"):
        generate_source([Kernel("not a name", (), sp.Matrix([1]))])


def test_cache_skips_derivation_on_second_compile():
    calls = []

    def build():
        calls.append(1)
        return [Kernel("h", (("x", (a,)),), sp.Matrix([a + 1]))], {}, {"coordinates": []}, ""

    key = uuid.uuid4().hex  # fresh even with a persistent PFAFFIAN_CACHE_DIR
    first = compile_kernels(("cache-test", key, 1), build)
    second = compile_kernels(("cache-test", key, 1), build)
    assert len(calls) == 1
    assert second.source == first.source
    compile_kernels(("cache-test", key, 2), build)  # a different key is a miss
    assert len(calls) == 2


def test_reduced_model_cache_hit_does_no_symbolic_work(monkeypatch):
    differential_drive().numeric()  # make sure the entry exists
    fresh = differential_drive()
    monkeypatch.setattr(
        type(fresh), "verify", lambda self: pytest.fail("derivation ran on a cache hit")
    )
    model = fresh.numeric()
    assert model.report["holonomic"] == 1


def test_parameter_change_invalidates_cache():
    one = differential_drive().numeric()
    other = differential_drive({"R": 0.2}).numeric()
    assert one.source != other.source
    q, eta = np.zeros(4), np.ones(2)
    assert one.kinetic_energy(q, eta) != other.kinetic_energy(q, eta)


def test_numeric_model_pickles():
    import pickle

    model = differential_drive().numeric()
    clone = pickle.loads(pickle.dumps(model))
    q = np.array([0.1, 0.2, 0.3, 0.4])
    np.testing.assert_array_equal(clone.M_r(q), model.M_r(q))
    assert clone.coordinate_names == ["x", "y", "phi_L", "phi_R"]


def test_cache_directory_follows_environment(tmp_path, monkeypatch):
    monkeypatch.setenv("PFAFFIAN_CACHE_DIR", str(tmp_path))
    assert codegen.cache_directory() == tmp_path / "kernels"


def test_symbol_names_that_are_keywords_or_builtins():
    lam, flt, rng = sp.symbols("lambda float range", real=True)
    kernel = Kernel("f", (("x", (lam, flt, rng)),), sp.Matrix([lam + 2 * flt + 3 * rng]))
    module = load_module(generate_source([kernel]), "python")
    np.testing.assert_allclose(module.f(np.array([1.0, 2.0, 3.0])), [14.0])
