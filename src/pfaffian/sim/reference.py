"""Reference trajectories: quasi-velocity commands, the desired state and output.

The paper generates its reference from commands for the quasi-velocities (Remark 13): the
desired configuration follows the nominal kinematics q̇_d = N(q_d) η_d(t) from q_d(0), and the
desired output and its derivatives follow from the model:

    y_d = h(q_d),  ẏ_d = F(q_d) η_d,  ÿ_d = w(q_d, η_d) + F(q_d) η̇_d      (eqs 20–24)

The command laws are plain functions of t (evaluated, never integrated). The desired
configuration is integrated once, with RK4 on a grid twice as fine as the simulation step, and
stored in a :class:`ReferenceTable`; simulations look samples up by index (Euler uses every
second sample, RK4 also the midpoints), so the reference cannot drift and both simulation
paths see bit-identical references.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

import pfaffian.checks as checks
from pfaffian.errors import ValidationError
from pfaffian.mechanics.numeric import NumericModel


def smoothstep(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Quintic smooth step S(x) = 10x³ − 15x⁴ + 6x⁵ on [0, 1], and its two derivatives.

    S is 0 for x ≤ 0 and 1 for x ≥ 1, with zero first and second derivatives at both ends, so
    a steering command built from it has continuous angle, rate and acceleration.

    Parameters
    ----------
    x : numpy.ndarray
        Argument (clipped to [0, 1]).

    Returns
    -------
    tuple of numpy.ndarray
        (S, S′, S″).
    """
    x = np.clip(np.asarray(x, dtype=float), 0.0, 1.0)
    at_end = x >= 1.0
    inside = ~(at_end | ((x == 0.0) & ~np.signbit(x)))  # all but exactly +0 and 1 (−0 too)
    if inside.all():
        return _smoothstep_polynomials(x)
    # outside the step (most samples of a long run) S and its derivatives are their values
    # at 0 or 1, by the same formulas: evaluated on the samples inside only, and the same
    # numbers as evaluating them everywhere
    ends = _smoothstep_polynomials(np.array([0.0, 1.0]))
    out = [np.where(at_end, float(end[1]), float(end[0])) for end in ends]
    if inside.any():
        for part, values in zip(out, _smoothstep_polynomials(x[inside]), strict=True):
            part[inside] = values
    return out[0], out[1], out[2]


