"""The Whipple bicycle benchmark: eigenvalues of the upright steady motion from the nonlinear model.

Meijaard, Papadopoulos, Ruina & Schwab (2007), Proc. R. Soc. A 463:1955–1982, publish for the
benchmark bicycle of their Table 1 the eigenvalues of the lean and steer motion at forward
speeds 0–10 m/s (Table 2) and the speeds where the weave mode becomes stable (v_w) and the
capsize mode unstable (v_c). Here the same numbers are computed from the *nonlinear*
description :func:`pfaffian.models.whipple.whipple_system` through the core: the pitch is an
implicit holonomic coordinate (Newton + implicit function theorem,
:class:`~pfaffian.mechanics.implicit.ImplicitReduction`), the quasi-velocities are the lean,
steer and rear-wheel rates, and the model is linearized by the complex step about upright
running at speed v (:func:`~pfaffian.analysis.linearization.linearize`), keeping lean, steer
and their rates (the position, yaw and wheel angles are ignorable and the speed is
conserved to first order).
"""

from __future__ import annotations

import hashlib
import inspect
import sys
from collections.abc import Callable
from functools import cache, cached_property
from pathlib import Path

import numpy as np
import sympy as sp
from scipy.optimize import brentq

from pfaffian.analysis.linearization import Linearization, linearize
from pfaffian.errors import ValidationError
from pfaffian.mechanics.implicit import ImplicitReduction
from pfaffian.mechanics.snapshot import cached_reduction
from pfaffian.models import rigid_bodies
from pfaffian.models import whipple as models_whipple
from pfaffian.models.whipple import BENCHMARK_PARAMETERS, front_contact_height, whipple_system

#: Table 2 of Meijaard et al. (2007): eigenvalues (1/s) of the benchmark bicycle at v (m/s).
TABLE_2: dict[float, tuple[complex, ...]] = {
    0.0: (-5.53094371765393, -3.13164324790656, 3.13164324790656, 5.53094371765393),
    1.0: (-7.11008014637442, -3.13423125066578, 3.52696170990070 - 0.80774027519930j,
          3.52696170990070 + 0.80774027519930j),
    2.0: (-8.67387984831735, -3.07158645641514, 2.68234517512745 - 1.68066296590675j,
          2.68234517512745 + 1.68066296590675j),
    3.0: (-10.35101467245920, -2.63366137253667, 1.70675605663975 - 2.31582447384325j,
          1.70675605663975 + 2.31582447384325j),
    4.0: (-12.15861426576450, -1.42944427361326, 0.41325331521125 - 3.07910818603206j,
          0.41325331521125 + 3.07910818603206j),
    5.0: (-14.07838969279820, -0.32286642900409, -0.77534188219585 - 4.46486771378823j,
          -0.77534188219585 + 4.46486771378823j),
    6.0: (-16.08537123098030, -1.52644486584142 - 5.87673060598709j,
          -1.52644486584142 + 5.87673060598709j, -0.00406690076970),
    7.0: (-18.15788466125262, -2.13875644258362 - 7.19525913329805j,
          -2.13875644258362 + 7.19525913329805j, 0.10268170574766),
    8.0: (-20.27940894394569, -2.69348683581097 - 8.46037971396931j,
          -2.69348683581097 + 8.46037971396931j, 0.14327879765713),
    9.0: (-22.43788559040858, -3.21675402252485 - 9.69377351531791j,
          -3.21675402252485 + 9.69377351531791j, 0.15790184030917),
    10.0: (-24.62459635017404, -3.72016840437287 - 10.90681139476287j,
           -3.72016840437287 + 10.90681139476287j, 0.16105338653172),
}  # fmt: skip
#: Sec. 5.3 of the paper: the printed coefficients of the linear model
#: M q̈ + v C1 q̇ + (g K0 + v² K2) q = f, q = [φ, δ] in Meijaard's axes (steer axis down).
PRINTED_M = np.array([[80.81722, 2.31941332208709], [2.31941332208709, 0.29784188199686]])
PRINTED_C1 = np.array([[0.0, 33.86641391492494], [-0.85035641456978, 1.68540397397560]])
PRINTED_K0 = np.array([[-80.95, -2.59951685249872], [-2.59951685249872, -0.80329488458618]])
PRINTED_K2 = np.array([[0.0, 76.59734589573222], [0.0, 2.65431523794604]])
#: Table 2: speed (m/s) at which the weave mode becomes stable.
WEAVE_SPEED = 4.29238253634111
#: Table 2: speed (m/s) at which the capsize mode becomes unstable.
CAPSIZE_SPEED = 6.02426201538837
#: Lean, steer and their rates: the states of the published linear model.
LEAN_AND_STEER = ("phi", "delta", "phi_dot", "delta_dot")
#: Speeds at which the mode boundaries are bracketed (m/s).
SCAN_SPEEDS = np.arange(0.5, 10.01, 0.5)


