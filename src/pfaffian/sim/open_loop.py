"""Open-loop simulation: a plant driven by an input law τ(t, q, η), or by nothing.

The same integrators and result type as the closed loop (:mod:`pfaffian.sim.simulate`):
explicit Euler or classical RK4 at a fixed step, logged into a
:class:`~pfaffian.sim.result.SimulationResult` with the families ``q``, ``eta``, ``q_full`` and
``tau``, so the writers (netCDF, CSV) apply unchanged.

A plant is a :class:`~pfaffian.sim.plant.NominalPlant` (or uncertain plant) over a compiled
model, or a numerically reduced model such as
:class:`~pfaffian.mechanics.implicit.ImplicitReduction` (which has ``rates(x, tau)``).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from pfaffian.errors import ValidationError
from pfaffian.mechanics.implicit import ImplicitReduction
from pfaffian.sim.plant import NominalPlant
from pfaffian.sim.result import SimulationResult, stack_logs
from pfaffian.sim.simulate import Settings, SimulationDivergedError, component_names

#: An input law τ(t, q, η) → inputs (N·m or N).
InputLaw = Callable[[float, np.ndarray, np.ndarray], np.ndarray]


class PlantDynamics:
    """(t, x, τ) → ẋ, the component names and ι_Q of a plant of either kind.

    Parameters
    ----------
    plant : NominalPlant or ImplicitReduction
        The dynamics.

    Raises
    ------
    ValidationError
        For another type (field ``plant``).
    """

    def __init__(self, plant: NominalPlant | ImplicitReduction) -> None:
        self.derivative: Callable[[float, np.ndarray, np.ndarray], np.ndarray]
        self.full: Callable[[np.ndarray], np.ndarray]
        if isinstance(plant, ImplicitReduction):
            reduction = plant

            def derivative(t: float, x: np.ndarray, tau: np.ndarray) -> np.ndarray:
                return reduction.rates(x, tau)

            self.derivative = derivative
            self.full = plant.full_coordinates
            self.names = {
                "coordinate": plant.coordinate_names,
                "full_coordinate": plant.full_coordinate_names,
                "quasi_velocity": plant.quasi_velocity_names,
                "input": plant.input_names,
            }
            self.n, self.s = plant.n, plant.n_inputs
        elif isinstance(plant, NominalPlant):
            model = plant.model
            self.derivative = plant.derivative
            self.full = model.full_coordinates
            self.names = {k: v for k, v in component_names(model).items() if k != "output"}
            self.n, self.s = model.n, model.n_inputs
        else:
            raise ValidationError(
                "plant", f"is {type(plant).__name__}", "a NominalPlant or an ImplicitReduction"
            )


def simulate_open_loop(
    plant: NominalPlant | ImplicitReduction,
    q0: np.ndarray,
    eta0: np.ndarray,
    settings: Settings,
    input_law: InputLaw | None = None,
) -> SimulationResult:
    """Integrate the plant from (q₀, η₀) with τ = input_law(t, q, η), or τ = 0.

    Parameters
    ----------
    plant : NominalPlant or ImplicitReduction
        The dynamics.
    q0 : numpy.ndarray
        Initial restricted coordinates q (m, rad).
    eta0 : numpy.ndarray
        Initial quasi-velocities η (model units).
    settings : Settings
        Step (s), number of steps, ``"euler"`` or ``"rk4"``, logging interval.
    input_law : callable, optional
        τ(t, q, η) with s entries; omitted for a passive run (τ = 0).

    Returns
    -------
    SimulationResult
        Logged ``q``, ``eta``, ``q_full`` (ι_Q(q)) and ``tau``; attribute
        ``engine = "open_loop"``.

    Raises
    ------
    ValidationError
        Initial state of the wrong size or not finite (``q0``, ``eta0``); an input law that
        returns the wrong number of inputs (``input_law``); an unknown plant type.
    SimulationDivergedError
        If the state or the inputs become non-finite.
    """
    dynamics = PlantDynamics(plant)
    n, s = dynamics.n, dynamics.s
    eta_size = len(dynamics.names["quasi_velocity"])
    for field, value, size in (("q0", q0, n), ("eta0", eta0, eta_size)):
        array = np.asarray(value, dtype=float)
        if array.shape != (size,) or not np.all(np.isfinite(array)):
            raise ValidationError(field, f"has shape {array.shape}", f"{size} finite numbers")
    x = np.concatenate([np.asarray(q0, dtype=float), np.asarray(eta0, dtype=float)])

    def inputs(t: float, state: np.ndarray) -> np.ndarray:
        if input_law is None:
            return np.zeros(s)
        tau = np.asarray(input_law(t, state[:n], state[n:]), dtype=float)
        if tau.shape != (s,):
            raise ValidationError("input_law", f"returned shape {tau.shape}", f"({s},)")
        if not np.all(np.isfinite(tau)):
            raise SimulationDivergedError(t, "the input law returned a non-finite value")
        return tau

    def rate(t: float, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        tau = inputs(t, state)
        return np.asarray(dynamics.derivative(t, state, tau)), tau

    dt = settings.dt_s
    logs: list[dict[str, np.ndarray]] = []
    times: list[float] = []
    for k in range(settings.steps + 1):
        t = k * dt
        dx, tau = rate(t, x)
        if k % settings.log_every == 0:
            q_full = dynamics.full(x[:n])
            times.append(t)
            logs.append({"q": x[:n].copy(), "eta": x[n:].copy(), "q_full": q_full, "tau": tau})
        if k == settings.steps:
            break
        if settings.integrator == "euler":
            x = x + dt * dx
        else:
            k2, _ = rate(t + dt / 2, x + dt / 2 * dx)
            k3, _ = rate(t + dt / 2, x + dt / 2 * k2)
            k4, _ = rate(t + dt, x + dt * k3)
            x = x + dt / 6 * (dx + 2 * k2 + 2 * k3 + k4)
        if not np.all(np.isfinite(x)):
            raise SimulationDivergedError(t + dt, "non-finite state")
    attributes = {
        "engine": "open_loop",
        "integrator": settings.integrator,
        "dt_s": dt,
        "passive": input_law is None,
    }
    return SimulationResult(np.array(times), stack_logs(logs), dynamics.names, attributes)
