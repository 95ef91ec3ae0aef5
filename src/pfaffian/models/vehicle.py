"""What the experiments need to know of a vehicle, and the catalog of shipped vehicles.

A :class:`Vehicle` is data plus a few functions: its parameters with units and ranges, the
reduction for given parameter values, its uncertainty models with their runtime parameters,
which coordinates translate it, and names for the metrics and plots. Scenario files select
one by name (``name = "car"`` in ``[vehicle]``); everything downstream — references,
controllers, the compiled loop, metrics, figures — is the same code for every vehicle.
"""

from __future__ import annotations

import dataclasses
import importlib
import os
import sys
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pfaffian.errors import ValidationError
from pfaffian.models.outline import Outline
from pfaffian.models.parameters import PhysicalParameters

if TYPE_CHECKING:
    from pfaffian.mechanics import ConstrainedSystem, ReducedSystem
    from pfaffian.mechanics.contact import ContactDescription
    from pfaffian.mechanics.uncertainty import Uncertainty
    from pfaffian.models.multibody import MultibodyDescription

#: Standard gravity, m/s².
EARTH_GRAVITY_MPS2 = 9.80665


@dataclass(frozen=True)
class Parameter:
    """One vehicle parameter.

    Parameters
    ----------
    default : float
        Value when a scenario does not give it.
    unit : str
        Unit (``"m"``, ``"kg"``, ``"kg·m²"``).
    positive : bool, optional
        Whether it must be > 0 (otherwise any finite value).
    """

    default: float
    unit: str
    positive: bool = True


