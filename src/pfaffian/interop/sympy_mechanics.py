"""Build a :class:`~pfaffian.mechanics.system.ConstrainedSystem` from ``sympy.physics.mechanics``.

A model written with sympy's mechanics package — generalized coordinates as
``dynamicsymbols`` q(t), a ``ReferenceFrame`` (the inertial frame), ``Point``\\ s with their
velocities, ``RigidBody`` and ``Particle`` objects, velocity-constraint expressions and
``Force``/``Torque`` loads — is turned into the description of eq. (2) of the paper:

* the kinetic energy T(q̂, q̂̇) is ``sympy.physics.mechanics.kinetic_energy(frame, *bodies)``
  (the core takes M̂ as its Hessian in the velocities);
* each velocity constraint c(q̂, q̂̇) = 0 must be linear and homogeneous in q̂̇; its row of
  Â(q̂) (eq. 1) is ∂c/∂q̂̇;
* the loads give the generalized active forces Q_i = Σ F·∂v_P/∂q̇_i + Σ T·∂ω_A/∂q̇_i
  (Kane's partial velocities, ``sympy.physics.vector.partial_velocity``). Q must be linear
  in the input symbols τ: B̂ = ∂Q/∂τ (eq. 2), the disturbance directions Ĵ_d = ∂Q/∂d
  (eq. 34) for disturbance symbols d, and the remaining, input-free part Q₀(q̂) is a
  position force that enters as ĝ = ∂V/∂q̂ − Q₀ (gravity given as loads, springs).

q(t) and q'(t) are replaced by plain real symbols ``q`` and ``q_dot``
(:func:`pfaffian.mechanics.system.velocity_symbols`), which is what
:class:`~pfaffian.mechanics.system.ConstrainedSystem` expects. Generalized speeds u(t) other
than q̇ are accepted with their kinematic differential equations, which are solved for u (one
speed per coordinate; a ``KanesMethod``-style model with speeds without coordinates,
dependent or auxiliary speeds goes through :func:`pfaffian.interop.kane_mechanics.from_kane`).

Every error is a :class:`~pfaffian.errors.ValidationError` naming the field
(``"velocity_constraints[1]"``, ``"loads[0]"``, ``"bodies"``, ...).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TypeAlias

import sympy as sp
from sympy.core.function import AppliedUndef
from sympy.physics.mechanics import (
    Force,
    Particle,
    ReferenceFrame,
    RigidBody,
    Torque,
    dynamicsymbols,
    kinetic_energy,
)
from sympy.physics.mechanics.loads import LoadBase
from sympy.physics.vector import Vector, partial_velocity

from pfaffian.errors import ValidationError
from pfaffian.mechanics.system import ConstrainedSystem, as_matrix, velocity_symbols

__all__ = ["from_mechanics", "plain_symbols"]

#: A load as sympy accepts it: a ``Force``/``Torque``, or a ``(Point, Vector)`` /
#: ``(ReferenceFrame, Vector)`` tuple.
Load: TypeAlias = "LoadBase | tuple[object, Vector]"


class _Conversion:
    """Replace q(t), q'(t) (and generalized speeds u(t)) by plain real symbols."""

    def __init__(
        self,
        coordinates: Sequence[sp.Expr],
        speeds: Sequence[sp.Expr] | None,
        kinematic_equations: Sequence[sp.Expr] | None,
    ) -> None:
        t = dynamicsymbols._t
        self.time = t
        self.dynamic = _check_dynamic(coordinates, "coordinates", t)
        self.rates = tuple(q.diff(t) for q in self.dynamic)
        self.coordinates = tuple(sp.Symbol(q.func.__name__, real=True) for q in self.dynamic)
        if len(set(self.coordinates)) != len(self.coordinates):
            raise ValidationError("coordinates", "two coordinates have the same name")
        self.velocities = velocity_symbols(self.coordinates)
        self._to_plain = dict(zip(self.rates, self.velocities, strict=True))
        self._positions = dict(zip(self.dynamic, self.coordinates, strict=True))
        self._speeds = self._solve_speeds(speeds, kinematic_equations)

    def _solve_speeds(
        self, speeds: Sequence[sp.Expr] | None, equations: Sequence[sp.Expr] | None
    ) -> dict[sp.Expr, sp.Expr]:
        """u(t) → expressions in q(t), q'(t) from the kinematic differential equations."""
        if speeds is None:
            if equations is not None:
                raise ValidationError(
                    "kinematic_equations", "are given without speeds", "give speeds= too"
                )
            return {}
        u = _check_dynamic(speeds, "speeds", self.time)
        if set(u) & set(self.dynamic):
            raise ValidationError("speeds", "contain a coordinate", "u(t) distinct from q(t)")
        n = len(self.dynamic)
        if len(u) != n:
            raise ValidationError(
                "speeds",
                f"are {len(u)} for {n} coordinates",
                "one speed per coordinate here; speeds without coordinates, dependent speeds "
                "and configuration constraints: pfaffian.interop.kane_mechanics.from_kane",
            )
        if equations is None or isinstance(equations, sp.Basic) or len(equations) != n:
            raise ValidationError(
                "kinematic_equations",
                f"are {equations!r}",
                f"{n} expressions kd(q, q̇, u) = 0, one per coordinate",
            )
        kd = [_as_expression(e, f"kinematic_equations[{k}]") for k, e in enumerate(equations)]
        try:
            matrix, rhs = sp.linear_eq_to_matrix(kd, list(u))
        except (ValueError, sp.PolynomialError, NotImplementedError):
            raise ValidationError(
                "kinematic_equations", "are not linear in the speeds", "kd = M(q) u − f(q, q̇)"
            ) from None
        if matrix.rank(simplify=True) < n:
            raise ValidationError(
                "kinematic_equations", "cannot be solved for the speeds", "M(q) invertible"
            )
        solution = matrix.LUsolve(rhs).applyfunc(sp.simplify)
        return dict(zip(u, solution, strict=True))

    def __call__(self, expression: sp.Expr, field: str) -> sp.Expr:
        """The expression in plain symbols; rejects other time-dependent symbols and t."""
        expr = sp.sympify(expression)
        if self._speeds:
            expr = expr.xreplace(self._speeds)
        # checked before replacing: x''(t) would otherwise become d²x/dt² of a constant, 0
        leftover = (expr.atoms(sp.Derivative) - set(self.rates)) | (
            expr.atoms(AppliedUndef) - set(self.dynamic)
        )
        if leftover:
            names = ", ".join(sorted(str(s) for s in leftover))
            raise ValidationError(
                field,
                f"depends on time-varying terms other than the coordinates and their rates: "
                f"{names}",
                "coordinates q(t), their rates q'(t) and the given speeds u(t)",
            )
        expr = expr.xreplace(self._to_plain).xreplace(self._positions)
        if self.time in expr.free_symbols:
            raise ValidationError(
                field, "depends explicitly on time t", "a scleronomic description (eq. 2)"
            )
        return expr

    def vector(self, vector: Vector) -> Vector:
        """A vector with its speeds u(t) replaced by q'(t) (partial velocities are ∂/∂q̇)."""
        return vector.xreplace(self._speeds) if self._speeds else vector


