"""``KanesMethod``-style models of ``sympy.physics.mechanics``, reduced by the core.

A model prepared for sympy's ``KanesMethod`` — coordinates ``q_ind`` and ``q_dependent``
with ``configuration_constraints``, generalized speeds ``u_ind`` and ``u_dependent`` with
``velocity_constraints``, kinematic differential equations ``kd_eqs`` (speeds need not be
coordinate rates, and may have no coordinate), ``u_auxiliary``, bodies and loads — is
turned into the core's Kane-form description
(:class:`~pfaffian.mechanics.kane.KaneSystem`, eq. K1) and reduced numerically
(:class:`~pfaffian.mechanics.implicit.ImplicitReduction`):

* sympy's ``KanesMethod`` is run with *every* speed independent and no constraint, which is
  cheap (no symbolic elimination of the dependent speeds): its ``mass_matrix`` is M_u(q̂),
  and its ``forcing`` is B_u τ − ĝ_u(q̂) − h(q̂, u), split by the input symbols and by
  setting u = 0;
* the kinematic differential equations, solved by sympy for q̂̇, give W(q̂) = ∂q̂̇/∂u; they
  must be linear and homogeneous in u (a scleronomic description);
* the velocity constraints, linear and homogeneous in u, give the rows Â_u = ∂c/∂u; the
  core eliminates ``u_dependent`` numerically (eq. 6), and the constraint forces enter as
  Â_uᵀ λ, which is sound because they do no work on admissible motions;
* the configuration constraints f(q̂) = 0 fix ``q_dependent`` by Newton's method, with
  J from the implicit function theorem (eq. 5); their time derivatives must vanish on the
  admissible velocities (checked at sample points);
* ``u_auxiliary`` speeds are set to zero, as ``KanesMethod`` does for the equations of
  motion: they serve only to bring non-contributing (contact) forces into evidence, and
  those auxiliary equations are not formed here — the equations of motion are unaffected.

Every error is a :class:`~pfaffian.errors.ValidationError` naming the argument.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import sympy as sp
from sympy.core.function import AppliedUndef
from sympy.physics.mechanics import KanesMethod, ReferenceFrame, dynamicsymbols

from pfaffian.errors import ValidationError
from pfaffian.interop.kane_fingerprint import kane_inputs_key
from pfaffian.interop.sympy_mechanics import Load, _as_expression, _check_dynamic, _symbol_tuple
from pfaffian.mechanics.implicit import ImplicitReduction
from pfaffian.mechanics.kane import KaneSystem
from pfaffian.mechanics.snapshot import cached_reduction

__all__ = ["from_kane"]

#: The code that turns the inputs into a description (part of the cache key).
_MODULE_SOURCE = Path(__file__).read_text(encoding="utf-8")

#: The arguments of :func:`from_kane` behind the fields of :class:`ImplicitReduction`.
_ARGUMENTS = {
    "holonomic": "configuration_constraints",
    "dependent": "q_dependent",
    "quasi_velocities": "u_ind",
}


class _Plain:
    """q(t), u(t) → real symbols of the same names; q'(t) → W u."""

    def __init__(
        self, q: tuple[sp.Expr, ...], u: tuple[sp.Expr, ...], aux: tuple[sp.Expr, ...]
    ) -> None:
        t = dynamicsymbols._t
        self.time = t
        self.q, self.u = q, u
        self.coordinates = tuple(sp.Symbol(s.func.__name__, real=True) for s in q)
        self.speeds = tuple(sp.Symbol(s.func.__name__, real=True) for s in u)
        if len(set(self.coordinates + self.speeds)) != len(q) + len(u):
            raise ValidationError("u_ind", "a speed has the name of a coordinate or another speed")
        self._zero = {a: sp.S.Zero for a in aux} | {a.diff(t): sp.S.Zero for a in aux}
        self._symbols = dict(zip(q + u, self.coordinates + self.speeds, strict=True))
        self._rates: dict[sp.Expr, sp.Expr] = {}

    def set_rates(self, rates: Mapping[sp.Expr, sp.Expr]) -> None:
        """The kinematic differential equations q'(t) = W u, in dynamicsymbols."""
        self._rates = dict(rates)

    def __call__(self, expression: object, field: str) -> sp.Expr:
        """The expression in plain symbols; other time-varying terms are refused."""
        expr = sp.sympify(expression).xreplace(self._zero)
        if self._rates:
            expr = expr.xreplace(self._rates)
        leftover = expr.atoms(sp.Derivative) | (expr.atoms(AppliedUndef) - set(self._symbols))
        if leftover:
            names = ", ".join(sorted(str(s) for s in leftover))
            raise ValidationError(
                field,
                f"depends on time-varying terms other than the coordinates and speeds: {names}",
                "q(t), u(t) and the coordinate rates given by kd_eqs",
            )
        expr = expr.xreplace(self._symbols)
        if self.time in expr.free_symbols:
            raise ValidationError(field, "depends explicitly on time t", "a scleronomic model")
        return expr


