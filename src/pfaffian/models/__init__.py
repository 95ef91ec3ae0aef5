"""Concrete systems built only from the public core API.

:data:`MODELS` maps the names used on the command line to factories returning a
:class:`~pfaffian.mechanics.reduction.ReducedSystem`.
"""

from __future__ import annotations

from collections.abc import Callable

from pfaffian.errors import ValidationError
from pfaffian.mechanics import ReducedSystem


def _rover() -> ReducedSystem:
    from pfaffian.models.rover import lunar_rover

    return lunar_rover()


def _differential_drive() -> ReducedSystem:
    from pfaffian.models.differential_drive import differential_drive

    return differential_drive()


def _chaplygin_sleigh() -> ReducedSystem:
    from pfaffian.models.chaplygin_sleigh import chaplygin_sleigh

    return chaplygin_sleigh()


#: Model name → factory of its reduction (default parameters).
MODELS: dict[str, Callable[[], ReducedSystem]] = {
    "rover": _rover,
    "differential-drive": _differential_drive,
    "chaplygin-sleigh": _chaplygin_sleigh,
}


def model_by_name(name: str) -> ReducedSystem:
    """The reduction of a shipped model.

    Parameters
    ----------
    name : str
        One of the keys of :data:`MODELS`.

    Returns
    -------
    ReducedSystem
        The model with its default parameters.

    Raises
    ------
    ValidationError
        For an unknown name.
    """
    if name not in MODELS:
        raise ValidationError("model", f"{name!r} is not a shipped model", ", ".join(MODELS))
    return MODELS[name]()