def _check_dynamic(symbols: Sequence[sp.Expr], field: str, t: sp.Symbol) -> tuple[sp.Expr, ...]:
    if isinstance(symbols, sp.Basic):
        symbols = (symbols,)
    symbols = tuple(symbols)
    if not symbols:
        raise ValidationError(field, "is empty", "at least one dynamicsymbol q(t)")
    for s in symbols:
        if not (isinstance(s, AppliedUndef) and s.args == (t,)):
            raise ValidationError(
                field,
                f"entry {s!r} is not a dynamicsymbol",
                "functions of time made with sympy.physics.mechanics.dynamicsymbols",
            )
    if len(set(symbols)) != len(symbols):
        raise ValidationError(field, "contains a symbol twice", "distinct dynamicsymbols")
    return symbols


def _as_expression(value: object, field: str) -> sp.Expr:
    """An expression, or lhs − rhs of an equation."""
    if isinstance(value, sp.Equality):
        return value.lhs - value.rhs
    try:
        expression = sp.sympify(value)
    except (sp.SympifyError, TypeError):
        raise ValidationError(field, f"is {value!r}", "a sympy expression") from None
    if not isinstance(expression, sp.Expr):
        raise ValidationError(field, f"is {value!r}", "a scalar sympy expression")
    return expression