@dataclass(frozen=True)
class Vehicle:
    """A vehicle as the experiments see it.

    Parameters
    ----------
    name : str
        Name in scenario files and on the command line.
    description : str
        One line.
    parameters : Mapping[str, Parameter]
        Its physical parameters (the ``[vehicle]`` section of a scenario).
    reduce : callable
        ``reduce(values)`` → the :class:`~pfaffian.mechanics.ReducedSystem` with an output,
        for a complete mapping of parameter values.
    uncertainty : callable
        ``uncertainty(system, variant, values)`` → :class:`~pfaffian.mechanics.uncertainty.
        Uncertainty`, for the unrestricted system, a variant name and the runtime values.
    variants : tuple of str
        Uncertainty variants; the first is the default.
    uncertainty_defaults : Mapping[str, float]
        Default runtime uncertainty parameters.
    uncertainty_ranges : Mapping[str, tuple[float, float, str]]
        Physical range (low, high, unit) of each runtime uncertainty parameter.
    check_uncertainty : callable
        ``check_uncertainty(values)`` raises :class:`~pfaffian.errors.ValidationError` for
        inconsistent values (e.g. an amplitude larger than its mean).
    position : tuple of str
        The two restricted coordinates that translate the vehicle in the plane (also the
        position of the metrics), m.
    angles : tuple of str
        Full coordinates whose max |error| the metrics report, rad.
    torque_groups : Mapping[str, tuple[str, ...]]
        Named groups of inputs for the peak-torque metrics (``"steering"`` counts as
        steering).
    steering : tuple of str, optional
        Full coordinates of steering angles (plots).
    check_parameters : callable, optional
        ``check_parameters(values)`` for checks across parameters.
    input_units : Mapping[str, str], optional
        Unit of each input that is not a torque (N·m), e.g. ``{"F_thrust": "N"}``.
    outline : callable, optional
        ``outline(values)`` → :class:`~pfaffian.models.outline.Outline`, the top view (body,
        wheels with their steering coordinates, payload size) for parameter values; reports
        and animations draw the vehicle from it (without one they draw a point).
    multibody : callable, optional
        ``multibody(values, uncertainty)`` → :class:`~pfaffian.models.multibody.
        MultibodyDescription`, the vehicle as rigid bodies for an external engine
        (:mod:`pfaffian.plants`), from the parameter values and the runtime uncertainty
        values; ``None`` for a vehicle without one.
    gravity_mps2 : float, optional
        Gravity where the vehicle drives, m/s² (default Earth's; the lunar rover's is
        Table I's g_u).
    steering_commands : bool, optional
        Whether its quasi-velocities are η = [wheel spin rate, steering rate], so that the
        paper's steering-command reference (Remark 13) applies; it is then the default
        reference (otherwise the figure-eight output path).
    scaled_uncertainties : tuple of str, optional
        The runtime uncertainty parameters that are magnitudes (masses, amplitudes,
        inertias, friction, drag): a sweep's uncertainty scale multiplies these and no
        others (not frequencies, radii or gravity).
    derived_rates : Mapping[str, tuple[str, str]], optional
        Runtime parameters that are the product of two others, name → (amplitude,
        frequency) (the rover's printed rates of Table I): a sweep never draws them and
        rescales them with the product of their factors.
    fixed_uncertainties : tuple of str, optional
        Runtime parameters that a sweep never draws (the rover's g_u: the gravity where it
        drives).
    contact : callable, optional
        ``contact(values, uncertainty)`` → :class:`~pfaffian.mechanics.contact.
        ContactDescription`, which of its Pfaffian rows are wheel contact, for the slip
        plant (``[contact] model = "slip"``); ``None`` for a vehicle without wheels that
        can slip.
    """

    name: str
    description: str
    parameters: Mapping[str, Parameter]
    reduce: Callable[[Mapping[str, float]], ReducedSystem]
    uncertainty: Callable[[ConstrainedSystem, str, Mapping[str, float]], Uncertainty]
    variants: tuple[str, ...]
    uncertainty_defaults: Mapping[str, float]
    uncertainty_ranges: Mapping[str, tuple[float, float, str]]
    check_uncertainty: Callable[[Mapping[str, float]], object]
    position: tuple[str, str]
    angles: tuple[str, ...] = ()
    torque_groups: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    steering: tuple[str, ...] = ()
    check_parameters: Callable[[Mapping[str, float]], object] | None = None
    input_units: Mapping[str, str] = field(default_factory=dict)

    def input_unit(self, name: str) -> str:
        """Unit of an input: N·m unless :attr:`input_units` says otherwise.

        Parameters
        ----------
        name : str
            Input name (of the system's ``input_names``).

        Returns
        -------
        str
            The unit.
        """
        return self.input_units.get(name, "N·m")

    outline: Callable[[Mapping[str, float]], Outline] | None = None

    multibody: Callable[[Mapping[str, float], Mapping[str, float]], MultibodyDescription] | None = (
        None
    )
    gravity_mps2: float = EARTH_GRAVITY_MPS2
    steering_commands: bool = False
    scaled_uncertainties: tuple[str, ...] = ()
    derived_rates: Mapping[str, tuple[str, str]] = field(default_factory=dict)
    fixed_uncertainties: tuple[str, ...] = ()
    contact: Callable[[Mapping[str, float], Mapping[str, float]], ContactDescription] | None = None

    def __post_init__(self) -> None:
        named = {
            "scaled_uncertainties": self.scaled_uncertainties,
            "derived_rates": (*self.derived_rates, *sum(self.derived_rates.values(), ())),
            "fixed_uncertainties": self.fixed_uncertainties,
        }
        for attribute, names in named.items():
            unknown = sorted(set(names) - set(self.uncertainty_defaults))
            if unknown:
                raise ValidationError(
                    f"vehicle.{attribute}",
                    f"names {unknown[0]!r}, not a runtime uncertainty parameter",
                    ", ".join(self.uncertainty_defaults),
                )

    def default_parameters(self) -> dict[str, float]:
        """Every parameter at its default value.

        Returns
        -------
        dict
            Name → value.
        """
        return {name: p.default for name, p in self.parameters.items()}


def _record_parameters(record: PhysicalParameters) -> dict[str, Parameter]:
    """The :class:`Parameter` of every field of a model's parameter record."""
    kind = type(record)
    return {
        item.name: Parameter(
            getattr(record, item.name),
            kind.UNITS.get(item.name, "m"),
            positive=item.name not in kind.SIGNED,
        )
        for item in dataclasses.fields(record)
    }


