"""Typed declarations of what :func:`pfaffian.sim.compiled.compile_plant_model` generates.

The closed-loop template (``closed_loop.py.tmpl``) imports these names in its stub header,
stripped at generation: the model's sizes as compile-time constants and the joint kernel
``loop_terms`` (q_dep: the dependent coordinates of an implicit ι_Q, empty for an explicit
one), whose trailing parameters are :data:`pfaffian.sim.loop_layout.LOOP_TERMS`
(a test checks the two agree).
"""

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

N_COORDINATES: int
N_ETA: int
N_INPUTS: int
N_FULL: int

def loop_terms(
    q: FloatArray,
    q_dep: FloatArray,
    eta: FloatArray,
    t: float,
    theta: FloatArray,
    y: FloatArray,
    F: FloatArray,
    w: FloatArray,
    M: FloatArray,
    bias: FloatArray,
    B: FloatArray,
    dM: FloatArray,
    dbias: FloatArray,
    N: FloatArray,
) -> None: ...
def control_terms(
    q: FloatArray,
    eta: FloatArray,
    y: FloatArray,
    F: FloatArray,
    w: FloatArray,
    M: FloatArray,
    bias: FloatArray,
    B: FloatArray,
) -> None: ...
def control_terms_at(
    q: FloatArray,
    q_dep: FloatArray,
    eta: FloatArray,
    y: FloatArray,
    F: FloatArray,
    w: FloatArray,
    M: FloatArray,
    bias: FloatArray,
    B: FloatArray,
) -> None: ...
def loop_inclusion_into(q: FloatArray, q_dep: FloatArray, out: FloatArray) -> None: ...
def loop_velocities_into(
    q: FloatArray, q_dep: FloatArray, eta: FloatArray, out: FloatArray
) -> None: ...