def _symbol_tuple(symbols: Sequence[sp.Symbol], field: str) -> tuple[sp.Symbol, ...]:
    if isinstance(symbols, sp.Basic | str):
        raise ValidationError(field, f"is {symbols!r}", "a sequence of sympy Symbols")
    result = tuple(symbols)
    # the core's check (sympy Symbols, distinct), which also refuses an empty list
    return ConstrainedSystem._check_symbols(result, field) if result else ()


def plain_symbols(expression: object, coordinates: Sequence[sp.Expr]) -> sp.Expr | sp.Matrix:
    """Replace q(t) and q'(t) by the plain symbols that :func:`from_mechanics` uses.

    Use it to write an output y = h(q̂) (eq. 18) with the same dynamicsymbols as the model
    and hand it to :func:`~pfaffian.mechanics.reduction.reduce_system`.

    Parameters
    ----------
    expression : sympy.Expr or matrix-like
        Expression(s) in the coordinates q(t) and their rates q'(t).
    coordinates : sequence of sympy.Function
        The dynamicsymbols q(t) given to :func:`from_mechanics`.

    Returns
    -------
    sympy.Expr or sympy.Matrix
        The same expression in real symbols ``q`` and ``q_dot`` (a Matrix for matrix input).

    Raises
    ------
    ValidationError
        If a coordinate is not a dynamicsymbol, or the expression depends on other
        time-varying symbols or explicitly on t (field ``"expression"``).
    """
    convert = _Conversion(coordinates, None, None)
    if isinstance(expression, sp.MatrixBase | list | tuple):
        matrix = as_matrix(expression, "expression", (None, None))
        return matrix.applyfunc(lambda e: convert(e, "expression"))
    return convert(expression, "expression")


def _constraint_rows(
    constraints: Sequence[object], convert: _Conversion, known: set[sp.Symbol]
) -> sp.Matrix:
    """Â (eq. 1) from velocity constraints linear and homogeneous in q̂̇."""
    if isinstance(constraints, sp.Basic):
        constraints = (constraints,)
    velocities = list(convert.velocities)
    rows = []
    for k, raw in enumerate(constraints):
        field = f"velocity_constraints[{k}]"
        c = convert(_as_expression(raw, field), field)
        unknown = c.free_symbols - known - set(velocities)
        if unknown:
            names = ", ".join(sorted(str(s) for s in unknown))
            raise ValidationError(
                field,
                f"uses symbols without a value: {names}",
                "coordinates, their rates, and parameters listed in `parameters`",
            )
        row = sp.Matrix([c]).jacobian(velocities)
        if row.free_symbols & set(velocities) or sp.expand(c - (row * sp.Matrix(velocities))[0]):
            raise ValidationError(
                field,
                f"{c} is not linear and homogeneous in the velocities",
                "a Pfaffian constraint a(q̂)·q̂̇ = 0 (eq. 1)",
            )
        if row.is_zero_matrix:
            raise ValidationError(field, "does not depend on any velocity", "a(q̂)·q̂̇ = 0, a ≠ 0")
        rows.append(row)
    n = len(velocities)
    return sp.Matrix.vstack(*rows) if rows else sp.zeros(0, n)