def _smoothstep_polynomials(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """S, S′, S″ of :func:`smoothstep` at x in [0, 1]."""
    value = x**3 * (10 - 15 * x + 6 * x**2)
    slope = 30 * x**2 * (1 - x) ** 2
    curvature = 60 * x * (1 - x) * (1 - 2 * x)
    return value, slope, curvature


@dataclass(frozen=True)
class FigureEightCommand:
    """Commands for a car-like η = [wheel spin rate, steering rate]: accelerate, steer twice.

    This is the shape of the paper's commands (Sec. V-A, Fig. 3, Remark 13). The wheel's
    rolling speed R_w η₁ ramps at ``acceleration_mps2`` until ``acceleration_time_s`` and then
    stays constant. The steering angle (whose rate is η₂) moves smoothly (quintic step of
    duration ``ramp_s``) to ``first_steer_rad`` at ``first_steer_time_s`` and to
    ``second_steer_rad`` at ``second_steer_time_s``. The paper gives no steering values;
    :func:`pfaffian.experiments.paper.figure_eight_steering` derives them from its statements.

    Parameters
    ----------
    wheel_radius_m : float
        R_w, m (to convert the rolling speed into ψ̇_p).
    acceleration_mps2 : float
        Forward acceleration of the port front wheel, m/s² (paper: 0.18).
    acceleration_time_s : float
        Duration of the acceleration, s (paper: 100).
    first_steer_time_s : float
        Start of the first steering maneuver, s (paper: 10).
    first_steer_rad : float
        δ_p after it, rad.
    second_steer_time_s : float
        Start of the second maneuver, s (paper: 40).
    second_steer_rad : float
        δ_p after it, rad (opposite sign, larger magnitude).
    ramp_s : float
        Duration of each steering transition, s.
    """

    wheel_radius_m: float
    acceleration_mps2: float = 0.18
    acceleration_time_s: float = 100.0
    first_steer_time_s: float = 10.0
    first_steer_rad: float = 0.0
    second_steer_time_s: float = 40.0
    second_steer_rad: float = 0.0
    ramp_s: float = 2.0

    def __post_init__(self) -> None:
        for name in (
            "wheel_radius_m", "acceleration_mps2", "acceleration_time_s", "first_steer_time_s",
            "first_steer_rad", "second_steer_time_s", "second_steer_rad", "ramp_s",
        ):  # fmt: skip
            checks.number(getattr(self, name), f"reference.{name}", "a finite number")
        for name in ("wheel_radius_m", "acceleration_time_s", "ramp_s"):
            value = getattr(self, name)
            if value <= 0:
                raise ValidationError(f"reference.{name}", f"is {value}", "> 0")
        for name in ("first_steer_rad", "second_steer_rad"):
            value = getattr(self, name)
            if not math.isfinite(value) or abs(value) >= math.pi / 2:
                raise ValidationError(f"reference.{name}", f"is {value}", "|δ| < π/2 rad")
        if not 0 <= self.first_steer_time_s < self.second_steer_time_s:
            raise ValidationError(
                "reference.second_steer_time_s",
                f"is {self.second_steer_time_s} with the first at {self.first_steer_time_s}",
                "0 ≤ first_steer_time_s < second_steer_time_s",
            )

    def steering(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """δ_p,d(t) and its first two derivatives.

        Parameters
        ----------
        t : numpy.ndarray
            Times, s.

        Returns
        -------
        tuple of numpy.ndarray
            (δ, δ̇, δ̈) in rad, rad/s, rad/s².
        """
        t = np.asarray(t, dtype=float)
        angle = np.zeros_like(t)
        rate = np.zeros_like(t)
        accel = np.zeros_like(t)
        steps = (
            (self.first_steer_time_s, self.first_steer_rad),
            (self.second_steer_time_s, self.second_steer_rad - self.first_steer_rad),
        )
        for start, change in steps:
            value, slope, curvature = smoothstep((t - start) / self.ramp_s)
            angle += change * value
            rate += change * slope / self.ramp_s
            accel += change * curvature / self.ramp_s**2
        return angle, rate, accel

    def eta(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Commanded quasi-velocities η_d = [ψ̇_p, δ̇_p] and their rates.

        Parameters
        ----------
        t : numpy.ndarray
            Times, s.

        Returns
        -------
        tuple of numpy.ndarray
            (η_d, η̇_d), each of shape ``(len(t), 2)``.
        """
        t = np.asarray(t, dtype=float)
        a, T, R = self.acceleration_mps2, self.acceleration_time_s, self.wheel_radius_m
        spin = a * np.minimum(t, T) / R
        spin_rate = np.where(t < T, a / R, 0.0)
        _, steer_rate, steer_accel = self.steering(t)
        return np.column_stack([spin, steer_rate]), np.column_stack([spin_rate, steer_accel])


@dataclass(frozen=True)
class ReferenceTable:
    """Desired state and output sampled on a uniform grid (spacing half the simulation step).

    Parameters
    ----------
    spacing_s : float
        Grid spacing h, s; sample j is at t = j·h.
    q : numpy.ndarray
        Desired restricted coordinates, ``(samples, n)``.
    eta : numpy.ndarray
        Commanded quasi-velocities, ``(samples, n − m)``.
    y : numpy.ndarray
        Desired output y_d, ``(samples, b)``.
    y_dot : numpy.ndarray
        ẏ_d, ``(samples, b)``.
    y_ddot : numpy.ndarray
        ÿ_d, ``(samples, b)``.
    """

    spacing_s: float
    q: np.ndarray
    eta: np.ndarray
    y: np.ndarray
    y_dot: np.ndarray
    y_ddot: np.ndarray

    @property
    def samples(self) -> int:
        """Number of samples."""
        return int(self.q.shape[0])

    @property
    def time(self) -> np.ndarray:
        """Sample times, s."""
        return np.arange(self.samples) * self.spacing_s

    def at(self, index: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(y_d, ẏ_d, ÿ_d) at a sample index.

        Parameters
        ----------
        index : int
            Sample index (t = index · spacing_s).

        Returns
        -------
        tuple of numpy.ndarray
            The output reference at that sample.
        """
        return self.y[index], self.y_dot[index], self.y_ddot[index]

    def window(self, first: int, last: int, stride: int = 1) -> ReferenceTable:
        """Samples ``first, first + stride, …, last`` (views for stride 1, else copies).

        Parameters
        ----------
        first, last : int
            Sample indices (inclusive).
        stride : int, optional
            Every ``stride``-th sample (the result's spacing is ``stride · spacing_s``).

        Returns
        -------
        ReferenceTable
            C-contiguous arrays (what the compiled loop reads).
        """
        rows = slice(first, last + 1, stride)
        pick = (lambda a: a[rows]) if stride == 1 else (lambda a: np.ascontiguousarray(a[rows]))
        return ReferenceTable(
            self.spacing_s * stride,
            pick(self.q), pick(self.eta), pick(self.y), pick(self.y_dot), pick(self.y_ddot),
        )  # fmt: skip

    def table(self) -> ReferenceTable:
        """The whole table (itself), as for the other reference sources.

        Returns
        -------
        ReferenceTable
            ``self``.
        """
        return self


class ReferenceSource(Protocol):
    """A reference produced window by window (what a streamed run reads, in order).

    ``spacing_s`` is the grid spacing h = dt/2 and ``samples`` the number of samples
    (2·steps + 1); ``window(first, last, stride)`` returns samples ``first … last``
    (inclusive) every ``stride``, as a :class:`ReferenceTable`. A :class:`ReferenceTable`
    is one; :class:`CommandReference` and :class:`pfaffian.sim.paths.PathReference` produce
    their windows on demand, so a run of any length holds one window at a time.

    Parameters
    ----------
    *args, **kwargs
        None: a protocol, not instantiated.
    """

    @property
    def spacing_s(self) -> float:
        """Grid spacing, s."""
        ...

    @property
    def samples(self) -> int:
        """Number of samples."""
        ...

    def window(self, first: int, last: int, stride: int = 1) -> ReferenceTable:
        """Samples ``first … last`` every ``stride``.

        Parameters
        ----------
        first, last : int
            Sample indices, inclusive.
        stride : int, optional
            Every ``stride``-th sample.

        Returns
        -------
        ReferenceTable
            The window.
        """
        ...

    def table(self) -> ReferenceTable:
        """All samples as one table."""
        ...


#: Samples integrated at most at once when a source skips ahead to a later window.
SKIP_SAMPLES = 1 << 16


@dataclass
class SequentialIntegration:
    """The integrated state of a :class:`ReferenceSource` between its windows.

    The desired configuration is integrated on the grid from q_d(0); a source keeps the
    sample it reached and its q_d, so consecutive windows continue the integration exactly
    as one pass over the whole horizon would (the same operations on the same numbers).

    Parameters
    ----------
    q0 : numpy.ndarray
        q_d(0).
    reached : int, optional
        The sample the integration has reached (its q_d is ``q``).
    """

    q0: np.ndarray
    reached: int = 0
    q: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        self.q = np.array(self.q0, dtype=float)

    def start(self, first: int, advance: Any) -> np.ndarray:
        """q_d at sample ``first``, integrating forward to it if needed.

        Parameters
        ----------
        first : int
            The sample wanted.
        advance : callable
            ``advance(first, last, q)`` integrates from ``q`` at ``first`` to ``last``
            (and calls :meth:`done`).

        Returns
        -------
        numpy.ndarray
            q_d at ``first``.
        """
        if first < self.reached:
            self.reached, self.q = 0, np.array(self.q0, dtype=float)
        while self.reached < first:
            last = min(first, self.reached + SKIP_SAMPLES)
            advance(self.reached, last, self.q)
        return self.q

    def done(self, last: int, q_last: np.ndarray) -> None:
        """Record that the integration reached a sample.

        Parameters
        ----------
        last : int
            The sample.
        q_last : numpy.ndarray
            q_d there.
        """
        self.reached, self.q = last, np.array(q_last, dtype=float)


class WindowedReference:
    """What the integrated reference sources share: windows in order, the whole table once.

    Subclasses are dataclasses with ``model``, ``q0``, ``dt_s``, ``steps``, a
    :class:`SequentialIntegration` ``state`` and a ``cached`` table, and implement
    ``_produce(first, last, q_first, stride)``.
    """

    dt_s: float
    steps: int
    state: SequentialIntegration
    cached: ReferenceTable | None

    @property
    def spacing_s(self) -> float:
        """Grid spacing h = dt/2, s."""
        return self.dt_s / 2

    @property
    def samples(self) -> int:
        """2·steps + 1."""
        return 2 * self.steps + 1

    def table(self) -> ReferenceTable:
        """The whole reference as one table (computed once; later windows are its slices).

        Returns
        -------
        ReferenceTable
            2·steps + 1 samples.
        """
        if self.cached is None:
            self.cached = self.window(0, 2 * self.steps)
        return self.cached

    def window(self, first: int, last: int, stride: int = 1) -> ReferenceTable:
        """Samples ``first … last`` every ``stride`` (in order: the integration continues).

        Parameters
        ----------
        first, last : int
            Sample indices, inclusive.
        stride : int, optional
            Every ``stride``-th sample.

        Returns
        -------
        ReferenceTable
            The window.
        """
        if self.cached is not None:
            return self.cached.window(first, last, stride)
        q_first = self.state.start(first, lambda a, b, q: self._produce(a, b, q, 1))
        return self._produce(first, last, q_first, stride)

    def _produce(self, first: int, last: int, q_first: np.ndarray, stride: int) -> ReferenceTable:
        raise NotImplementedError


@dataclass
class CommandReference(WindowedReference):
    """The reference of quasi-velocity commands, window by window (see :func:`reference_table`).

    Parameters
    ----------
    model : NumericModel
        Nominal model with an output.
    command : FigureEightCommand
        Quasi-velocity commands (any object with an ``eta(t)`` method of the same form).
    q0 : numpy.ndarray
        q_d(0).
    dt_s : float
        Simulation step, s.
    steps : int
        Number of simulation steps.
    """

    model: NumericModel
    command: Any
    q0: np.ndarray
    dt_s: float
    steps: int
    state: SequentialIntegration = field(init=False)
    cached: ReferenceTable | None = field(init=False, default=None)

    def __post_init__(self) -> None:
        check_grid(self.dt_s, self.steps)
        self.state = SequentialIntegration(np.asarray(self.q0, dtype=float))

    def _produce(self, first: int, last: int, q_first: np.ndarray, stride: int) -> ReferenceTable:
        """Samples first … last: RK4 at h for q_d with the commands at its stages, the
        output and its derivatives from the model (eqs 20–24) at every ``stride``-th."""
        h = self.spacing_s
        times = np.arange(first, last + 1) * h
        eta, eta_dot = self.command.eta(times)
        eta_mid, _ = self.command.eta(times[:-1] + h / 2)
        q = np.empty((times.size, self.model.n))
        self.model.module.kinematics_rk4(q_first, eta, eta_mid, h, q)
        self.state.done(last, q[-1])
        if stride != 1:
            q, eta, eta_dot = (np.ascontiguousarray(a[::stride]) for a in (q, eta, eta_dot))
        y = np.empty((q.shape[0], self.model.n_eta))
        y_dot = np.empty_like(y)
        y_ddot = np.empty_like(y)
        self.model.module.output_table(q, eta, eta_dot, y, y_dot, y_ddot)
        return ReferenceTable(h * stride, q, eta, y, y_dot, y_ddot)


def reference_table(
    model: NumericModel,
    command: FigureEightCommand,
    q0: np.ndarray,
    dt_s: float,
    steps: int,
) -> ReferenceTable:
    """Integrate the nominal kinematics under the commands and tabulate the reference.

    RK4 with step h = dt_s/2 (so that the table holds every Euler sample and every RK4
    midpoint); the commands are evaluated exactly at the RK4 stages.

    Parameters
    ----------
    model : NumericModel
        Nominal model with an output.
    command : FigureEightCommand
        Quasi-velocity commands (any object with an ``eta(t)`` method of the same form).
    q0 : numpy.ndarray
        Desired initial restricted coordinates q_d(0).
    dt_s : float
        Simulation step, s.
    steps : int
        Number of simulation steps (the table covers ``steps · dt_s`` seconds).

    Returns
    -------
    ReferenceTable
        2·steps + 1 samples.
    """
    return CommandReference(model, command, q0, dt_s, steps).window(0, 2 * steps)


def sample_grid(dt_s: float, steps: int) -> tuple[float, np.ndarray, np.ndarray]:
    """The grid of every reference table: spacing h = dt/2, samples and RK4 midpoints.

    Parameters
    ----------
    dt_s : float
        Simulation step, s.
    steps : int
        Number of simulation steps.

    Returns
    -------
    tuple
        (h in s, the 2·steps + 1 sample times, the 2·steps midpoints between them).

    Raises
    ------
    ValidationError
        For a step that is not positive and finite, or fewer than one step.
    """
    check_grid(dt_s, steps)
    h = dt_s / 2
    times = np.arange(2 * steps + 1) * h
    return h, times, times[:-1] + h / 2


def check_grid(dt_s: float, steps: int) -> None:
    """Check a step and a number of steps (without making the grid of :func:`sample_grid`).

    Parameters
    ----------
    dt_s : float
        Simulation step, s.
    steps : int
        Number of simulation steps.

    Raises
    ------
    ValidationError
        For a step that is not positive and finite, or fewer than one step.
    """
    if not (math.isfinite(dt_s) and dt_s > 0):
        raise ValidationError("simulation.dt_s", f"is {dt_s}", "> 0 s")
    if steps < 1:
        raise ValidationError("simulation.steps", f"is {steps}", "≥ 1")
