"""Sympy expressions → the Python source of kernels (the symbolic half of :mod:`codegen`).

:func:`generate_source` writes one module for a list of
:class:`~pfaffian.mechanics.codegen.Kernel` and :class:`~pfaffian.mechanics.codegen.JointKernel`
records: common subexpressions are eliminated across each matrix, angle sums rewritten, every
entry becomes one line of scalar ``math`` code (module docstring of :mod:`codegen`).
:func:`array_source` and :func:`array_function` print a list of expressions as a numpy
function. This module imports sympy; :mod:`pfaffian.mechanics.codegen` re-exports its public
names lazily, so that loading a cached model (which needs only the records, the templates and
:func:`~pfaffian.mechanics.codegen.load_module`) does not import sympy.
"""

from __future__ import annotations

import builtins
import keyword
import re
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import sympy as sp
from sympy.printing.numpy import NumPyPrinter
from sympy.printing.precedence import precedence
from sympy.printing.pycode import PythonCodePrinter

from pfaffian.errors import ValidationError
from pfaffian.mechanics.codegen import (
    Argument,
    JointKernel,
    Kernel,
    Solved,
)


class _Printer(PythonCodePrinter):  # type: ignore[misc]  # sympy has no type information
    """Python printer emitting ``math.*`` calls that numba compiles, floats for rationals.

    Powers are written so that compiled code stays straight-line and free of library calls:
    a negative integer power as a reciprocal (numba's ``x**-k`` branches to raise on zero,
    and that branch keeps the reference counts of every array argument alive), a
    half-integer power through ``math.sqrt`` (``x**1.5`` → ``x*math.sqrt(x)``, sharing the
    square root with ``math.sqrt(x)`` elsewhere) instead of ``pow``.
    """

    def _print_Rational(self, expr: sp.Rational) -> str:
        return repr(float(expr))

    def _print_Half(self, expr: sp.Rational) -> str:
        return "0.5"

    def _print_Pow(self, expr: sp.Pow, rational: bool = False) -> str:
        base, exponent = expr.base, expr.exp
        if exponent.is_Integer and exponent < -1:
            return f"(1.0/{self.parenthesize(base, precedence(expr))}**{-exponent})"
        if exponent.is_Rational and exponent.q == 2 and abs(exponent.p) > 1:
            power = (abs(exponent.p) - 1) // 2
            factor = self.parenthesize(base, precedence(expr))
            whole = factor if power == 1 else f"{factor}**{power}"
            value = f"{whole}*math.sqrt({self._print(base)})"
            return f"({value})" if exponent > 0 else f"(1.0/({value}))"
        return str(super()._print_Pow(expr, rational=rational))

    def _print_sign(self, expr: sp.Expr) -> str:
        arg = self._print(expr.args[0])
        return f"(0.0 if {arg} == 0.0 else math.copysign(1.0, {arg}))"


#: Names a generated identifier must not shadow.
RESERVED = {"out", "math", "np", "jit", "jit_inline", "numba", "json", "BACKEND", "METADATA"}
RESERVED |= set(dir(builtins))


def _identifier(name: str, taken: set[str]) -> str:
    base = re.sub(r"\W", "_", name) or "v"
    if base[0].isdigit() or base in RESERVED or keyword.iskeyword(base):
        base = "v_" + base
    candidate, k = base, 1
    while candidate in taken:
        candidate, k = f"{base}_{k}", k + 1
    taken.add(candidate)
    return candidate


def _angle_sums(entries: list[sp.Expr]) -> list[sp.Expr]:
    """Rewrite sin and cos of sums of other arguments through the angle-sum identities.

    Where an argument c of sin or cos is a ± d for arguments a and d that also occur, sin(c)
    and cos(c) become sin a cos d ± cos a sin d and cos a cos d ∓ sin a sin d: one
    transcendental pair fewer to evaluate (compiled code gets sin and cos of one argument
    from one sincos call). The most complex arguments are rewritten first, each only through
    arguments that remain.
    """
    basis = {f.args[0] for e in entries for f in e.atoms(sp.sin, sp.cos)}
    rules: dict[sp.Expr, sp.Expr] = {}
    for c in sorted(basis, key=lambda a: (sp.count_ops(a), sp.default_sort_key(a)), reverse=True):
        for a in sorted(basis - {c}, key=sp.default_sort_key):
            d = sp.expand(c - a)
            if d != c and d in basis:
                sign = 1
            elif d != -c and -d in basis:
                d, sign = -d, -1
            else:
                continue
            sa, ca, sd, cd = sp.sin(a), sp.cos(a), sp.sin(d), sp.cos(d)
            rules[sp.sin(c)] = sa * cd + sign * ca * sd
            rules[sp.cos(c)] = ca * cd - sign * sa * sd
            basis.discard(c)
            break
    rewritten = entries
    for _ in rules:  # a rule may use an argument rewritten later: apply to a fixed point
        again = [e.xreplace(rules) for e in rewritten]
        if again == rewritten:
            break
        rewritten = again
    return rewritten