def _linear_rows(
    expressions: Sequence[sp.Expr], speeds: tuple[sp.Symbol, ...], field: str
) -> sp.Matrix:
    """∂c/∂u of expressions that must be linear and homogeneous in u."""
    if not expressions:
        return sp.zeros(0, len(speeds))
    column = sp.Matrix(list(expressions))
    rows = column.jacobian(list(speeds))
    remainder = column - rows * sp.Matrix(speeds)
    for k in range(column.rows):
        if rows[k, :].free_symbols & set(speeds) or sp.expand(remainder[k]) != 0:
            raise ValidationError(
                f"{field}[{k}]",
                "is not linear and homogeneous in the speeds",
                "a(q)·u = 0 (scleronomic, eq. 1)",
            )
    return rows


def from_kane(
    frame: ReferenceFrame,
    bodies: Sequence[object],
    loads: Sequence[Load] = (),
    *,
    q_ind: Sequence[sp.Expr],
    u_ind: Sequence[sp.Expr],
    kd_eqs: Sequence[sp.Expr],
    q_dependent: Sequence[sp.Expr] = (),
    configuration_constraints: Sequence[sp.Expr] = (),
    u_dependent: Sequence[sp.Expr] = (),
    velocity_constraints: Sequence[sp.Expr] = (),
    u_auxiliary: Sequence[sp.Expr] = (),
    inputs: Sequence[sp.Symbol] = (),
    parameters: Mapping[sp.Symbol, float] | None = None,
    name: str = "system",
    input_names: Sequence[str] | None = None,
    coordinate_ranges: Mapping[sp.Expr, tuple[float, float]] | None = None,
    initial: Sequence[float] | None = None,
    samples: int = 4,
    cache: bool = True,
) -> ImplicitReduction:
    """Reduce a model given as to ``sympy.physics.mechanics.KanesMethod``.

    Parameters
    ----------
    frame : ReferenceFrame
        The inertial frame.
    bodies : sequence of RigidBody or Particle
        The bodies.
    loads : sequence of Force, Torque or tuple, optional
        Forces (N) and torques (N·m), linear in ``inputs``; their input-free part (gravity,
        springs) must depend on the coordinates only.
    q_ind, q_dependent : sequence of dynamicsymbols
        Independent and dependent coordinates q̂(t) (rad, m).
    configuration_constraints : sequence of sympy.Expr
        f(q̂) = 0, one per dependent coordinate.
    u_ind, u_dependent : sequence of dynamicsymbols
        Independent speeds (the quasi-velocities η) and dependent speeds (rad/s, m/s).
    velocity_constraints : sequence of sympy.Expr
        Expressions linear and homogeneous in the speeds that vanish, one per dependent speed.
    kd_eqs : sequence of sympy.Expr
        One kinematic differential equation per coordinate, linear in q̂̇ and u.
    u_auxiliary : sequence of dynamicsymbols, optional
        Auxiliary speeds; set to zero (they do not enter the equations of motion).
    inputs : sequence of sympy.Symbol, optional
        Input symbols τ in ``loads`` (none: a passive system).
    parameters : Mapping[sympy.Symbol, float], optional
        Values of every other symbol (SI units).
    name : str, optional
        Name of the system.
    input_names : sequence of str, optional
        Names of the inputs (default: the input symbols' names).
    coordinate_ranges : Mapping, optional
        Sampling interval per coordinate (q(t) or plain symbol keys) for the checks.
    initial : sequence of float, optional
        Starting values of the dependent coordinates for Newton's method (default zero).
    samples : int, optional
        Number of sample points of the checks.
    cache : bool, optional
        Keep the result in the kernel cache, keyed by the inputs
        (:mod:`pfaffian.interop.kane_fingerprint`): a second call, in this process or
        another, skips ``KanesMethod`` and the symbolic description (a damaged entry is
        rebuilt; :func:`pfaffian.mechanics.snapshot.cached_reduction`).

    Returns
    -------
    ImplicitReduction
        State x = [q_ind, u_ind] (plain real symbols of the same names), with ``rates``,
        ``reduced_terms`` and everything that :func:`pfaffian.analysis.linearization.linearize`
        and :func:`pfaffian.sim.open_loop.simulate_open_loop` use.

    Raises
    ------
    ValidationError
        Naming the argument: counts that do not match, symbols that are not dynamicsymbols,
        kinematic differential equations or velocity constraints that are not linear and
        homogeneous in the speeds, loads not linear in the inputs or with a
        velocity-dependent input-free part, symbols without a value, and every check of
        :class:`KaneSystem` and :class:`ImplicitReduction`.

    Examples
    --------
    A knife-edge (a Chaplygin sleigh with its mass centre on the blade, a = 0) in Kane form:
    the forward speed v has no coordinate, and the sideways speed w is dependent:

    >>> import sympy as sp
    >>> from sympy.physics.mechanics import (
    ...     Point, ReferenceFrame, RigidBody, dynamicsymbols, inertia)
    >>> th, w_z, v, w = dynamicsymbols("theta omega v w")
    >>> m, I_c = sp.symbols("m I_c")
    >>> N = ReferenceFrame("N"); B = N.orientnew("B", "Axis", (th, N.z))
    >>> B.set_ang_vel(N, w_z * N.z)
    >>> P = Point("P"); P.set_vel(N, v * B.x + w * B.y)
    >>> body = RigidBody("body", P, B, m, (inertia(B, 0, 0, I_c), P))
    >>> model = from_kane(
    ...     N, [body], q_ind=[th], u_ind=[w_z, v], kd_eqs=[th.diff() - w_z],
    ...     u_dependent=[w], velocity_constraints=[P.vel(N).dot(B.y)],
    ...     parameters={m: 2.0, I_c: 0.3})
    >>> model.state
    (theta, omega, v)
    """
    t = dynamicsymbols._t
    q_i = _check_dynamic(q_ind, "q_ind", t)
    q_d = _check_dynamic(q_dependent, "q_dependent", t) if len(q_dependent) else ()
    u_i = _check_dynamic(u_ind, "u_ind", t)
    u_d = _check_dynamic(u_dependent, "u_dependent", t) if len(u_dependent) else ()
    aux = _check_dynamic(u_auxiliary, "u_auxiliary", t) if len(u_auxiliary) else ()
    q, u = q_i + q_d, u_i + u_d
    if len(set(q + u + aux)) != len(q) + len(u) + len(aux):
        raise ValidationError("u_ind", "a symbol appears twice among coordinates and speeds")
    if isinstance(kd_eqs, sp.Basic) or len(kd_eqs) != len(q):
        raise ValidationError(
            "kd_eqs", f"has {len(kd_eqs)} entries", f"{len(q)}, one per coordinate"
        )
    configuration = [
        _as_expression(f, f"configuration_constraints[{k}]")
        for k, f in enumerate(configuration_constraints)
    ]
    if len(configuration) != len(q_d):
        raise ValidationError(
            "configuration_constraints",
            f"has {len(configuration)} entries for {len(q_d)} dependent coordinates",
            "one configuration constraint per entry of q_dependent",
        )
    velocity = [
        _as_expression(c, f"velocity_constraints[{k}]") for k, c in enumerate(velocity_constraints)
    ]
    if len(velocity) != len(u_d):
        raise ValidationError(
            "velocity_constraints",
            f"has {len(velocity)} entries for {len(u_d)} dependent speeds",
            "one velocity constraint per entry of u_dependent",
        )
    if not isinstance(frame, ReferenceFrame):
        raise ValidationError("frame", f"is {frame!r}", "a sympy.physics.mechanics ReferenceFrame")

    def build() -> ImplicitReduction:
        return _reduce(
            frame, bodies, loads, q_i, u_i, kd_eqs, configuration, velocity, q, u, aux,
            inputs, parameters, name, input_names, coordinate_ranges, initial, samples,
        )  # fmt: skip

    if not cache:
        return build()
    arguments = {
        "q": q, "u": u, "aux": aux, "n_q_ind": len(q_i), "n_u_ind": len(u_i),
        "kd_eqs": list(kd_eqs), "configuration": configuration, "velocity": velocity,
        "inputs": list(inputs), "parameters": dict(parameters or {}), "name": name,
        "input_names": None if input_names is None else list(input_names),
        "coordinate_ranges": None if coordinate_ranges is None else dict(coordinate_ranges),
        "initial": None if initial is None else [float(v) for v in initial],
        "samples": samples,
    }  # fmt: skip
    try:
        key = kane_inputs_key(frame, bodies, loads, arguments)
    except (ValueError, TypeError, AttributeError):  # e.g. a velocity not set: refused below
        return build()
    # the key also holds this module's code and sympy's version (KanesMethod's equations)
    return cached_reduction((key, _MODULE_SOURCE, sp.__version__), build)


