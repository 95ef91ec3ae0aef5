"""Turn sympy expressions into fast numeric kernels (the *compile* stage).

Each :class:`Kernel` is a sympy matrix together with the named argument vectors it reads
(``q``, ``eta``, ``t``, ``theta`` ...). :func:`generate_source` writes one Python module:
common subexpressions are eliminated across the whole matrix, every entry becomes one line of
scalar ``math`` code, and each kernel comes in two forms::

    NAME_into(arg1, arg2, ..., out)   # writes into a preallocated array, no allocation
    NAME(arg1, arg2, ...)             # allocates and returns the array (or a float)

With the ``"numba"`` backend every function is decorated with ``numba.njit(cache=True)``,
so the kernels can be called from other compiled code (the closed loop) and their machine
code is cached on disk; a :class:`JointKernel` is also inlined into the compiled code that
calls it. The ``"python"`` backend runs the same source as plain Python.

:func:`load_module` keeps generated modules in a cache directory keyed by a hash of the
source, so a second process imports the module (and numba's cached machine code) instead of
redoing any symbolic work. The directory is ``$PFAFFIAN_CACHE_DIR`` or
``~/.cache/pfaffian``. Stored sources carry a SHA-256 of their text: a damaged entry (a
crash, a full disk, a stray edit) is detected, removed and rebuilt instead of imported.
"""

from __future__ import annotations

import builtins
import hashlib
import importlib.util
import io
import keyword
import logging
import os
import pickletools
import re
import sys
import tempfile
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import sympy as sp
from sympy.printing.numpy import NumPyPrinter
from sympy.printing.precedence import precedence
from sympy.printing.pycode import PythonCodePrinter

from pfaffian.errors import ValidationError
from pfaffian.files import atomic_write

LOG = logging.getLogger(__name__)

#: Bump when the generated code changes shape, so that old cache entries are not reused.
CODEGEN_VERSION = "3"


def _derivation_code_hash() -> str:
    """Hash of the sources and templates of ``pfaffian.mechanics``: an edit invalidates caches."""
    digest = hashlib.sha256(CODEGEN_VERSION.encode())
    here = Path(__file__).parent
    for path in sorted([*here.glob("*.py"), *here.glob("*.py.tmpl")]):
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


#: Part of every description key (see :func:`cached_source`).
DERIVATION_CODE_HASH = _derivation_code_hash()

BACKENDS = ("numba", "python")


@dataclass(frozen=True)
class Solved:
    """Symbols a kernel computes from its arguments instead of receiving them.

    In the argument list of a :class:`Kernel` or :class:`JointKernel`, after the arguments
    it reads: the kernel's body binds ``name = call`` (``call`` a function of the module,
    e.g. the dependent coordinates of an implicit ι_Q solved from ``q``) and reads
    ``symbols`` from its entries; the generated function has no parameter for it.

    Parameters
    ----------
    name : str
        The local array's name.
    call : str
        The expression that computes it (arguments named as in the kernel).
    symbols : tuple of sympy.Symbol
        The symbols read from its entries.
    """

    name: str
    call: str
    symbols: tuple[sp.Symbol, ...]


#: One argument of a kernel: a vector of symbols, a scalar symbol or a :class:`Solved` vector.
Argument = tuple[str, tuple[sp.Symbol, ...] | sp.Symbol] | Solved


@dataclass(frozen=True)
class Kernel:
    """A matrix expression to compile, with its argument vectors.

    Parameters
    ----------
    name : str
        Function name in the generated module (a Python identifier).
    arguments : tuple of (str, tuple of sympy.Symbol or sympy.Symbol) or Solved
        Ordered arguments: a name and the symbols read from the entries of a vector, or a
        name and one symbol for a scalar argument (such as the time t); a :class:`Solved`
        entry is computed in the body from the arguments before it.
    expression : sympy.Matrix
        The value. A 1×1 matrix with ``scalar=True`` returns a float; a column vector
        returns a 1-D array; anything else a 2-D array.
    scalar : bool
        Return a float instead of an array (1×1 expressions only).
    """

    name: str
    arguments: tuple[Argument, ...]
    expression: sp.Matrix
    scalar: bool = False