def _real(real: bool) -> dict[str, bool]:
    """The assumptions of a local symbol: real, or none at all (not ``real=False``)."""
    return {"real": True} if real else {}


def _symbol(name: str, real: bool) -> sp.Symbol:
    return sp.Symbol(name, **_real(real))


def _locals(
    arguments: Sequence[Argument],
    taken: set[str],
    real: bool = True,
) -> tuple[list[str], list[str], dict[sp.Symbol, sp.Symbol]]:
    """Argument names, the lines unpacking vector arguments, and symbol → local symbol.

    The local symbols are real (kernels) or carry no assumption (``real=False``: values
    may be complex, and no simplification such as √(x²) → |x| may happen on the way).
    """
    lines: list[str] = []
    replacements: dict[sp.Symbol, sp.Symbol] = {}
    arg_names = []
    for argument in arguments:
        if isinstance(argument, Solved):  # computed here, e.g. q_dep = dependent_coordinates(q)
            arg_id = _identifier(argument.name, taken)
            lines.append(f"    {arg_id} = {argument.call}")
            symbols: tuple[sp.Symbol, ...] | sp.Symbol = argument.symbols
        else:
            arg_name, symbols = argument
            arg_id = _identifier(arg_name, taken)
            arg_names.append(arg_id)
        if isinstance(symbols, sp.Symbol):  # a scalar argument such as the time t
            replacements[symbols] = _symbol(arg_id, real)
            continue
        for k, symbol in enumerate(symbols):
            local = _identifier(symbol.name, taken)
            replacements[symbol] = _symbol(local, real)
            lines.append(f"    {local} = {arg_id}[{k}]")
    return arg_names, lines, replacements


def _shared_lines(
    entries: list[sp.Expr],
    printer: PythonCodePrinter,
    locals_: Sequence[sp.Symbol],
    temporaries: str = "x_",
    optimizations: str | None = "basic",
    real: bool = True,
) -> tuple[list[str], list[str]]:
    """Common subexpressions of all entries as body lines, and one final expression each.

    The temporaries are named ``temporaries`` + a number, skipping the names in ``locals_``,
    and are real or (``real=False``) carry no assumption, as for :func:`_locals`.
    """
    subexpressions, reduced = sp.cse(
        entries,
        symbols=sp.numbered_symbols(temporaries, exclude=locals_, **_real(real)),
        order="none",
        optimizations=optimizations,
    )
    lines = [f"    {symbol} = {printer.doprint(value)}" for symbol, value in subexpressions]
    return lines, [printer.doprint(value) for value in reduced]


def _body(
    name: str,
    arguments: Sequence[Argument],
    outputs: Sequence[tuple[str, sp.MatrixBase]],
    constants: Mapping[sp.Symbol, float],
) -> tuple[list[str], list[str], list[str]]:
    """Argument names, body lines and one final expression per output entry (shared cse)."""
    if not name.isidentifier():
        raise ValidationError("kernel.name", f"{name!r} is not a Python identifier")
    printer = _Printer({"fully_qualified_modules": True, "standard": "python3"})
    arg_names, lines, replacements = _locals(arguments, {out for out, _ in outputs})
    numbers = {k: sp.Float(v) for k, v in constants.items()}
    entries: list[sp.Expr] = []
    targets: list[str] = []
    for out, expression in outputs:
        matrix = sp.Matrix(expression).xreplace(numbers).xreplace(replacements)
        # tan as sin/cos: the sine and cosine of the angle are usually needed anyway, and
        # compiled code evaluates both in one sincos call
        matrix = matrix.replace(sp.tan, lambda angle: sp.sin(angle) / sp.cos(angle))
        unknown = matrix.free_symbols - set(replacements.values())
        if unknown:
            names = ", ".join(sorted(str(s) for s in unknown))
            raise ValidationError(
                f"kernel {name}",
                f"uses symbols that are neither arguments nor constants: {names}",
            )
        cols = matrix.cols
        for index, value in enumerate(matrix):
            entries.append(value)
            targets.append(
                f"{out}[{index}]" if cols == 1 else f"{out}[{index // cols}, {index % cols}]"
            )
    shared, finals = _shared_lines(_angle_sums(entries), printer, list(replacements.values()))
    lines += shared
    lines += [f"    {target} = {value}" for target, value in zip(targets, finals, strict=True)]
    return arg_names, lines, finals


class _ArrayPrinter(NumPyPrinter):  # type: ignore[misc]  # sympy has no type information
    """numpy printer of :func:`array_function`: ``numpy.*`` calls, elementwise on arrays."""