def deferred(module: str, name: str) -> Callable[..., Any]:
    """A function of a symbolic module that imports the module at its first call.

    The shipped vehicles' records are numbers (``*_data`` modules, no sympy); their
    derivation, uncertainty, contact and multibody descriptions are sympy code, imported
    only when a run calls them (a cache miss, an external plant): a warm run never does.

    Parameters
    ----------
    module : str
        The module's name (in :mod:`pfaffian.models`, so that a shipped vehicle's cache key
        still recognizes it, ``experiments.case._shipped_vehicle_key``).
    name : str
        The function's name in it.

    Returns
    -------
    callable
        Calls ``module.name`` with the same arguments.
    """

    def call(*args: Any, **kwargs: Any) -> Any:
        return getattr(importlib.import_module(module), name)(*args, **kwargs)

    call.__name__ = call.__qualname__ = name
    call.__doc__ = f"``{module}.{name}``, imported at the first call."
    return call


def _rover() -> Vehicle:
    from pfaffian.models import rover_data as rd

    rover = deferred("pfaffian.models.rover", "lunar_rover")
    return Vehicle(
        name="rover",
        description="six-wheel type (1,1) lunar rover of the paper (Sec. V, Table I)",
        parameters=_record_parameters(rd.PAPER_PARAMETERS),
        reduce=lambda values: rover(rd.RoverParameters.from_mapping(values)),
        uncertainty=deferred("pfaffian.models.rover_uncertainty", "rover_uncertainty"),
        variants=rd.VARIANTS,
        uncertainty_defaults=rd.PAPER_UNCERTAINTY,
        uncertainty_ranges=rd.UNCERTAINTY_RANGES,
        check_uncertainty=rd.check_uncertainty_values,
        position=("x_b", "y_b"),
        angles=("theta", "delta_p", "delta_s"),
        torque_groups={
            "front": ("tau_psi_s", "tau_psi_p"),
            "center": ("tau_1", "tau_2"),
            "rear": ("tau_3", "tau_4"),
            "steering": ("tau_delta_s", "tau_delta_p"),
        },
        steering=("delta_p", "delta_s"),
        check_parameters=rd.RoverParameters.from_mapping,
        outline=rd.outline,
        multibody=deferred("pfaffian.models.vehicle_bodies", "rover_bodies"),
        gravity_mps2=rd.PAPER_UNCERTAINTY["g_u"],
        steering_commands=True,
        scaled_uncertainties=(
            *("m_l", "x_l_amplitude", "y_l_amplitude", "I_zl_mean", "I_zl_amplitude"),
            *("m_u_mean", "m_u_amplitude", "friction"),
        ),
        derived_rates={
            "x_l_rate_printed": ("x_l_amplitude", "x_l_frequency"),
            "y_l_rate_printed": ("y_l_amplitude", "y_l_frequency"),
            "I_zl_rate_printed": ("I_zl_amplitude", "I_zl_frequency"),
            "m_u_rate_printed": ("m_u_amplitude", "m_u_frequency"),
        },
        fixed_uncertainties=("g_u",),
        contact=deferred("pfaffian.models.contact_wheels", "rover_contact"),
    )