def cache_directory() -> Path:
    """Directory of generated modules: ``$PFAFFIAN_CACHE_DIR`` or ``~/.cache/pfaffian``.

    Returns
    -------
    pathlib.Path
        The directory (created if missing).
    """
    root = os.environ.get("PFAFFIAN_CACHE_DIR") or str(Path.home() / ".cache" / "pfaffian")
    path = Path(root) / "kernels"
    path.mkdir(parents=True, exist_ok=True)
    return path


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


@dataclass(frozen=True)
class JointKernel:
    """Several matrices computed by one function with common subexpressions shared.

    Generates ``NAME(arg1, ..., out_1, ..., out_k)`` writing every output; used where a
    compiled loop needs many model terms at the same state (one call, trigonometric
    functions of the state evaluated once). With the numba backend the function is inlined
    into the compiled code that calls it (``inline="always"``, at numba-IR level): no call
    with a dozen array arguments at every evaluation.

    Parameters
    ----------
    name : str
        Function name.
    arguments : tuple of (str, tuple of sympy.Symbol or sympy.Symbol) or Solved
        As for :class:`Kernel`.
    outputs : tuple of (str, sympy.Matrix)
        Output array names (the function's trailing parameters) and their values.
    """

    name: str
    arguments: tuple[Argument, ...]
    outputs: tuple[tuple[str, sp.Matrix], ...]


def _joint_source(kernel: JointKernel, constants: Mapping[sp.Symbol, float]) -> str:
    arg_names, lines, _ = _body(kernel.name, kernel.arguments, kernel.outputs, constants)
    params = ", ".join([*arg_names, *(out for out, _ in kernel.outputs)])
    return f"@jit_inline\ndef {kernel.name}({params}):\n" + "\n".join(lines) + "\n"


#: The lines that open and close a template's stub header (see :func:`read_template`).
STUB_HEADER = (
    "# --- stub header: stripped at generation (the generated module defines these names) ---",
    "# --- end of stub header ---",
)


def read_template(path: Path) -> str:
    """Source of a template appended to generated modules, without its stub header.

    A template (``*.py.tmpl``) is Python that calls kernels of the module it is appended to.
    Its stub header imports those names from typed declarations (``generated.pyi``) so that
    ruff and mypy check the template; the lines from the first line of
    :data:`STUB_HEADER` to the second are removed here, and the names resolve to the
    generated module's own.

    Parameters
    ----------
    path : pathlib.Path
        The template.

    Returns
    -------
    str
        The source to append.

    Raises
    ------
    ValidationError
        If the template has no stub header.
    """
    text = path.read_text()
    opening, closing = STUB_HEADER
    start, end = text.find(opening + "\n"), text.find(closing + "\n")
    if start < 0 or end < start:
        raise ValidationError("template", f"{path.name} has no stub header", "\n".join(STUB_HEADER))
    return text[:start] + text[end + len(closing) + 1 :]


def generate_source(
    kernels: Sequence[Kernel | JointKernel],
    constants: Mapping[sp.Symbol, float] | None = None,
    extra: str = "",
    title: str = "generated kernels",
) -> str:
    """Python source of a module holding the kernels.

    Parameters
    ----------
    kernels : sequence of Kernel or JointKernel
        What to compile.
    constants : Mapping[sympy.Symbol, float], optional
        Symbols replaced by numbers before code generation (baked-in parameters).
    extra : str, optional
        Further source appended verbatim (e.g. a compiled closed loop using the kernels).
    title : str, optional
        Text of the module docstring.

    Returns
    -------
    str
        The module source; it reads the global ``BACKEND`` set by :func:`load_module`.
    """
    constants = dict(constants or {})
    parts = [
        f'"""{title} (pfaffian codegen v{CODEGEN_VERSION}, derivation code '
        f'{DERIVATION_CODE_HASH}; do not edit)."""',
        "import math",
        "import numpy as np",
        "",
        "if BACKEND == 'numba':",
        "    import numba",
        "    jit = numba.njit(cache=True, error_model='numpy')",
        "    jit_inline = numba.njit(cache=True, error_model='numpy', inline='always')",
        "else:",
        "    def jit(function):",
        "        return function",
        "    jit_inline = jit",
        "",
    ]
    parts += [
        _joint_source(k, constants) if isinstance(k, JointKernel) else _kernel_source(k, constants)
        for k in kernels
    ]
    if extra:
        parts.append(extra)
    return "\n\n".join(parts) + "\n"


