"""docs/interop.md runs as written: its python blocks are executed in order, in one namespace."""

from pathlib import Path

import numpy as np

PAGE = Path(__file__).resolve().parents[2] / "docs" / "interop.md"


def test_interop_page_runs(capsys, run_markdown):
    namespace = run_markdown(PAGE)
    assert namespace["__blocks__"] == 3
    printed = capsys.readouterr().out
    assert "Matrix([[-sin(theta), cos(theta), 0]])" in printed
    assert namespace["reduced"].classification.closure_dimension == 3
    np.testing.assert_allclose(namespace["control"].dcgain(namespace["pid"]), 0.0, atol=1e-12)
    # the loop recovers from the 10 cm offset and the yaw push
    assert np.max(np.abs(namespace["response"].outputs[2:4, -1])) < 0.05