def printed_state_matrix(speed: float, g: float = 9.81) -> np.ndarray:
    """State matrix of the printed linear model at ``speed`` (m/s), states [φ, δ, φ̇, δ̇].

    Parameters
    ----------
    speed : float
        Forward speed, m/s.
    g : float, optional
        Gravity, m/s².

    Returns
    -------
    numpy.ndarray
        4×4 matrix in Meijaard's sign convention.
    """
    inverse = np.linalg.inv(PRINTED_M)
    stiffness = g * PRINTED_K0 + speed**2 * PRINTED_K2
    return np.block(
        [[np.zeros((2, 2)), np.eye(2)], [-inverse @ stiffness, -inverse @ (speed * PRINTED_C1)]]
    )


def match_eigenvalues(computed: np.ndarray, published: np.ndarray) -> float:
    """Largest |λ_computed − λ_published| over the best pairing (greedy nearest, 1/s).

    Parameters
    ----------
    computed, published : numpy.ndarray
        Eigenvalues of the same size.

    Returns
    -------
    float
        The largest distance of the pairing.
    """
    remaining = list(np.asarray(computed, dtype=complex))
    worst = 0.0
    for value in np.asarray(published, dtype=complex):
        k = int(np.argmin([abs(value - c) for c in remaining]))
        worst = max(worst, abs(value - remaining.pop(k)))
    return worst


class WhippleBenchmark:
    """The benchmark bicycle, reduced once; linearizations at any forward speed.

    Parameters
    ----------
    parameters : Mapping[str, float], optional
        Overrides of Table 1 (:data:`pfaffian.models.whipple.BENCHMARK_PARAMETERS`).
    """

    def __init__(self, parameters: dict[str, float] | None = None) -> None:
        self.parameters = {**BENCHMARK_PARAMETERS, **dict(parameters or {})}
        overrides = dict(parameters or {})

        def build() -> ImplicitReduction:
            system = whipple_system(overrides)
            coordinates = {str(q): q for q in system.coordinates}
            velocities = {str(v): v for v in system.velocities}
            return ImplicitReduction(
                system,
                holonomic=[front_contact_height()],
                dependent=[coordinates["theta"]],
                quasi_velocities=[velocities[k] for k in ("phi_dot", "delta_dot", "theta_R_dot")],
            )

        # a second process restores the reduction from the kernel cache: keyed by the code
        # that builds the description and by the parameters
        self.reduction = cached_reduction(
            (_construction_code(), sorted(self.parameters.items()), sp.__version__), build
        )

    def upright(self, speed: float) -> np.ndarray:
        """The state of upright straight running.

        Parameters
        ----------
        speed : float
            Forward speed v, m/s.

        Returns
        -------
        numpy.ndarray
            x = [q, η] with the rear wheel rate v / r_R (rad/s), zeros elsewhere.
        """
        x0 = np.zeros(len(self.reduction.state))
        x0[-1] = speed / self.parameters["r_R"]  # rear wheel rate, rad/s
        return x0

    def linearization(self, speed: float) -> Linearization:
        """Lean-and-steer linearization about upright running.

        Parameters
        ----------
        speed : float
            Forward speed v, m/s.

        Returns
        -------
        Linearization
            A, B over [φ, δ, φ̇, δ̇].

        Raises
        ------
        ValidationError
            If the speed is not a finite number (field ``speeds``).
        """
        if not np.isfinite(speed):
            raise ValidationError("speeds", f"contains {speed}", "finite speeds, m/s")
        return linearize(self.reduction, list(self.upright(speed)), keep=LEAN_AND_STEER)

    def eigenvalues(self, speed: float) -> np.ndarray:
        """The four lean-and-steer eigenvalues (1/s).

        Parameters
        ----------
        speed : float
            Forward speed v, m/s.

        Returns
        -------
        numpy.ndarray
            Sorted by real part.
        """
        return self.linearization(speed).eigenvalues()

    @cached_property
    def weave_speed(self) -> float:
        """v_w: the speed (m/s) at which the weave pair crosses into the left half-plane."""
        return weave_speed(self.eigenvalues)

    @cached_property
    def capsize_speed(self) -> float:
        """v_c: the speed (m/s) at which the capsize eigenvalue crosses zero."""
        return capsize_speed(self.eigenvalues)