def _payload_vehicle(
    name: str,
    description: str,
    module: str,
    data: object,
    parameters: Mapping[str, Parameter],
    angles: tuple[str, ...],
    torque_groups: Mapping[str, tuple[str, ...]],
    steering: tuple[str, ...] = (),
    check_parameters: Callable[[Mapping[str, float]], object] | None = None,
    input_units: Mapping[str, str] | None = None,
    multibody: Callable[[Mapping[str, float], Mapping[str, float]], MultibodyDescription]
    | None = None,
    contact: Callable[[Mapping[str, float], Mapping[str, float]], ContactDescription] | None = None,
) -> Vehicle:
    """A vehicle with :mod:`pfaffian.models.planar_uncertainty`'s payload uncertainty.

    ``module`` names the symbolic module (``pfaffian.models.NAME``: the reduction
    ``NAME(values)`` and ``POSE``, the x, y, θ symbols of the body), imported when the
    vehicle is derived; ``data`` is its numbers (``NAME_data``: ``DEFAULT_PARAMETERS``,
    ``PAYLOAD_DEFAULTS``, the payload's runtime parameters for a vehicle of that size,
    ``POSE_NAMES`` and ``outline``, its top view).
    """
    from pfaffian.models import payload_data as pd

    payload = data.PAYLOAD_DEFAULTS  # type: ignore[attr-defined]
    position = data.POSE_NAMES[:2]  # type: ignore[attr-defined]
    derive = deferred(f"pfaffian.models.{module}", module)

    def uncertainty(system: ConstrainedSystem, variant: str, values: Mapping[str, float]):
        from pfaffian.models import planar_uncertainty as pu

        if variant not in pd.VARIANTS:
            raise ValidationError(
                "uncertainty.variant", f"is {variant!r}", " or ".join(pd.VARIANTS)
            )
        pose = importlib.import_module(f"pfaffian.models.{module}").POSE
        return pu.payload_uncertainty(system, pose, {**payload, **dict(values)})

    return Vehicle(
        name=name,
        description=description,
        parameters=parameters,
        reduce=derive,
        uncertainty=uncertainty,
        variants=pd.VARIANTS,
        uncertainty_defaults=dict(payload),
        uncertainty_ranges=pd.PAYLOAD_RANGES,
        check_uncertainty=pd.check_payload_values,
        position=position,
        angles=angles,
        torque_groups=torque_groups,
        steering=steering,
        check_parameters=check_parameters,
        input_units=dict(input_units or {}),
        outline=data.outline,  # type: ignore[attr-defined]
        multibody=multibody,
        scaled_uncertainties=pd.MAGNITUDES,
        contact=contact,
    )


def _car() -> Vehicle:
    from pfaffian.models import car_data

    return _payload_vehicle(
        "car",
        "type (1,1) car: Ackermann steering of the front wheels, rear-wheel drive",
        "car",
        car_data,
        _record_parameters(car_data.DEFAULT_PARAMETERS),
        angles=("theta", "delta_L", "delta_R"),
        torque_groups={"rear": ("tau_RL", "tau_RR"), "steering": ("tau_delta_L", "tau_delta_R")},
        steering=("delta_L", "delta_R"),
        check_parameters=car_data.CarParameters.from_mapping,
        multibody=deferred("pfaffian.models.vehicle_bodies", "car_bodies"),
        contact=deferred("pfaffian.models.contact_wheels", "car_contact"),
    )


def _differential_drive() -> Vehicle:
    from pfaffian.models import differential_drive_data as dd

    units = {"m": "kg", "I_z": "kg·m²", "I_w": "kg·m²"}
    return _payload_vehicle(
        "differential-drive",
        "type (2,0) differential-drive robot with wheel spin angles",
        "differential_drive",
        dd,
        {k: Parameter(v, units.get(k, "m")) for k, v in dd.DEFAULT_PARAMETERS.items()},
        angles=("theta",),
        torque_groups={"wheels": ("tau_L", "tau_R")},
    )


def _chaplygin_sleigh() -> Vehicle:
    from pfaffian.models import chaplygin_sleigh_data as cs

    units = {"m": "kg", "I_c": "kg·m²"}
    return _payload_vehicle(
        "chaplygin-sleigh",
        "knife-edge (no side-slip) planar vehicle: a glider or hovercraft idealization",
        "chaplygin_sleigh",
        cs,
        {k: Parameter(v, units.get(k, "m")) for k, v in cs.DEFAULT_PARAMETERS.items()},
        angles=("theta",),
        torque_groups={"thrust": ("F_thrust",), "yaw": ("M_yaw",)},
        input_units={"F_thrust": "N"},
    )


_FACTORIES: dict[str, Callable[[], Vehicle]] = {
    "rover": _rover,
    "car": _car,
    "differential-drive": _differential_drive,
    "chaplygin-sleigh": _chaplygin_sleigh,
}

#: Names of the shipped vehicles.
VEHICLE_NAMES = tuple(_FACTORIES)

_BUILT: dict[str, Vehicle] = {}


