"""Typed declarations of what :func:`pfaffian.sim.slip_compiled.slip_loop_module` binds.

The compiled slip loop's template (``slip_compiled.py.tmpl``) imports these names in its
stub header, stripped at generation: the sizes, the slip model's kernels (prefix ``slip_``),
the rolling model's coordinate kernel (prefix ``rolling_``), its compiled controller
(``control_terms``, ``control_update``), sampled measurement (``measure``,
``rolling_dependent_start``) and assumption monitors (``closed_loop_monitors``) of
``closed_loop.py.tmpl``, and the measurement map ``rolling_state_into`` of
``rolling_map.py.tmpl`` on the rolling model (``MAP_OK``: its success outcome).
"""

import numpy as np
from numpy.typing import NDArray

from pfaffian.sim.generated_loop import control_terms as control_terms
from pfaffian.sim.loop_layout import (
    ControlLaw,
    ControlScratch,
    ControlTerms,
    ReferenceTables,
    SamplingParameters,
)

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

N_SLIP: int
N_WHEELS: int
N_ROLLING: int
B_ROLLING: int
N_FULL: int
N_INPUTS: int
PASSES: int
DIFFERENCE_STEP: float
MAP_OK: int

def slip_M_r_into(q: FloatArray, out: FloatArray) -> None: ...
def slip_bias_into(q: FloatArray, eta: FloatArray, out: FloatArray) -> None: ...
def slip_B_r_into(q: FloatArray, out: FloatArray) -> None: ...
def slip_N_into(q: FloatArray, out: FloatArray) -> None: ...
def slip_delta_M_r_into(q: FloatArray, t: float, theta: FloatArray, out: FloatArray) -> None: ...
def slip_delta_bias_into(
    q: FloatArray, eta: FloatArray, t: float, theta: FloatArray, out: FloatArray
) -> None: ...
def slip_full_coordinates_into(q: FloatArray, out: FloatArray) -> None: ...
def slip_full_velocities_into(q: FloatArray, eta: FloatArray, out: FloatArray) -> None: ...
def slip_contact_jacobian_into(q: FloatArray, out: FloatArray) -> None: ...
def slip_rolling_rows_into(q: FloatArray, out: FloatArray) -> None: ...
def slip_wheel_steer_into(q: FloatArray, out: FloatArray) -> None: ...
def rolling_full_coordinates_into(q: FloatArray, out: FloatArray) -> None: ...
def rolling_state_into(
    q_full: FloatArray,
    q_full_dot: FloatArray,
    w: FloatArray,
    restricted: IntArray,
    step: float,
    iterations: int,
    q: FloatArray,
    eta: FloatArray,
    columns: FloatArray,
    jacobian: FloatArray,
    base: FloatArray,
    moved: FloatArray,
    residual: FloatArray,
    delta: FloatArray,
    unit: FloatArray,
    normal: FloatArray,
    work: FloatArray,
) -> int: ...
def closed_loop_monitors(
    F: FloatArray,
    M: FloatArray,
    dM: FloatArray,
    w: FloatArray,
    eta_dot: FloatArray,
    work: FloatArray,
    col: FloatArray,
    X: FloatArray,
    Finv: FloatArray,
    Lam: FloatArray,
    ref_ydd: FloatArray,
    index: int,
    u: FloatArray,
    monitor: FloatArray,
) -> None: ...

# control_terms is the rolling module's kernel, declared with the closed loop's
def control_update(
    law: ControlLaw,
    reference: ReferenceTables,
    index: int,
    eta: FloatArray,
    integrals: FloatArray,
    terms: ControlTerms,
    scratch: ControlScratch,
    sample: FloatArray,
    tau: FloatArray,
) -> bool: ...
def measure(
    sampling: SamplingParameters,
    history: FloatArray,
    step: int,
    q_m: FloatArray,
    eta_m: FloatArray,
    terms: ControlTerms,
    q_dep_m: FloatArray,
) -> bool: ...
def rolling_dependent_start(q_dep: FloatArray) -> None: ...