def load_module(source: str, backend: str = "numba", cache: bool = True) -> ModuleType:
    """Write ``source`` to the cache directory (atomically) and import it.

    Parameters
    ----------
    source : str
        Module source from :func:`generate_source`.
    backend : {"numba", "python"}
        Backend the module's ``jit`` decorator uses.
    cache : bool, optional
        Keep the file in the cache directory (``False``: a private temporary directory,
        removed when the process exits, so numba caching is also disabled in effect).

    Returns
    -------
    types.ModuleType
        The imported module.
    """
    if backend not in BACKENDS:
        raise ValidationError("backend", f"is {backend!r}", " or ".join(BACKENDS))
    digest = hashlib.sha256(source.encode()).hexdigest()[:20]
    module_name = f"pfaffian_kernels_{digest}_{backend}"
    if module_name in sys.modules:
        return sys.modules[module_name]
    directory = cache_directory() if cache else _private_directory()
    path = directory / f"{module_name}.py"
    text = f"BACKEND = {backend!r}\n" + source
    if not path.exists() or path.read_bytes() != text.encode():
        _write_text(path, text)
    if backend == "numba":
        _drop_damaged_machine_code(directory, module_name)
    spec = importlib.util.spec_from_file_location(module_name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[module_name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[module_name]
        raise
    return module


def _pickles(data: bytes) -> int | None:
    """How many complete pickles ``data`` holds back to back, ``None`` if it is damaged."""
    stream = io.BytesIO(data)
    count = 0
    try:
        while stream.tell() < len(data):
            for _ in pickletools.genops(stream):
                pass
            count += 1
    except Exception:  # truncated or garbled: any decoding error means damage
        return None
    return count


def _drop_damaged_machine_code(directory: Path, module_name: str) -> None:
    """Remove numba's cached machine code of a module if any of its files is damaged.

    numba reads ``NAME.*.nbi`` (two pickles: version, index) and ``NAME.*.nbc`` (one
    pickle each) lazily, at a kernel's first call, and fails there on a damaged file. This
    checks their pickle structure before the import, so numba compiles afresh instead.
    """
    files = sorted((directory / "__pycache__").glob(f"{module_name}.*.nb[ic]"))
    for file in files:
        try:
            found = _pickles(file.read_bytes())
        except OSError:
            found = None
        if found != (2 if file.suffix == ".nbi" else 1):
            LOG.warning("numba's cached machine code of %s is damaged; recompiling", module_name)
            for stale in files:
                stale.unlink(missing_ok=True)
            return


def _write_text(path: Path, text: str) -> None:
    atomic_write(path, lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))


_PRIVATE: list[tempfile.TemporaryDirectory[str]] = []


def _private_directory() -> Path:
    """One temporary directory per process for uncached modules, removed at exit."""
    if not _PRIVATE:
        _PRIVATE.append(tempfile.TemporaryDirectory(prefix="pfaffian-"))
    return Path(_PRIVATE[0].name)


def _checksum(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def cached_source(key: str) -> str | None:
    """Source stored under a description key by :func:`store_source`, if any.

    Entries are also keyed by :data:`DERIVATION_CODE_HASH`, so editing the derivation code
    invalidates them.

    Parameters
    ----------
    key : str
        Hash of a model description (not of the source).

    Returns
    -------
    str or None
        The stored source, or ``None`` on a cache miss or a damaged entry (which is
        removed, so that it is rebuilt).
    """
    path = _source_path(key)
    try:
        header, _, source = path.read_text(encoding="utf-8").partition("\n")
    except FileNotFoundError:
        return None
    except (OSError, UnicodeDecodeError):
        header, source = "", ""
    if header == f"# sha256 {_checksum(source)}":
        return source
    LOG.warning("kernel cache entry %s is damaged; rebuilding it", path.name)
    path.unlink(missing_ok=True)
    return None


def _source_path(key: str) -> Path:
    return cache_directory() / f"source_{key[:32]}_{DERIVATION_CODE_HASH}.py.txt"


def store_source(key: str, source: str) -> None:
    """Store generated source under a description key (atomic write).

    Parameters
    ----------
    key : str
        Hash of the model description.
    source : str
        Generated module source.
    """
    _write_text(_source_path(key), f"# sha256 {_checksum(source)}\n{source}")