def _parse_load(load: object, field: str) -> LoadBase:
    if isinstance(load, LoadBase):
        return load
    if isinstance(load, tuple) and len(load) == 2:
        try:
            if isinstance(load[0], ReferenceFrame):
                return Torque(*load)
            return Force(*load)
        except (TypeError, ValueError) as error:
            raise ValidationError(field, f"is not a load ({error})") from None
    raise ValidationError(
        field,
        f"is {load!r}",
        "a Force or Torque, or a (Point, Vector) or (ReferenceFrame, Vector) tuple",
    )


def _generalized_forces(
    loads: Sequence[object], frame: ReferenceFrame, convert: _Conversion
) -> sp.Matrix:
    """Q_i = Σ F·∂v_P/∂q̇_i + Σ T·∂ω_A/∂q̇_i over the loads, in plain symbols."""
    n = len(convert.rates)
    total = sp.zeros(n, 1)
    for k, raw in enumerate(loads):
        field = f"loads[{k}]"
        load = _parse_load(raw, field)
        try:
            if isinstance(load, Torque):
                motion = load.frame.ang_vel_in(frame)
            else:
                motion = load.point.vel(frame)
            partials = partial_velocity([convert.vector(motion)], list(convert.rates), frame)[0]
        except (ValueError, TypeError) as error:
            raise ValidationError(field, f"velocity in {frame} is not defined ({error})") from None
        for i, partial in enumerate(partials):
            total[i] += convert(load.vector.dot(partial), field)
    return total.applyfunc(sp.expand)


def _split_loads(
    Q: sp.Matrix,
    inputs: tuple[sp.Symbol, ...],
    disturbances: tuple[sp.Symbol, ...],
    velocities: tuple[sp.Symbol, ...],
) -> tuple[sp.Matrix, sp.Matrix, sp.Matrix]:
    """B̂ = ∂Q/∂τ, Ĵ_d = ∂Q/∂d and the input-free remainder Q₀(q̂)."""
    n = Q.rows
    B_hat = Q.jacobian(inputs) if inputs else sp.zeros(n, 0)
    J_d = Q.jacobian(disturbances) if disturbances else sp.zeros(n, 0)
    signals = set(inputs) | set(disturbances)
    for field, matrix in (("inputs", B_hat), ("disturbances", J_d)):
        if matrix.free_symbols & signals:
            raise ValidationError(
                "loads",
                f"the generalized forces are not linear in the {field}",
                "each load linear in the input and disturbance symbols",
            )
        if matrix.free_symbols & set(velocities):
            raise ValidationError(
                "loads",
                f"the directions of the {field} depend on velocities",
                f"{'B̂(q̂)' if field == 'inputs' else 'Ĵ_d(q̂)'} (eqs 2, 34)",
            )
    rest = sp.Matrix(inputs) if inputs else sp.zeros(0, 1)
    dist = sp.Matrix(disturbances) if disturbances else sp.zeros(0, 1)
    Q0 = (Q - B_hat * rest - J_d * dist).applyfunc(sp.expand)
    if Q0.free_symbols & set(velocities):
        raise ValidationError(
            "loads",
            "have a part that depends on velocities and on no input (damping, drag)",
            "input-free loads that depend on the coordinates only (they enter ĝ, eq. 2)",
        )
    return B_hat, J_d, Q0


