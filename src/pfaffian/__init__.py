"""pfaffian: robust optimal output-tracking control of constrained mechanical systems.

The pipeline runs in one direction (see ``DESIGN.md``)::

    describe -> reduce -> compile -> (plant, controller, reference) -> simulate -> result

``pfaffian.mechanics`` describes and reduces a system with Pfaffian constraints,
``pfaffian.analysis`` studies its control properties, ``pfaffian.control`` holds the
optimal sliding-mode tracker, ``pfaffian.sim`` simulates it, ``pfaffian.models`` holds
concrete vehicles and ``pfaffian.experiments`` the paper reproduction and sweeps;
``pfaffian.interop`` reads models written with ``sympy.physics.mechanics`` and exports the
tracker's error dynamics and closed loop to python-control.
"""

from pfaffian.errors import PfaffianError, ValidationError

__all__ = ["PfaffianError", "ValidationError", "__version__"]
__version__ = "0.1.0"
