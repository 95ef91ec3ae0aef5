"""The names of the metrics and scenario keys that earlier versions wrote, and their names now.

Small tables, read wherever stored metrics come back: ``*_metrics.json``
(:meth:`pfaffian.sim.metrics.Metrics.from_report`), the tables of a sweep folder
(:func:`pfaffian.experiments.sweep_store.load_cases`, ``consolidate``) and the report
options in a sweep specification or its ``sweep.json`` (``chattering_metric``); and
wherever scenario keys are read: a scenario's sections (``schema.Field.aliases``, from
:data:`RENAMED_KEYS`), sweep axes and the columns of a sweep table (:data:`RENAMED_AXES`).
A base module (no numpy, no model) so that the sweep's orchestrating process may read it.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

#: Names of metrics written by earlier versions → their names now. The old names ended in
#: ``_Nm`` although the inputs of a vehicle may be forces (N), so the metrics of the inputs
#: carry no unit in their names; :attr:`pfaffian.sim.metrics.Metrics.units` holds them
#: (the vehicle's ``input_units``).
RENAMED: dict[str, str] = {
    "peak_torque_Nm": "peak_input",
    "peak_wheel_torque_Nm": "peak_wheel_input",
    "peak_steering_torque_Nm": "peak_steering_input",
    "chattering_Nm": "chattering_rms",
    "chattering_peak_Nm": "chattering_peak",
}


#: Keys of the scenario sections that earlier versions read → their names now, per
#: section. The motor limits said N·m although an input may be a force (the sleigh's
#: thrust, N); a limit is in its input's unit (the vehicle's ``input_units``).
RENAMED_KEYS: dict[str, dict[str, str]] = {
    "actuators": {
        "torque_limit_Nm": "input_limit",
        "rate_limit_Nm_per_s": "input_rate_limit_per_s",
    },
}
#: The same as sweep axes and columns of a sweep table (``section.key``).
RENAMED_AXES: dict[str, str] = {
    f"{section}.{old}": f"{section}.{new}"
    for section, keys in RENAMED_KEYS.items()
    for old, new in keys.items()
}


def current_name(name: str) -> str:
    """The name now of a metric, or of a flattened column, written by an earlier version.

    Parameters
    ----------
    name : str
        A metric name (``chattering_Nm``), a column of a sweep table
        (``peak_torque_Nm_front``, ``actuators.torque_limit_Nm``) or a dotted key
        (``peak_torque_Nm.front``).

    Returns
    -------
    str
        The name with :data:`RENAMED` or :data:`RENAMED_AXES` applied (``chattering_rms``,
        ``peak_input_front``, ``actuators.input_limit``, ``peak_input.front``); any other
        name unchanged.

    Examples
    --------
    >>> current_name("peak_torque_Nm_front"), current_name("max_position_error_m")
    ('peak_input_front', 'max_position_error_m')
    """
    if name in RENAMED_AXES:
        return RENAMED_AXES[name]
    for old, new in RENAMED.items():
        if name == old or name.startswith((f"{old}_", f"{old}.")):
            return new + name[len(old) :]
    return name


def current_names(record: Mapping[str, Any]) -> dict[str, Any]:
    """A record (``metrics.json``, a row of a sweep table) with :func:`current_name` keys.

    Parameters
    ----------
    record : mapping
        Keys as written; a ``units`` entry that is a mapping is renamed too.

    Returns
    -------
    dict
        The same values under the current names.
    """
    renamed = {current_name(key): value for key, value in record.items()}
    if isinstance(renamed.get("units"), Mapping):
        renamed["units"] = current_names(renamed["units"])
    return renamed