def array_source(name: str, expressions: Sequence[sp.Expr], symbols: Sequence[sp.Symbol]) -> str:
    """Source of one numpy function of the symbols, evaluated on whole arrays.

    The same generator as the compiled kernels (:func:`generate_source`): the symbols
    become local names (any symbol name, made an identifier), common subexpressions are
    shared across all expressions, and each is printed once – here with sympy's
    ``NumPyPrinter``, so that the arguments may be arrays of states, real or complex (the
    complex-step derivatives of :mod:`pfaffian.analysis.evaluation`). The source uses only
    the name ``numpy`` (fully qualified calls), so it may be stored and executed later.

    Parameters
    ----------
    name : str
        Python identifier of the function.
    expressions : sequence of sympy.Expr
        The values, in no symbols other than ``symbols`` (parameters already substituted).
    symbols : sequence of sympy.Symbol
        The positional arguments, in order.

    Returns
    -------
    str
        ``def name(*symbols): ... return [...]``, one entry per expression.

    Raises
    ------
    ValidationError
        If an expression uses a symbol that is not an argument.
    """
    arguments = [(str(symbol), symbol) for symbol in symbols]
    arg_names, _, replacements = _locals(arguments, {"numpy"}, real=False)
    entries = [sp.sympify(e).xreplace(replacements) for e in expressions]
    unknown = set().union(*(e.free_symbols for e in entries)) - set(replacements.values())
    if unknown:
        names = ", ".join(sorted(str(s) for s in unknown))
        raise ValidationError(
            "expressions", f"use symbols that are not arguments: {names}", "substitute them first"
        )
    printer = _ArrayPrinter({"fully_qualified_modules": True, "allow_unknown_functions": False})
    lines, finals = _shared_lines(
        entries, printer, list(replacements.values()), "_cse", optimizations=None, real=False
    )
    lines.append("    return [" + ", ".join(finals) + "]")
    return f"def {name}({', '.join(arg_names)}):\n" + "\n".join(lines) + "\n"


def array_function(
    expressions: Sequence[sp.Expr], symbols: Sequence[sp.Symbol]
) -> Callable[..., list[Any]]:
    """Compile expressions to one numpy function of the symbols (:func:`array_source`).

    Parameters
    ----------
    expressions : sequence of sympy.Expr
        The values, in no symbols other than ``symbols`` (parameters already substituted).
    symbols : sequence of sympy.Symbol
        The positional arguments, in order.

    Returns
    -------
    callable
        ``f(*values) -> list`` with one entry per expression (arrays broadcast from the
        arguments; a constant expression is a number).

    Raises
    ------
    ValidationError
        If an expression uses a symbol that is not an argument.
    """
    source = array_source("array_function", expressions, symbols)
    namespace: dict[str, Any] = {"numpy": np}
    exec(compile(source, "<pfaffian.mechanics.codegen>", "exec"), namespace)
    function: Callable[..., list[Any]] = namespace["array_function"]
    return function


def _kernel_source(kernel: Kernel, constants: Mapping[sp.Symbol, float]) -> str:
    rows, cols = sp.Matrix(kernel.expression).shape
    arg_names, lines, finals = _body(
        kernel.name, kernel.arguments, [("out", kernel.expression)], constants
    )
    header_args = ", ".join(arg_names)
    if kernel.scalar:
        if (rows, cols) != (1, 1):
            raise ValidationError(f"kernel {kernel.name}", "scalar kernels must be 1×1")
        body = "\n".join(lines[:-1])
        return f"@jit\ndef {kernel.name}({header_args}):\n{body}\n    return float({finals[0]})\n"
    body = "\n".join(lines) if lines else "    pass"
    shape = f"({rows},)" if cols == 1 else f"({rows}, {cols})"
    sep = ", " if header_args else ""
    return (
        f"@jit\ndef {kernel.name}_into({header_args}{sep}out):\n{body}\n\n\n"
        f"@jit\ndef {kernel.name}({header_args}):\n"
        f"    out = np.empty({shape})\n"
        f"    {kernel.name}_into({header_args}{sep}out)\n"
        f"    return out\n"
    )


def _joint_source(kernel: JointKernel, constants: Mapping[sp.Symbol, float]) -> str:
    arg_names, lines, _ = _body(kernel.name, kernel.arguments, kernel.outputs, constants)
    params = ", ".join([*arg_names, *(out for out, _ in kernel.outputs)])
    return f"@jit_inline\ndef {kernel.name}({params}):\n" + "\n".join(lines) + "\n"


def kernel_text(kernel: Kernel | JointKernel, constants: Mapping[sp.Symbol, float]) -> str:
    """The source of one kernel's functions (see :func:`pfaffian.mechanics.codegen.
    generate_source`).

    Parameters
    ----------
    kernel : Kernel or JointKernel
        What to compile.
    constants : Mapping[sympy.Symbol, float]
        Symbols replaced by numbers (baked-in parameters).

    Returns
    -------
    str
        ``NAME_into`` and ``NAME`` of a :class:`Kernel`, or the one function of a
        :class:`JointKernel`.
    """
    if isinstance(kernel, JointKernel):
        return _joint_source(kernel, constants)
    return _kernel_source(kernel, constants)
