"""Baseline (a): a straightforward numpy implementation of the paper's closed loop.

This is the typical Python approach, kept only as the benchmark baseline: the reduced
rover and its uncertainty are turned into numpy functions with ``sympy.lambdify``, and a
Python loop does explicit Euler with numpy linear algebra at every step (``np.linalg.solve``
for F and the mass matrix, ``np.linalg.pinv`` for the allocation). Same algorithm as the
library's tracker (OPID/ORS with the boundary layer), same reference table, same initial
state, so the trajectories agree with the library's to round-off.
"""

from __future__ import annotations

import math
import time

import numpy as np
import sympy as sp

from pfaffian.experiments.case import Case
from pfaffian.mechanics.uncertainty import reduce_uncertainty
from pfaffian.models.rover import lunar_rover
from pfaffian.models.rover_uncertainty import rover_uncertainty


class NumpyRoverLoop:
    """Lambdified rover terms and an Euler loop in Python.

    Parameters
    ----------
    case : Case
        The case to reproduce (its scenario's rover parameters and uncertainty variant).
    """

    def __init__(self, case: Case) -> None:
        params = case.scenario.rover
        variant = case.scenario.values["uncertainty"]["variant"]
        reduced = lunar_rover(params)
        uncertainty = rover_uncertainty(reduced.system, variant)
        terms = reduce_uncertainty(reduced, uncertainty)
        values = reduced.system.parameters
        q, eta, t = reduced.coordinates, reduced.quasi_velocities, uncertainty.time
        theta = tuple(uncertainty.parameters)

        def fn(args, expr):
            return sp.lambdify(args, sp.Matrix(expr).xreplace(values), modules="numpy", cse=True)

        self.M_r = fn([q], reduced.M_r)
        self.bias = fn([q, eta], reduced.bias)
        self.B_r = fn([q], reduced.B_r)
        self.N = fn([q], reduced.N)
        self.F = fn([q], reduced.F)
        self.w = fn([q, eta], reduced.w)
        self.h = fn([q], reduced.output)
        self.dM = fn([q, [t], theta], terms.delta_M_r)
        self.dbias = fn([q, eta, [t], theta], terms.delta_bias(eta))
        self.case = case

    def run(self, steps: int) -> tuple[np.ndarray, float]:
        """Euler over ``steps`` steps; returns the final state and the loop's wall time.

        Parameters
        ----------
        steps : int
            Number of steps.

        Returns
        -------
        tuple
            (final state [q, η, ∫e, ∫∫e], wall time in s).
        """
        case = self.case
        m = case.tracker.manifold
        law = case.tracker.switching
        KI, Kp, Kd = m.K_I, m.K_p, m.K_d
        ref = case.reference
        dt = case.settings.dt_s
        theta = case.plant.theta
        q, eta = case.q0.copy(), case.eta0.copy()
        int_e, int2_e = case.tracker.initial_integral_states(q, eta, ref.y[0], ref.y_dot[0])
        start = time.perf_counter()
        for k in range(steps):
            index = 2 * k
            F = np.asarray(self.F(q), float)
            e = np.asarray(self.h(q), float).ravel() - ref.y[index]
            e_dot = F @ eta - ref.y_dot[index]
            v_eq = -(KI @ int_e + Kp @ e + Kd @ e_dot)
            v_s = np.zeros(2)
            if law is not None:
                norm = np.linalg.norm(v_eq)
                alpha = ((math.sqrt(2) + law.eps1) * (norm + law.eps2) + norm) / (1 - law.eps1)
                k0 = law.eps1 / (1 - law.eps1)
                beta = alpha / (1 - math.sqrt(2) * k0) + law.beta0
                s = e_dot + Kd @ e + Kp @ int_e + KI @ int2_e
                v_s = -beta * np.clip(s / law.kappa, -1, 1)
            u = ref.y_ddot[index] + v_eq + v_s
            mu = np.linalg.solve(F, u - np.asarray(self.w(q, eta), float).ravel())
            M = np.asarray(self.M_r(q), float)
            bias = np.asarray(self.bias(q, eta), float).ravel()
            B = np.asarray(self.B_r(q), float)
            tau = np.linalg.pinv(B) @ (bias + M @ mu)
            t = k * dt
            M_true = M + np.asarray(self.dM(q, [t], theta), float)
            b_true = bias + np.asarray(self.dbias(q, eta, [t], theta), float).ravel()
            eta_dot = np.linalg.solve(M_true, B @ tau - b_true)
            q_dot = np.asarray(self.N(q), float) @ eta
            q, eta = q + dt * q_dot, eta + dt * eta_dot
            int_e, int2_e = int_e + dt * e, int2_e + dt * int_e
        wall = time.perf_counter() - start
        return np.concatenate([q, eta, int_e, int2_e]), wall