def _reduce(
    frame: ReferenceFrame,
    bodies: Sequence[object],
    loads: Sequence[Load],
    q_i: tuple[sp.Expr, ...],
    u_i: tuple[sp.Expr, ...],
    kd_eqs: Sequence[sp.Expr],
    configuration: list[sp.Expr],
    velocity: list[sp.Expr],
    q: tuple[sp.Expr, ...],
    u: tuple[sp.Expr, ...],
    aux: tuple[sp.Expr, ...],
    inputs: Sequence[sp.Symbol],
    parameters: Mapping[sp.Symbol, float] | None,
    name: str,
    input_names: Sequence[str] | None,
    coordinate_ranges: Mapping[sp.Expr, tuple[float, float]] | None,
    initial: Sequence[float] | None,
    samples: int,
) -> ImplicitReduction:
    """The work of :func:`from_kane` after its argument checks: Kane's equations, reduced."""
    t = dynamicsymbols._t
    plain = _Plain(q, u, aux)
    values = {sp.sympify(k): float(v) for k, v in dict(parameters or {}).items()}
    clash = set(values) & set(plain.coordinates + plain.speeds)
    if clash:
        names = ", ".join(sorted(map(str, clash)))
        raise ValidationError("parameters", f"reuse the names of coordinates or speeds: {names}")
    input_symbols = _symbol_tuple(inputs, "inputs")

    try:
        kane = KanesMethod(frame, q_ind=list(q), u_ind=list(u), kd_eqs=list(kd_eqs),
                           u_auxiliary=list(aux) or None)  # fmt: skip
    except (ValueError, TypeError) as error:
        raise ValidationError("kd_eqs", f"are refused by KanesMethod ({error})") from None
    plain.set_rates(kane.kindiffdict())
    try:
        kane.kanes_equations(list(bodies), list(loads))
    except (ValueError, TypeError, AttributeError) as error:
        raise ValidationError(
            "bodies", f"or loads have no velocities in {frame} ({error})"
        ) from None

    speeds = plain.speeds
    rates = [plain(kane.kindiffdict()[r.diff(t)], "kd_eqs") for r in q]
    W = _linear_rows(rates, speeds, "kd_eqs")
    rows = _linear_rows(
        [plain(c, f"velocity_constraints[{k}]") for k, c in enumerate(velocity)],
        speeds,
        "velocity_constraints",
    )
    M_u = kane.mass_matrix.applyfunc(lambda e: plain(e, "bodies"))
    forcing = kane.forcing.applyfunc(lambda e: plain(e, "loads"))
    B_u = forcing.jacobian(input_symbols) if input_symbols else sp.zeros(len(u), 0)
    if B_u.free_symbols & (set(input_symbols) | set(speeds)):
        raise ValidationError(
            "loads",
            "the generalized forces are not linear in the inputs, or their directions depend "
            "on the speeds",
            "loads linear in the input symbols with directions B_u(q)",
        )
    rest = -(forcing - B_u * sp.Matrix(input_symbols)) if input_symbols else -forcing
    g_u = rest.xreplace(dict.fromkeys(speeds, sp.S.Zero))
    h = rest - g_u
    ranges = None
    if coordinate_ranges is not None:
        lookup = dict(zip(q, plain.coordinates, strict=True))
        ranges = {lookup.get(k, k): v for k, v in dict(coordinate_ranges).items()}
    system = KaneSystem(
        plain.coordinates,
        speeds,
        kinematics=W,
        constraints=rows,
        mass_matrix=M_u,
        velocity_forces=h,
        potential_forces=g_u,
        inputs=B_u,
        parameters=values,
        name=name,
        input_names=(
            tuple(input_names) if input_names is not None else tuple(str(s) for s in input_symbols)
        ),
        coordinate_ranges=ranges,
        samples=samples,
    )
    try:
        return ImplicitReduction(
            system,
            holonomic=[
                plain(f, f"configuration_constraints[{k}]") for k, f in enumerate(configuration)
            ],
            dependent=list(plain.coordinates[len(q_i) :]),
            quasi_velocities=list(speeds[: len(u_i)]),
            initial=initial,
            samples=samples,
        )
    except ValidationError as error:
        field = _ARGUMENTS.get(error.field)
        if field is None:
            raise
        raise ValidationError(field, error.message, error.allowed) from None
