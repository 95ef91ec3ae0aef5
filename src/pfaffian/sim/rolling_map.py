"""The rolling state nearest a measured full state: weighted least squares, compiled.

A plant whose vehicle can leave the constraint manifold Q (the slip plant, an external engine)
shows the controller the nearest rolling state (q, η) of its full state (q̂, q̂̇):

* q minimises ‖W (ι_Q(q) − q̂)‖: Gauss–Newton from the measured restricted coordinates, with
  a forward-difference Jacobian of ι_Q (step h);
* η minimises ‖W (J N(q) η − q̂̇)‖: linear least squares on the velocity columns of J N
  (``full_velocities`` of each unit quasi-velocity).

Each least-squares problem argmin ‖W (A x − b)‖ is solved by the normal equations
(Aᵀ W² A) x = Aᵀ W² b with :func:`~pfaffian.mechanics.solver.solve_in_place` (the project's one
linear solver and its singularity rule), in the one implementation
:func:`pfaffian.sim.plant.weighted_least_squares_into`. The scalar code is the template
``rolling_map.py.tmpl``: :func:`rolling_map_module` loads it on a model's kernels; numba
compiles it once and caches its machine code on disk. The compiled slip loop inlines the same
function (``rolling_state_into``), so its measurement and the reference engine's are one
code. :class:`RollingMap` holds the buffers and calls the kernel once per measurement (the
MuJoCo coordinate map is one, with the wheel spins weighted 10⁻³).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from types import ModuleType

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pfaffian.errors import SingularityError, ValidationError
from pfaffian.mechanics.codegen import fingerprint, load_module, read_template
from pfaffian.mechanics.numeric import NumericModel

FloatArray = NDArray[np.float64]

#: The template's source, without its stub header.
SOURCE = read_template(Path(__file__).with_name("rolling_map.py.tmpl"))

#: Outcomes of the ``rolling_state`` kernel (the template's ``OK, NOT_FINITE, SINGULAR``).
OK, NOT_FINITE, SINGULAR = 0, 1, 2

_ON_MODEL = "from {module} import full_coordinates_into, full_velocities_into, jit, jit_inline\n"
#: The sources the machine code depends on besides the template (numba's cache does not follow
#: calls into other files): part of the generated text, so editing one recompiles.
_FINGERPRINT = (
    "# sources: "
    + fingerprint(
        SOURCE,
        Path(__file__).with_name("plant.py").read_text(),
        (Path(__file__).parents[1] / "mechanics" / "solver.py").read_text(),
    )
    + "\n"
)


def rolling_map_module(module: ModuleType) -> ModuleType:
    """The template loaded on the kernels of a generated model module.

    Parameters
    ----------
    module : types.ModuleType
        A model's generated module (``NumericModel.module``; its backend is kept).

    Returns
    -------
    types.ModuleType
        The loaded template: ``rolling_state`` (an entry point, :func:`rolling_state_kernel`)
        and ``rolling_state_into``, the same function inlined where a compiled caller calls
        it (the compiled slip loop's measurement).
    """
    source = _ON_MODEL.format(module=module.__name__) + _FINGERPRINT + SOURCE
    return load_module(source, module.BACKEND)


def rolling_state_kernel(module: ModuleType) -> Callable[..., int]:
    """The template's ``rolling_state`` on the kernels of a generated model module.

    Parameters
    ----------
    module : types.ModuleType
        The model's generated module, as for :func:`rolling_map_module`.

    Returns
    -------
    callable
        ``rolling_state(q_full, q_full_dot, w, restricted, step, iterations, q, eta,
        columns, jacobian, base, moved, residual, delta, unit, normal, work) -> int``: q, η
        and the velocity columns J N(q) (n̂×b) into ``q``, ``eta``, ``columns``; the rest is
        scratch (``jacobian`` n̂×n, ``base``, ``moved``, ``residual`` n̂, ``delta`` n,
        ``unit`` b, ``normal`` and ``work`` at least max(n, b) square). Returns :data:`OK`,
        :data:`NOT_FINITE` (a non-finite measurement; nothing computed) or :data:`SINGULAR`.
    """
    kernel: Callable[..., int] = rolling_map_module(module).rolling_state
    return kernel


class RollingMap:
    """The rolling state nearest a measured full state (module docstring), in buffers.

    Parameters
    ----------
    model : NumericModel
        The rolling model (``full_coordinates_into`` and ``full_velocities_into`` kernels).
    weights : array_like
        W: one weight per full coordinate, in ``model.full_coordinate_names`` order.
    step : float, optional
        Forward-difference step h of the Jacobian of ι_Q.
    iterations : int, optional
        Gauss–Newton iterations.

    Attributes
    ----------
    q, eta : numpy.ndarray
        The last :meth:`update`'s restricted coordinates and quasi-velocities (overwritten by
        the next one: copy them to keep them).
    columns : numpy.ndarray
        The velocity columns J N at :attr:`q`, shape (n̂, b) (:meth:`velocity_columns`).
    """

    def __init__(
        self, model: NumericModel, weights: ArrayLike, step: float = 1e-7, iterations: int = 1
    ) -> None:
        self.model = model
        full = model.full_coordinate_names
        m, n, b = len(full), model.n, model.n_eta
        self.weights = np.array(weights, dtype=np.float64)
        if self.weights.shape != (m,):
            raise ValidationError("weights", f"has shape {self.weights.shape}", f"({m},)")
        self.step, self.iterations = float(step), int(iterations)
        self._restricted = np.array([full.index(name) for name in model.coordinate_names], np.int64)
        self.q, self.eta, self.columns = np.zeros(n), np.zeros(b), np.zeros((m, b))
        k = max(n, b)
        self._scratch = (
            np.zeros((m, n)), np.zeros(m), np.zeros(m), np.zeros(m), np.zeros(n), np.zeros(b),
            np.zeros((k, k)), np.zeros((k, k)),
        )  # fmt: skip
        self._map = rolling_state_kernel(model.module)

    def update(self, q_full: FloatArray, q_full_dot: FloatArray) -> bool:
        """Map a measured full state into :attr:`q`, :attr:`eta` and :attr:`columns`.

        Parameters
        ----------
        q_full : numpy.ndarray
            Measured full coordinates (float64).
        q_full_dot : numpy.ndarray
            Measured full velocities (float64).

        Returns
        -------
        bool
            ``False`` if the measurement is not finite (nothing is mapped).

        Raises
        ------
        SingularityError
            If a normal matrix of the least squares is singular (rule of
            :mod:`pfaffian.mechanics.solver`).
        """
        outcome = self._map(
            q_full, q_full_dot, self.weights, self._restricted, self.step,
            self.iterations, self.q, self.eta, self.columns, *self._scratch,
        )  # fmt: skip
        if outcome == SINGULAR:
            raise SingularityError(
                "coordinate map", f"normal equations singular at q̂ = {q_full.tolist()}"
            )
        return bool(outcome == OK)

    def reduce(self, q_full: FloatArray, q_full_dot: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(q, η) of a measured full state (new arrays).

        Parameters
        ----------
        q_full : numpy.ndarray
            Measured full coordinates.
        q_full_dot : numpy.ndarray
            Measured full velocities.

        Returns
        -------
        tuple of numpy.ndarray
            (q, η).

        Raises
        ------
        ValidationError
            If the measurement is not finite.
        """
        self._checked(q_full, q_full_dot)
        return self.q.copy(), self.eta.copy()

    def configuration(self, q_full: FloatArray) -> FloatArray:
        """q with ι_Q(q) nearest to a measured q̂.

        Parameters
        ----------
        q_full : numpy.ndarray
            Measured full coordinates.

        Returns
        -------
        numpy.ndarray
            Restricted coordinates.
        """
        self._checked(q_full, np.zeros(len(q_full)))
        return self.q.copy()

    def velocity_columns(self, q: FloatArray) -> FloatArray:
        """q̂̇ per unit of each quasi-velocity at q: the columns of J N.

        Parameters
        ----------
        q : numpy.ndarray
            Restricted coordinates.

        Returns
        -------
        numpy.ndarray
            Shape (n̂, b).
        """
        units = np.eye(self.model.n_eta)
        return np.array([self.model.full_velocities(q, e) for e in units]).T

    def _checked(self, q_full: ArrayLike, q_full_dot: ArrayLike) -> None:
        if not self.update(np.asarray(q_full, dtype=float), np.asarray(q_full_dot, dtype=float)):
            raise ValidationError("q_full", "is not finite", "finite numbers")
