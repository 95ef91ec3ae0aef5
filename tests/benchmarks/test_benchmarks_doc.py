"""docs/benchmarks.md runs as written: both bicycles from description to Table 2 eigenvalues."""

from pathlib import Path

import numpy as np

PAGE = Path(__file__).resolve().parents[2] / "docs" / "benchmarks.md"


def test_benchmarks_page_runs(whipple, capsys, run_markdown):
    namespace = run_markdown(PAGE)
    assert namespace["__blocks__"] == 9
    printed = capsys.readouterr().out
    assert "8 5 ('T_phi', 'T_delta', 'T_R')" in printed
    assert "weave 4.2923825363411" in printed
    assert printed.count("x + y + sin(x)/2 + sin(y)/2 [ 0.7 -0.7]") == 2
    assert namespace["bicycle"].coordinate_names == [
        "x", "y", "psi", "phi", "delta", "theta_R", "theta_F"
    ]  # fmt: skip
    np.testing.assert_allclose(namespace["run"].time[-1], 2.0)
    assert "(q1, q2, q5, u2, u3, u5) 6" in printed  # sympy's bicycle through from_kane
    np.testing.assert_allclose(namespace["ride"].time[-1], 2.0)  # the LQR ride
