"""The numeric pieces of an implicit reduction, generated once and kept in the kernel cache.

:class:`~pfaffian.mechanics.implicit.ImplicitReduction` evaluates φ, ∂φ/∂q̂, M̂, Â, ĝ, B̂
(and W, h for a description in Kane form) and the derivatives ∂Â/∂q̂_k, ∂M̂/∂q̂_k at
points. On a bicycle, differentiating and printing these costs most of a process's start-up
(~8 s of CPU), so the generated source is stored in the kernel cache of
:mod:`pfaffian.mechanics.codegen` — keyed by the description's fingerprint and the code of
``pfaffian.mechanics``, with a SHA-256 of its text, a damaged entry being removed and rebuilt
(:func:`~pfaffian.mechanics.codegen.cached_source`).

The kernels are numpy code from :func:`~pfaffian.mechanics.codegen.array_source` (not the
scalar ``math`` code of the compiled models): every function accepts complex arguments,
which the complex-step derivatives of :mod:`pfaffian.analysis.linearization` need.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import sympy as sp

from pfaffian.mechanics.codegen import array_source, cached_source, store_source
from pfaffian.mechanics.system import fingerprint

LOG = logging.getLogger(__name__)

#: Bump when the generated source changes shape, so that old cache entries are not reused.
KERNEL_VERSION = "2"


@dataclass(frozen=True)
class Piece:
    """One matrix to generate.

    Parameters
    ----------
    name : str
        Python identifier of the kernel.
    matrix : sympy.MatrixBase
        Expressions in ``arguments`` and the parameters.
    arguments : tuple of sympy.Symbol
        The entries of the kernel's one argument vector.
    derivative : {"", "plain", "symmetric"}
        Empty for the matrix itself; otherwise the kernel returns ∂X/∂a_k for every
        argument a_k, stacked (n_args, rows, cols) — ``"symmetric"`` differentiates the
        upper triangle only.
    """

    name: str
    matrix: sp.MatrixBase
    arguments: tuple[sp.Symbol, ...]
    derivative: str = ""


def _function_source(name: str, expressions: sp.Matrix, arguments: Sequence[sp.Symbol]) -> str:
    return array_source(name, list(expressions), list(arguments))


def piece_source(piece: Piece, parameters: dict[sp.Symbol, float]) -> str:
    """Numpy source of one piece, with its shape (and derivative layout) as module data.

    Parameters
    ----------
    piece : Piece
        What to generate.
    parameters : dict
        Parameter values, substituted before differentiating.

    Returns
    -------
    str
        Python source defining ``<name>`` and entries of ``SHAPES`` (and ``LAYOUT``).
    """
    values = {k: sp.Float(v) for k, v in parameters.items()}
    matrix = sp.Matrix(piece.matrix).xreplace(values)
    rows, cols = matrix.shape
    lines = [f"SHAPES[{piece.name!r}] = {(rows, cols)!r}"]
    if not piece.derivative:
        return _function_source(piece.name, matrix, piece.arguments) + "\n".join(lines) + "\n"
    symmetric = piece.derivative == "symmetric"
    entries = [(i, j) for i in range(rows) for j in range(cols) if not symmetric or j >= i]
    present = [k for k, a in enumerate(piece.arguments) if matrix.has(a)]
    lines.append(f"LAYOUT[{piece.name!r}] = ({present!r}, {entries!r}, {symmetric!r})")
    if not present:
        return "\n".join(lines) + "\n"
    stacked = sp.Matrix(
        [[matrix[i, j].diff(piece.arguments[k]) for i, j in entries] for k in present]
    )
    return _function_source(piece.name, stacked, piece.arguments) + "\n".join(lines) + "\n"


class Kernels:
    """Evaluate the generated pieces at points (real or complex).

    Parameters
    ----------
    namespace : dict
        The executed module: its functions, ``SHAPES`` and ``LAYOUT``.
    """

    def __init__(self, namespace: dict[str, Any]) -> None:
        self._namespace = namespace
        self.shapes: dict[str, tuple[int, int]] = namespace["SHAPES"]
        self._layout: dict[str, tuple[list[int], list[tuple[int, int]], bool]] = namespace["LAYOUT"]

    def evaluate(self, name: str, point: np.ndarray) -> np.ndarray:
        """The matrix ``name`` at ``point``.

        Parameters
        ----------
        name : str
            A piece without derivative.
        point : numpy.ndarray
            The argument vector.

        Returns
        -------
        numpy.ndarray
            Of the piece's shape; complex for a complex point.
        """
        dtype = complex if np.iscomplexobj(point) else float
        entries = self._namespace[name](*point)
        return np.array(entries, dtype=dtype).reshape(self.shapes[name])

    def derivatives(self, name: str, point: np.ndarray) -> np.ndarray:
        """∂X/∂a_k stacked over the arguments: (n_args, rows, cols).

        Parameters
        ----------
        name : str
            A piece with a derivative.
        point : numpy.ndarray
            The argument vector.

        Returns
        -------
        numpy.ndarray
            The derivatives; complex for a complex point.
        """
        present, entries, symmetric = self._layout[name]
        rows, cols = self.shapes[name]
        dtype = complex if np.iscomplexobj(point) else float
        out = np.zeros((len(point), rows, cols), dtype=dtype)
        if present:
            values = np.array(self._namespace[name](*point), dtype=dtype)
            values = values.reshape(len(present), len(entries))
            row_index = np.array([i for i, _ in entries], dtype=int)
            col_index = np.array([j for _, j in entries], dtype=int)
            for row, k in enumerate(present):
                out[k, row_index, col_index] = values[row]
                if symmetric:
                    out[k, col_index, row_index] = values[row]
        return out


def kernel_key(
    description: str, holonomic: sp.MatrixBase, dependent: Sequence[str], kane_form: bool
) -> str:
    """The cache key of an implicit reduction's pieces.

    Parameters
    ----------
    description : str
        The fingerprint of the description.
    holonomic : sympy.MatrixBase
        The holonomic constraint functions.
    dependent : sequence of str
        The names of the dependent coordinates.
    kane_form : bool
        Whether the description is in Kane form.

    Returns
    -------
    str
        A hexadecimal digest.
    """
    return fingerprint(
        "implicit kernels", KERNEL_VERSION, description, holonomic, list(dependent), kane_form
    )


def has_cached_pieces(key: str) -> bool:
    """Whether the pieces stored under ``key`` are in the cache, intact.

    Parameters
    ----------
    key : str
        From :func:`kernel_key`.

    Returns
    -------
    bool
        ``True`` if :func:`load_kernels` would not generate them.
    """
    return cached_source(key) is not None


def load_kernels(
    key: str,
    pieces: Callable[[], list[Piece]],
    parameters: dict[sp.Symbol, float],
    name: str = "model",
    cache: bool = True,
) -> Kernels:
    """Generate the pieces, or load their source from the kernel cache.

    Parameters
    ----------
    key : str
        From :func:`kernel_key`.
    pieces : callable
        ``pieces() -> list[Piece]``; called only on a cache miss.
    parameters : dict
        Parameter values substituted into the pieces.
    name : str, optional
        What is generated, for the announcement of a miss (log level INFO).
    cache : bool, optional
        Use the disk cache.

    Returns
    -------
    Kernels
        The executed module.
    """
    source = cached_source(key) if cache else None
    if source is None:
        LOG.info("deriving the kernels of the %s model — first run (cached afterwards)", name)
        parts = ["SHAPES = {}", "LAYOUT = {}"]
        parts += [piece_source(piece, parameters) for piece in pieces()]
        source = "\n\n".join(parts) + "\n"
        if cache:
            store_source(key, source)
    namespace: dict[str, Any] = {"numpy": np}  # array_source calls numpy.sin, numpy.pi, …
    exec(compile(source, f"<pfaffian implicit kernels {key[:12]}>", "exec"), namespace)
    return Kernels(namespace)
