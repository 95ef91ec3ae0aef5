"""The bodies of a sweep's Dask tasks, importable without the model (no sympy, numba, pandas).

The process that runs a sweep submits these functions; Dask sends them by reference (module
and name), so importing this module must stay cheap there. In a worker they unpickle the
specification once (:func:`worker_spec`), build each case from its index, and run it with
:mod:`~pfaffian.experiments.sweep_runner` (imported on first use, in the worker only).

A batch is given as index ranges ``((start, stop), ...)`` (half-open, in index order).
"""

from __future__ import annotations

import pickle
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from pfaffian.experiments.sweep_spec import SweepSpec

__all__ = ["STATUSES", "run_batch", "warm_worker", "worker_spec"]

#: Case outcomes: ``ok``; ``diverged`` (non-finite state); ``singular`` (F or the mass
#: matrix); ``invalid`` (the case's values are out of range, e.g. a drawn negative mass);
#: ``error`` (any other exception, recorded with its type).
STATUSES = ("ok", "diverged", "singular", "invalid", "error")

_SPECS: dict[str, SweepSpec] = {}


def worker_spec(payload: bytes, fingerprint: str) -> SweepSpec:
    """The specification of a plan's payload, unpickled once per process (two are kept).

    Parameters
    ----------
    payload : bytes
        :attr:`~pfaffian.experiments.sweep_plan.SweepPlan.payload`.
    fingerprint : str
        The sweep's fingerprint (the cache key).

    Returns
    -------
    SweepSpec
        The specification.
    """
    spec = _SPECS.get(fingerprint)
    if spec is None:
        spec = pickle.loads(payload)  # written by this sweep's own plan
        if len(_SPECS) >= 2:
            _SPECS.clear()
        _SPECS[fingerprint] = spec
    return spec


def run_batch(
    payload: bytes, fingerprint: str, ranges: Sequence[tuple[int, int]]
) -> list[dict[str, Any]]:
    """Run the cases of some index ranges (the body of one Dask task).

    Parameters
    ----------
    payload : bytes
        The pickled specification.
    fingerprint : str
        The sweep's fingerprint.
    ranges : sequence of (int, int)
        Half-open index ranges, in order.

    Returns
    -------
    list of dict
        One row per case, in index order
        (:func:`~pfaffian.experiments.sweep_runner.run_one`).
    """
    from pfaffian.experiments.sweep_runner import run_cases

    spec = worker_spec(payload, fingerprint)
    cases = [spec.case(i) for start, stop in ranges for i in range(start, stop)]
    return run_cases(spec.base, spec.base_fingerprint, cases)


def warm_worker(payload: bytes, fingerprint: str) -> dict[str, Any]:
    """Prepare a worker process (specification, model, reference, compiled loop).

    Parameters
    ----------
    payload : bytes
        The pickled specification.
    fingerprint : str
        The sweep's fingerprint.

    Returns
    -------
    dict
        ``pid`` and ``seconds`` spent.
    """
    from pfaffian.experiments.sweep_runner import warm_template

    spec = worker_spec(payload, fingerprint)
    return warm_template(spec.base, spec.base_fingerprint)
