"""Turn sympy expressions into fast numeric kernels (the *compile* stage).

Each :class:`Kernel` is a sympy matrix together with the named argument vectors it reads
(``q``, ``eta``, ``t``, ``theta`` ...). :func:`generate_source` writes one Python module:
common subexpressions are eliminated across the whole matrix, every entry becomes one line of
scalar ``math`` code, and each kernel comes in two forms::

    NAME_into(arg1, arg2, ..., out)   # writes into a preallocated array, no allocation
    NAME(arg1, arg2, ...)             # allocates and returns the array (or a float)

With the ``"numba"`` backend every function is decorated with
``numba.njit(cache=True, nogil=True)``, so the kernels can be called from other compiled code
(the closed loop), their machine code is cached on disk, and they release the GIL (a long
run's reference thread and writer thread overlap the loop, :mod:`pfaffian.sim.streaming`);
a :class:`JointKernel` is also inlined into the compiled code that calls it. The ``"python"``
backend runs the same source as plain Python.

:func:`load_module` keeps generated modules in a cache directory keyed by a hash of the
source, so a second process imports the module (and numba's cached machine code) instead of
redoing any symbolic work. The directory is ``$PFAFFIAN_CACHE_DIR`` or
``~/.cache/pfaffian``. Stored sources carry a SHA-256 of their text: a damaged entry (a
crash, a full disk, a stray edit) is detected, removed and rebuilt instead of imported.

This module does not import sympy: the records (:class:`Kernel`, :class:`JointKernel`), the
templates, the cache and :func:`load_module` are all a warm process needs. The symbolic half
(printing a kernel for :func:`generate_source`; :func:`array_source`, :func:`array_function`)
is in :mod:`pfaffian.mechanics.kernel_source`, imported when first needed.
"""

from __future__ import annotations

import hashlib
import importlib.util
import io
import logging
import os
import pickletools
import sys
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, TypeAlias

from pfaffian._lazy import lazy_exports
from pfaffian.errors import ValidationError
from pfaffian.files import atomic_write

if TYPE_CHECKING:
    import sympy as sp

    from pfaffian.mechanics.kernel_source import array_function as array_function
    from pfaffian.mechanics.kernel_source import array_source as array_source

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
Argument: TypeAlias = "tuple[str, tuple[sp.Symbol, ...] | sp.Symbol] | Solved"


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
        "    jit = numba.njit(cache=True, error_model='numpy', nogil=True)",
        "    jit_inline = numba.njit(",
        "        cache=True, error_model='numpy', inline='always', nogil=True",
        "    )",
        "else:",
        "    def jit(function):",
        "        return function",
        "    jit_inline = jit",
        "",
    ]
    if kernels:  # sympy: only for kernels to print (a cached model has its source)
        from pfaffian.mechanics.kernel_source import kernel_text

        parts += [kernel_text(k, constants) for k in kernels]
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


def fingerprint(*parts: object) -> str:
    """Stable hash of symbolic objects, used as a cache key.

    Sympy objects are hashed through ``srepr``, anything else through ``repr``. Without sympy
    imported no part can be a sympy object, so a warm process hashes its sources without
    importing it.

    Parameters
    ----------
    *parts : object
        Sympy objects or plain values.

    Returns
    -------
    str
        A hexadecimal SHA-256 digest.
    """
    sympy = sys.modules.get("sympy")
    digest = hashlib.sha256()
    for part in parts:
        symbolic = sympy is not None and isinstance(part, sympy.Basic | sympy.MatrixBase)
        text = sympy.srepr(part) if sympy is not None and symbolic else repr(part)
        digest.update(text.encode())
        digest.update(b"\x00")
    return digest.hexdigest()


#: The symbolic names, read from :mod:`pfaffian.mechanics.kernel_source` on first use (PEP 562).
_SYMBOLIC = dict.fromkeys(("array_function", "array_source"), "pfaffian.mechanics.kernel_source")
__getattr__ = lazy_exports(__name__, _SYMBOLIC)[0]
