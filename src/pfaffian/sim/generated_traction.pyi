"""Typed declarations of what the traction template (``traction_allocation.py.tmpl``) defines.

:mod:`pfaffian.sim.compiled` puts the template in front of ``closed_loop.py.tmpl`` in a model's
generated module; the closed-loop template imports these names in its stub header (stripped at
generation), so they resolve to the generated module's own.
"""

import numpy as np
from numpy.typing import NDArray

from pfaffian.sim.traction_layout import WheelAllocation

FloatArray = NDArray[np.float64]

def allocate_wheels(
    allocation: WheelAllocation, B: FloatArray, b: FloatArray, tau: FloatArray, a_n: float
) -> bool: ...
def reference_lateral(y_dot: FloatArray, y_ddot: FloatArray, index: int) -> float: ...
