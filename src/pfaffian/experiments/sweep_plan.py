"""What the process that runs a sweep knows of it: a :class:`SweepPlan` (no model, no sympy).

The process that runs a sweep only orchestrates: it cuts case indices into batches, submits
them and stores the rows that come back. It needs the sweep's size, fingerprints and
description, and the specification in a form it can forward to the workers without reading
it: :attr:`SweepPlan.payload`, the pickled :class:`~pfaffian.experiments.sweep_spec.SweepSpec`
(its base scenario, grids and distributions; a few kB). The workers unpickle it once
(:func:`~pfaffian.experiments.sweep_tasks.worker_spec`) and build each case from its index
(:meth:`~pfaffian.experiments.sweep_spec.SweepSpec.case`), so the stream of cases never
passes through this process either.

Validating a specification file imports the vehicle's symbolic model and the controller
design (sympy, scipy: some 110 MB that would stay in the process for the whole sweep), so
:func:`plan_file` does it in a short-lived child process (``python -m
pfaffian.experiments.sweep_plan SPEC``) that sends back the plan, or the
:class:`~pfaffian.errors.ValidationError` naming the field. :func:`plan_of` makes the plan of
a specification already loaded in this process.
"""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pfaffian.errors import PfaffianError, ValidationError

if TYPE_CHECKING:
    from pfaffian.experiments.sweep_spec import SweepSpec

__all__ = ["SweepPlan", "plan_file", "plan_of"]


@dataclass(frozen=True)
class SweepPlan:
    """A sweep as the orchestrating process sees it.

    Parameters
    ----------
    name : str
        The sweep's name.
    cases : int
        Its number of cases.
    fingerprint : str
        Hash of its ordered case keys (:attr:`SweepSpec.fingerprint`: the folder's identity).
    base_fingerprint : str
        Hash of the base scenario (the workers' cache key of the model and reference).
    steps : int
        Integration steps of one case (duration over time step; sizes the batches).
    batch_size : int or None
        The specification's ``batch_size``.
    meta : dict
        :meth:`SweepSpec.to_dict` (JSON-compatible; written to ``sweep.json``).
    payload : bytes
        The pickled specification, without cached values (for the workers).
    """

    name: str
    cases: int
    fingerprint: str
    base_fingerprint: str
    steps: int
    batch_size: int | None
    meta: dict[str, Any]
    payload: bytes


def plan_of(spec: SweepSpec) -> SweepPlan:
    """The plan of a loaded specification.

    Parameters
    ----------
    spec : SweepSpec
        The specification.

    Returns
    -------
    SweepPlan
        Its plan (computes the fingerprint: one pass over the cases).
    """
    simulation = spec.base.values["simulation"]
    fresh = replace(spec)  # the same fields, without the cached cases, points and draws
    return SweepPlan(
        name=spec.name,
        cases=spec.case_count,
        fingerprint=spec.fingerprint,
        base_fingerprint=spec.base_fingerprint,
        steps=round(simulation["duration_s"] / simulation["dt_s"]),
        batch_size=spec.batch_size,
        meta=spec.to_dict(),
        payload=pickle.dumps(fresh, protocol=pickle.HIGHEST_PROTOCOL),
    )


def plan_file(path: str | os.PathLike[str]) -> SweepPlan:
    """The plan of a specification file, validated in a child process.

    The child sees this process's environment, working folder and module search path (so a
    ``model = "module:attribute"`` vehicle resolves the same way).

    Parameters
    ----------
    path : path-like
        The TOML file.

    Returns
    -------
    SweepPlan
        Its plan.

    Raises
    ------
    ValidationError
        For a bad specification (as :func:`~pfaffian.experiments.sweep_spec.load_sweep_spec`).
    PfaffianError
        If the child fails otherwise (its last line of error output is given).
    """
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if p)
    done = subprocess.run(
        [sys.executable, "-m", "pfaffian.experiments.sweep_plan", os.fspath(path)],
        capture_output=True,
        env=env,
        check=False,
    )
    if done.returncode == -2 or done.returncode == 130:  # Ctrl-C reached the child too
        raise KeyboardInterrupt
    try:
        answer = pickle.loads(done.stdout) if done.returncode == 0 else None
    except Exception:
        answer = None
    if not isinstance(answer, dict):
        lines = done.stderr.decode(errors="replace").strip().splitlines()
        detail = lines[-1] if lines else f"exit status {done.returncode}"
        raise PfaffianError(f"cannot read the sweep specification {path}: {detail}")
    if "error" in answer:
        raise ValidationError(*answer["error"])
    return SweepPlan(**answer["plan"])


def _main(argv: list[str]) -> int:
    """The child of :func:`plan_file`: the plan (or the error) pickled on stdout."""
    from pfaffian.experiments.sweep_spec import load_sweep_spec

    try:
        answer: dict[str, Any] = {"plan": asdict(plan_of(load_sweep_spec(Path(argv[0]))))}
    except ValidationError as error:
        answer = {"error": (error.field, error.message, error.allowed)}
    sys.stdout.buffer.write(pickle.dumps(answer, protocol=pickle.HIGHEST_PROTOCOL))
    sys.stdout.flush()
    return 0


if __name__ == "__main__":  # pragma: no cover - run by plan_file in a child process
    sys.exit(_main(sys.argv[1:]))