def from_mechanics(
    coordinates: Sequence[sp.Expr],
    frame: ReferenceFrame,
    bodies: Sequence[RigidBody | Particle],
    *,
    velocity_constraints: Sequence[object] = (),
    loads: Sequence[Load] = (),
    inputs: Sequence[sp.Symbol] = (),
    input_directions: object | None = None,
    disturbances: Sequence[sp.Symbol] = (),
    potential: sp.Expr | None = None,
    speeds: Sequence[sp.Expr] | None = None,
    kinematic_equations: Sequence[sp.Expr] | None = None,
    parameters: Mapping[sp.Symbol, float] | None = None,
    name: str = "system",
    input_names: Sequence[str] | None = None,
    coordinate_ranges: Mapping[sp.Expr, tuple[float, float]] | None = None,
    samples: int = 6,
) -> ConstrainedSystem:
    """Describe a ``sympy.physics.mechanics`` model as a :class:`ConstrainedSystem` (eq. 2).

    Parameters
    ----------
    coordinates : sequence of sympy.Function
        Generalized coordinates q̂(t), made with ``dynamicsymbols``; in the system they
        become real symbols of the same names (velocities ``<name>_dot``).
    frame : sympy.physics.mechanics.ReferenceFrame
        The inertial frame in which velocities and the kinetic energy are taken.
    bodies : sequence of RigidBody or Particle
        The bodies; T = ``kinetic_energy(frame, *bodies)`` (J) must be a quadratic form in
        the velocities.
    velocity_constraints : sequence of sympy.Expr, optional
        Expressions c_k(q̂, q̂̇) (or equations) that vanish, linear and homogeneous in the
        rates q'(t); the rows of Â(q̂) (eq. 1) are ∂c_k/∂q̂̇. A holonomic constraint enters
        here as its time derivative: the reduction detects which rows are integrable.
    loads : sequence of Force, Torque or tuple, optional
        Forces on points (N) and torques on frames (N·m), linear in ``inputs`` and
        ``disturbances``; their input-free part must depend on the coordinates only.
    inputs : sequence of sympy.Symbol, optional
        Input symbols τ appearing in ``loads``; B̂ = ∂Q/∂τ. Give either ``inputs`` or
        ``input_directions``.
    input_directions : matrix-like, optional
        B̂(q̂) given directly, shape n̂×s, in q(t) or plain symbols.
    disturbances : sequence of sympy.Symbol, optional
        Disturbance symbols d appearing in ``loads``; Ĵ_d = ∂Q/∂d (eq. 34).
    potential : sympy.Expr, optional
        Potential energy V(q̂), J (e.g. ``sympy.physics.mechanics.potential_energy``).
    speeds : sequence of sympy.Function, optional
        Generalized speeds u(t) in which velocities are written (default: q'(t) itself).
    kinematic_equations : sequence of sympy.Expr, optional
        With ``speeds``: n̂ expressions kd(q, q̇, u) = 0 linear in u (as for
        ``KanesMethod``), solved for u.
    parameters : Mapping[sympy.Symbol, float], optional
        Values of every other symbol (m, kg, kg·m²), see :class:`ConstrainedSystem`.
    name : str, optional
        Name of the system.
    input_names : sequence of str, optional
        Names of the inputs (default: the names of ``inputs``).
    coordinate_ranges : Mapping, optional
        Sampling interval per coordinate (keys q(t) or plain symbols), for the numeric checks.
    samples : int, optional
        Number of random sample points of the numeric checks.

    Returns
    -------
    ConstrainedSystem
        The description, with the coordinates and velocities as plain real symbols.

    Raises
    ------
    ValidationError
        Naming the field: a coordinate that is not a dynamicsymbol; a body or load whose
        velocity is not defined in ``frame``; a velocity constraint that is not linear and
        homogeneous in the velocities or uses an unknown symbol; loads not linear in the
        inputs, or with a velocity-dependent input-free part; symbols depending on time other
        than through the coordinates; and every check of :class:`ConstrainedSystem`.

    Examples
    --------
    A point mass on a knife edge (a sleigh with a = 0), pushed along its heading:

    >>> import sympy as sp
    >>> from sympy.physics.mechanics import (
    ...     Point, ReferenceFrame, RigidBody, Force, Torque, dynamicsymbols, inertia)
    >>> x, y, th = dynamicsymbols("x y theta")
    >>> m, I_c, F, T = sp.symbols("m I_c F T")
    >>> N = ReferenceFrame("N"); B = N.orientnew("B", "Axis", (th, N.z))
    >>> O = Point("O"); O.set_vel(N, 0)
    >>> P = O.locatenew("P", x * N.x + y * N.y); P.set_vel(N, P.pos_from(O).dt(N))
    >>> body = RigidBody("body", P, B, m, (inertia(B, 0, 0, I_c), P))
    >>> system = from_mechanics(
    ...     [x, y, th], N, [body],
    ...     velocity_constraints=[P.vel(N).dot(B.y)],
    ...     loads=[Force(P, F * B.x), Torque(B, T * N.z)], inputs=[F, T],
    ...     parameters={m: 2.0, I_c: 0.3})
    >>> system.constraints
    Matrix([[-sin(theta), cos(theta), 0]])
    """
    convert = _Conversion(coordinates, speeds, kinematic_equations)
    if not isinstance(frame, ReferenceFrame):
        raise ValidationError("frame", f"is {frame!r}", "a sympy.physics.mechanics ReferenceFrame")
    values = dict(parameters or {})
    known = set(convert.coordinates) | {sp.sympify(k) for k in values}
    clash = (known & set(convert.velocities)) | (set(values) & set(convert.coordinates))
    if clash:
        names = ", ".join(sorted(str(s) for s in clash))
        raise ValidationError(
            "parameters", f"reuse the names of coordinates or velocities: {names}"
        )

    if isinstance(bodies, RigidBody | Particle):
        bodies = (bodies,)
    try:
        T = kinetic_energy(frame, *bodies)
    except (TypeError, ValueError) as error:
        raise ValidationError(
            "bodies", f"have no kinetic energy in {frame} ({error})", "RigidBody or Particle"
        ) from None
    T = convert(T, "bodies")

    A_hat = _constraint_rows(velocity_constraints, convert, known)

    input_symbols = _symbol_tuple(inputs, "inputs")
    disturbance_symbols = _symbol_tuple(disturbances, "disturbances")
    if (not input_symbols) == (input_directions is None):
        raise ValidationError(
            "inputs", "give exactly one of inputs (with loads) and input_directions"
        )
    signals = set(input_symbols) | set(disturbance_symbols)
    if signals & known:
        raise ValidationError(
            "inputs", "an input or disturbance symbol is also a coordinate or a parameter"
        )
    if isinstance(loads, LoadBase):
        loads = (loads,)
    Q = _generalized_forces(tuple(loads), frame, convert)
    B_hat, J_d, Q0 = _split_loads(Q, input_symbols, disturbance_symbols, convert.velocities)
    if input_directions is not None:
        n = len(convert.coordinates)
        given = as_matrix(input_directions, "input_directions", (n, None))
        B_hat = given.applyfunc(lambda e: convert(e, "input_directions"))

    V = (
        sp.S.Zero
        if potential is None
        else convert(_as_expression(potential, "potential"), "potential")
    )
    forces: dict[str, object]
    if Q0.is_zero_matrix:
        forces = {"potential": V}
    else:
        gradient = sp.Matrix([V.diff(q) for q in convert.coordinates])
        forces = {"potential_forces": gradient - Q0}

    ranges = None
    if coordinate_ranges is not None:
        lookup = dict(zip(convert.dynamic, convert.coordinates, strict=True))
        ranges = {lookup.get(k, k): v for k, v in dict(coordinate_ranges).items()}
    return ConstrainedSystem(
        convert.coordinates,
        velocities=convert.velocities,
        kinetic_energy=T,
        constraints=A_hat,
        inputs=B_hat,
        disturbance_directions=J_d if disturbance_symbols else None,
        parameters=values,
        name=name,
        input_names=(
            input_names
            if input_names is not None or input_directions is not None
            else tuple(str(s) for s in input_symbols)
        ),
        coordinate_ranges=ranges,
        samples=samples,
        **forces,
    )