Eigenvalues = Callable[[float], np.ndarray]


def _weave_real(eigenvalues: Eigenvalues, speed: float) -> float:
    """Real part of the oscillatory pair (NaN below the bifurcation speed)."""
    values = eigenvalues(speed)
    pair = values.real[np.abs(values.imag) > 1e-9]
    return float(np.max(pair)) if pair.size else np.nan


def _capsize_real(eigenvalues: Eigenvalues, speed: float) -> float:
    """The capsize eigenvalue: the larger of the two real ones beside the weave pair."""
    values = eigenvalues(speed)
    real = values.real[np.abs(values.imag) <= 1e-9]
    return float(np.max(real)) if real.size == 2 else np.nan


def _crossing(function: Callable[[float], float]) -> float:
    values = [function(v) for v in SCAN_SPEEDS]
    for k in range(len(SCAN_SPEEDS) - 1):
        a, b = values[k], values[k + 1]
        if np.isfinite(a) and np.isfinite(b) and a * b < 0:
            return float(
                brentq(function, SCAN_SPEEDS[k], SCAN_SPEEDS[k + 1], xtol=1e-14, rtol=1e-15)
            )
    raise ValidationError("whipple", "no crossing of the imaginary axis in 0.5–10 m/s")


def weave_speed(eigenvalues: Eigenvalues) -> float:
    """v_w of any bicycle model: where the weave pair crosses the imaginary axis.

    Bracketed on the 0.5 m/s grid :data:`SCAN_SPEEDS`, then Brent's method.

    Parameters
    ----------
    eigenvalues : callable
        Speed (m/s) → the four lean-and-steer eigenvalues (1/s).

    Returns
    -------
    float
        The speed, m/s.
    """
    return _crossing(lambda v: _weave_real(eigenvalues, v))


def capsize_speed(eigenvalues: Eigenvalues) -> float:
    """v_c of any bicycle model: where the capsize eigenvalue crosses zero.

    Parameters
    ----------
    eigenvalues : callable
        Speed (m/s) → the four lean-and-steer eigenvalues (1/s).

    Returns
    -------
    float
        The speed, m/s.
    """
    return _crossing(lambda v: _capsize_real(eigenvalues, v))


def _construction_code() -> str:
    """SHA-256 of the modules that build the bicycle's description and its reduction."""
    digest = hashlib.sha256()
    for module in (models_whipple, rigid_bodies, sys.modules[__name__]):
        digest.update(Path(inspect.getfile(module)).read_bytes())
    return digest.hexdigest()


@cache
def benchmark_bicycle() -> WhippleBenchmark:
    """The Table 1 bicycle, built once per process and restored from the disk cache afterwards."""
    return WhippleBenchmark()