def register_vehicle(vehicle: Vehicle) -> Vehicle:
    """Make a vehicle of your own selectable by name (``[vehicle] name = "NAME"`` in scenarios).

    Parameters
    ----------
    vehicle : Vehicle
        The description; its ``name`` must not be a shipped vehicle's.

    Returns
    -------
    Vehicle
        The same object.

    Raises
    ------
    ValidationError
        If it is not a :class:`Vehicle` or its name is a shipped vehicle's.
    """
    if not isinstance(vehicle, Vehicle):
        raise ValidationError("vehicle", f"is {type(vehicle).__name__}", "a Vehicle")
    if vehicle.name in _FACTORIES or ":" in vehicle.name:
        raise ValidationError(
            "vehicle.name", f"{vehicle.name!r} is a shipped vehicle or contains ':'", "a new name"
        )
    _BUILT[vehicle.name] = vehicle
    return vehicle


@contextmanager
def module_search_path(folder: str | os.PathLike[str] | None) -> Iterator[None]:
    """Search ``folder`` first for modules imported inside the block.

    ``sys.path`` is restored on exit (modules imported meanwhile stay imported), so loading a
    user's vehicle module leaves no trace on the module search path.

    Parameters
    ----------
    folder : path-like or None
        The folder (``None``: no change).
    """
    entry = None if folder is None else str(Path(folder).resolve())
    if entry is None or entry in sys.path:
        yield
        return
    sys.path.insert(0, entry)
    try:
        yield
    finally:
        if entry in sys.path:
            sys.path.remove(entry)


def _import_vehicle(spec: str) -> Vehicle:
    """``"module:attribute"`` → the Vehicle (or a factory of one) at that attribute."""
    module_name, _, attribute = spec.partition(":")
    try:
        module = importlib.import_module(module_name)
    except SyntaxError as error:
        where = f"{Path(error.filename or module_name).name} line {error.lineno}"
        raise ValidationError(
            "model", f"module {module_name!r} has a syntax error ({error.msg}, {where})"
        ) from None
    except ModuleNotFoundError as error:  # the module, or a module it imports
        message = f"cannot import {module_name!r} ({error})"
        raise ValidationError("model", message, "NAME or module:attribute") from None
    except Exception as error:  # a module of the user's raised on import: report, do not crash
        raise ValidationError(
            "model", f"importing {module_name!r} failed ({type(error).__name__}: {error})"
        ) from None
    if not hasattr(module, attribute):
        raise ValidationError(
            "model",
            f"module {module_name!r} has no attribute {attribute!r}",
            "module:attribute of a Vehicle",
        )
    vehicle = getattr(module, attribute)
    if callable(vehicle) and not isinstance(vehicle, Vehicle):
        try:
            vehicle = vehicle()
        except Exception as error:  # a factory of the user's: report, do not crash
            raise ValidationError(
                "model", f"calling {spec} failed ({type(error).__name__}: {error})"
            ) from None
    if not isinstance(vehicle, Vehicle):
        raise ValidationError(
            "model",
            f"{spec!r} is a {type(vehicle).__name__}, not a Vehicle",
            "module:attribute of a Vehicle",
        )
    return vehicle


def vehicle_by_name(name: str) -> Vehicle:
    """A shipped or registered vehicle, or one imported from ``"module:attribute"``.

    Parameters
    ----------
    name : str
        One of :data:`VEHICLE_NAMES`, a name given to :func:`register_vehicle`, or
        ``"module:attribute"`` naming a :class:`Vehicle` (or a function returning one) in an
        importable module (scenario files resolve the module next to the file first).

    Returns
    -------
    Vehicle
        Its description.

    Raises
    ------
    ValidationError
        For an unknown name (field ``model``).
    """
    if not isinstance(name, str):
        raise ValidationError("model", f"is {name!r}", ", ".join(VEHICLE_NAMES))
    if name not in _BUILT:
        if name in _FACTORIES:
            _BUILT[name] = _FACTORIES[name]()
        elif ":" in name:
            _BUILT[name] = _import_vehicle(name)
        else:
            known = ", ".join([*VEHICLE_NAMES, *(n for n in _BUILT if n not in _FACTORIES)])
            raise ValidationError("model", f"is {name!r}", f"{known} or module:attribute")
    return _BUILT[name]
