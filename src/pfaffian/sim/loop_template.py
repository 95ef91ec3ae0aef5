# ruff: noqa: F821, RUF059
"""Template of the compiled closed loop, appended verbatim to a model's generated module.

This file is not imported: :mod:`pfaffian.sim.compiled` reads its source and appends it to
the kernels generated for a model with an uncertainty (``pfaffian.mechanics.codegen``), where
``jit``, ``np``, ``math`` and the kernels ``loop_terms`` (output, F, w, M_r, bias, B_r,
ΔM_r, Δbias and N at one state, with shared subexpressions), ``full_coordinates_into`` and
``full_velocities_into`` are defined. Nothing here is model-specific: sizes come from the
arrays.

The loop implements exactly the algorithm of :func:`pfaffian.sim.simulate.simulate` with
:class:`pfaffian.control.tracker.OutputTracker` and the metrics of
:func:`pfaffian.sim.metrics.compute_metrics`, in scalar code with every work array allocated
once before the loop: small linear systems are solved by in-place Gaussian elimination
(the reduced mass matrix and F are (n−m)×(n−m), 2×2 for the rover), and the minimum-norm
allocation uses the normal equations B_r B_rᵀ λ = b, τ = B_rᵀ λ.

Status codes: 0 finished, 1 non-finite state (diverged), 2 singular F or mass matrix.
"""

import collections

#: Work arrays of one closed loop, allocated once by make_workspace.
Workspace = collections.namedtuple(
    "Workspace",
    "q eta int_e int2_e y F w M bias B mu force G work dM dbias eta_dot Mt N col X Finv Lam full "
    "full_d velocity",
)


def make_workspace(n, b, s, nfull):
    # Allocate the work arrays for n coordinates, b quasi-velocities, s inputs.
    def v(k):
        return np.zeros(k)

    def m(r, c):
        return np.zeros((r, c))

    return Workspace(
        v(n), v(b), v(b), v(b), v(b), m(b, b), v(b), m(b, b), v(b), m(b, s), v(b), v(b),
        m(b, b), m(b, b), m(b, b), v(b), v(b), m(b, b), m(n, b), v(b), m(b, b), m(b, b),
        m(b, b), v(nfull), v(nfull), v(nfull),
    )  # fmt: skip


# Indices into the metrics output vector (kept in sync with pfaffian.sim.compiled).
M_POS_MAX = 0
M_POS_SUMSQ = 1
M_OUT_MAX = 2
M_OUT_SUMSQ = 3
M_STEADY_COUNT = 4
M_CONVERGED_AT = 5
M_LAST_OUTSIDE = 6
M_SPEED_SUM = 7
M_SPEED_COUNT = 8
M_LAYER_COUNT = 9
M_A9_COUNT = 10
M_A11_COUNT = 11
M_MIN_EPS1 = 12
M_MIN_EPS2 = 13
M_FAIL_TIME = 14
M_CHATTER_COUNT = 15
# From M_FIXED on: angle maxima, torque peaks (s), high-pass sums of squares (s), peaks (s).
M_FIXED = 16


@jit
def solve_in_place(A, x, work):
    # Solve A y = x for small square A by Gaussian elimination with partial pivoting;
    # A is copied into work, x is overwritten with y. Returns False if A is singular.
    k = A.shape[0]
    for i in range(k):
        for j in range(k):
            work[i, j] = A[i, j]
    scale = 0.0
    for i in range(k):
        for j in range(k):
            scale = max(scale, abs(work[i, j]))
    if scale == 0.0:
        return False
    for col in range(k):
        pivot = col
        for row in range(col + 1, k):
            if abs(work[row, col]) > abs(work[pivot, col]):
                pivot = row
        if abs(work[pivot, col]) <= 1e-13 * scale:
            return False
        if pivot != col:
            for j in range(k):
                tmp = work[col, j]
                work[col, j] = work[pivot, j]
                work[pivot, j] = tmp
            tmp = x[col]
            x[col] = x[pivot]
            x[pivot] = tmp
        for row in range(col + 1, k):
            factor = work[row, col] / work[col, col]
            for j in range(col, k):
                work[row, j] -= factor * work[col, j]
            x[row] -= factor * x[col]
    for row in range(k - 1, -1, -1):
        acc = x[row]
        for j in range(row + 1, k):
            acc -= work[row, j] * x[j]
        x[row] = acc / work[row, row]
    return True


@jit
def closed_loop_stage(
    t, index, z, theta, ref_y, ref_yd, ref_ydd, KI, Kp, Kd, switching, ws, dz, sample_tau,
    sample, monitor,
):  # fmt: skip
    # One evaluation of controller and plant at (t, z): writes dz and the control sample.
    # sample rows: 0 e, 1 e_dot, 2 s, 3 v_eq, 4 v_s, 5 u, 6 [beta, ...]; sample_tau: torques.
    # switching = [enabled, eps1, eps2, beta0, kappa]; monitor (if monitor[0] > 0) gets
    # [1, ratio, sigma_e_norm] from the true plant. Returns a status code.
    (
        q,
        eta,
        int_e,
        int2_e,
        y,
        F,
        w,
        M,
        bias,
        B,
        mu,
        force,
        G,
        work,
        dM,
        dbias,
        eta_dot,
        Mt,
        N,
        col,
        X,
        Finv,
        Lam,
        full,
        full_d,
        velocity,
    ) = ws
    n = q.shape[0]
    b = eta.shape[0]
    ninputs = sample_tau.shape[0]
    for i in range(n):
        q[i] = z[i]
    for i in range(b):
        eta[i] = z[n + i]
        int_e[i] = z[n + b + i]
        int2_e[i] = z[n + 2 * b + i]
    loop_terms(q, eta, t, theta, y, F, w, M, bias, B, dM, dbias, N)
    for i in range(b):
        acc = 0.0
        for j in range(b):
            acc += F[i, j] * eta[j]
        sample[0, i] = y[i] - ref_y[index, i]
        sample[1, i] = acc - ref_yd[index, i]
    # equivalent control (55) and sliding variable (58)
    norm = 0.0
    for i in range(b):
        veq = 0.0
        s = sample[1, i]
        for j in range(b):
            veq -= KI[i, j] * int_e[j] + Kp[i, j] * sample[0, j] + Kd[i, j] * sample[1, j]
            s += Kd[i, j] * sample[0, j] + Kp[i, j] * int_e[j] + KI[i, j] * int2_e[j]
        sample[3, i] = veq
        sample[2, i] = s
        norm += veq * veq
    norm = math.sqrt(norm)
    beta = 0.0
    if switching[0] > 0.0:
        eps1 = switching[1]
        alpha = ((math.sqrt(2.0) + eps1) * (norm + switching[2]) + norm) / (1.0 - eps1)
        k0 = eps1 / (1.0 - eps1)
        beta = alpha / (1.0 - math.sqrt(2.0) * k0) + switching[3]
    sample[6, 0] = beta
    for i in range(b):
        vs = 0.0
        if switching[0] > 0.0:
            x = sample[2, i] / switching[4]
            if x > 1.0:
                x = 1.0
            elif x < -1.0:
                x = -1.0
            vs = -beta * x
        sample[4, i] = vs
        sample[5, i] = ref_ydd[index, i] + sample[3, i] + vs
        mu[i] = sample[5, i] - w[i]
    if not solve_in_place(F, mu, work):
        return 2
    # required generalized force b = bias + M_r mu (11), minimum-norm allocation
    for i in range(b):
        acc = bias[i]
        for j in range(b):
            acc += M[i, j] * mu[j]
        force[i] = acc
        for j in range(b):
            acc2 = 0.0
            for c in range(ninputs):
                acc2 += B[i, c] * B[j, c]
            G[i, j] = acc2
    if not solve_in_place(G, force, work):
        return 2
    for c in range(ninputs):
        acc = 0.0
        for i in range(b):
            acc += B[i, c] * force[i]
        sample_tau[c] = acc
    # true plant (35)
    for i in range(b):
        acc = -bias[i] - dbias[i]
        for c in range(ninputs):
            acc += B[i, c] * sample_tau[c]
        eta_dot[i] = acc
        for j in range(b):
            Mt[i, j] = M[i, j] + dM[i, j]
    if not solve_in_place(Mt, eta_dot, work):
        return 2
    for i in range(n):
        acc = 0.0
        for j in range(b):
            acc += N[i, j] * eta[j]
        dz[i] = acc
    for i in range(b):
        dz[n + i] = eta_dot[i]
        dz[n + b + i] = sample[0, i]
        dz[n + 2 * b + i] = int_e[i]
    if monitor[0] > 0.0:
        closed_loop_monitors(ws, ref_ydd, index, sample, monitor)
    return 0


@jit
def closed_loop_monitors(ws, ref_ydd, index, sample, monitor):
    # Assumption 9 ratio ||F M_r^-1 dM_r F^-1||_F and ||sigma_e|| (45) with the true plant.
    (
        q,
        eta,
        int_e,
        int2_e,
        y,
        F,
        w,
        M,
        bias,
        B,
        mu,
        force,
        G,
        work,
        dM,
        dbias,
        eta_dot,
        Mt,
        N,
        col,
        X,
        Finv,
        Lam,
        full,
        full_d,
        velocity,
    ) = ws
    b = eta.shape[0]
    # X = M_r^-1 dM_r (column by column), Finv = F^-1, L = F X Finv
    for j in range(b):
        for i in range(b):
            col[i] = dM[i, j]
        solve_in_place(M, col, work)
        for i in range(b):
            X[i, j] = col[i]
        for i in range(b):
            col[i] = 1.0 if i == j else 0.0
        solve_in_place(F, col, work)
        for i in range(b):
            Finv[i, j] = col[i]
    ratio = 0.0
    for i in range(b):
        for j in range(b):
            acc = 0.0
            for r in range(b):
                for c in range(b):
                    acc += F[i, r] * X[r, c] * Finv[c, j]
            Lam[i, j] = acc + (1.0 if i == j else 0.0)
            ratio += acc * acc
    # y'' = w + F eta' (exact); sigma_e = Lam y'' - u + (I - Lam) y''_d
    for i in range(b):
        acc = w[i]
        for j in range(b):
            acc += F[i, j] * eta_dot[j]
        col[i] = acc
    sig = 0.0
    for i in range(b):
        acc = -sample[5, i] + ref_ydd[index, i]
        for j in range(b):
            acc += Lam[i, j] * (col[j] - ref_ydd[index, j])
        sig += acc * acc
    monitor[1] = math.sqrt(ratio)
    monitor[2] = math.sqrt(sig)


@jit
def closed_loop(
    z0, theta, ref_y, ref_yd, ref_ydd, ref_q, KI, Kp, Kd, switching, dt, steps, rk4,
    log_every, position, angles, metric_params, exclusions, ws, log_t, log_z, log_full, log_full_d,
    log_full_dot, log_y, log_yd, log_sample, log_tau, log_scalars, metrics,
):  # fmt: skip
    # The whole horizon. z = [q, eta, int_e, int2_e]; reference tables sampled at dt/2.
    # metric_params = [steady_start, conv_tol, lowpass_a, speed_start, kappa or -1, eps1, eps2]
    # Returns the status code; metrics gets the accumulators (see M_* indices).
    n = ws.q.shape[0]
    b = ws.eta.shape[0]
    ninputs = log_tau.shape[1]
    nz = z0.shape[0]
    nangles = angles.shape[0]
    z = z0.copy()
    dz = np.empty(nz)
    k2 = np.empty(nz)
    k3 = np.empty(nz)
    k4 = np.empty(nz)
    ztmp = np.empty(nz)
    sample = np.zeros((7, b))
    scratch_sample = np.zeros((7, b))
    tau = np.empty(ninputs)
    scratch_tau = np.empty(ninputs)
    lowpass = np.empty(ninputs)
    full = ws.full
    full_d = ws.full_d
    monitor = np.zeros(3)
    no_monitor = np.zeros(3)
    for i in range(metrics.shape[0]):
        metrics[i] = 0.0
    metrics[M_CONVERGED_AT] = -1.0
    metrics[M_LAST_OUTSIDE] = -1.0
    metrics[M_MIN_EPS1] = 1e300
    metrics[M_MIN_EPS2] = 1e300
    off_angles = M_FIXED
    off_peaks = off_angles + nangles
    off_hp = off_peaks + ninputs
    off_hpmax = off_hp + ninputs
    steady_start = metric_params[0]
    tolerance = metric_params[1]
    a = metric_params[2]
    speed_start = metric_params[3]
    kappa = metric_params[4]
    row = 0
    for k in range(steps + 1):
        t = k * dt
        monitor[0] = 1.0 if k % log_every == 0 else 0.0
        status = closed_loop_stage(
            t, 2 * k, z, theta, ref_y, ref_yd, ref_ydd, KI, Kp, Kd, switching, ws, dz, tau,
            sample, monitor,
        )  # fmt: skip
        if status != 0:
            metrics[M_FAIL_TIME] = t
            return status
        # ---- metrics at every step
        full_coordinates_into(ws.q, full)
        full_coordinates_into(ref_q[2 * k], full_d)
        pos = 0.0
        for i in range(position.shape[0]):
            d = full[position[i]] - full_d[position[i]]
            pos += d * d
        pos = math.sqrt(pos)
        out = 0.0
        for i in range(b):
            out += sample[0, i] * sample[0, i]
        out = math.sqrt(out)
        if out <= tolerance:
            if metrics[M_CONVERGED_AT] < 0.0:
                metrics[M_CONVERGED_AT] = t
        else:
            metrics[M_LAST_OUTSIDE] = k
        for c in range(ninputs):
            if k == 0:
                lowpass[c] = tau[c]
            else:
                lowpass[c] += a * (tau[c] - lowpass[c])
        if monitor[0] > 0.0:  # the monitors run on the logged steps
            if monitor[1] < metric_params[5]:
                metrics[M_A9_COUNT] += 1.0
            if monitor[2] < metric_params[6]:
                metrics[M_A11_COUNT] += 1.0
            metrics[M_MIN_EPS1] = min(metrics[M_MIN_EPS1], metric_params[5] - monitor[1])
            metrics[M_MIN_EPS2] = min(metrics[M_MIN_EPS2], metric_params[6] - monitor[2])
        if t >= steady_start:
            metrics[M_STEADY_COUNT] += 1.0
            metrics[M_POS_MAX] = max(metrics[M_POS_MAX], pos)
            metrics[M_POS_SUMSQ] += pos * pos
            metrics[M_OUT_MAX] = max(metrics[M_OUT_MAX], out)
            metrics[M_OUT_SUMSQ] += out * out
            for i in range(nangles):
                d = abs(full[angles[i]] - full_d[angles[i]])
                metrics[off_angles + i] = max(metrics[off_angles + i], d)
            chatter = True
            for r in range(exclusions.shape[0]):
                if exclusions[r, 0] <= t < exclusions[r, 1]:
                    chatter = False
            if chatter:
                metrics[M_CHATTER_COUNT] += 1.0
            for c in range(ninputs):
                metrics[off_peaks + c] = max(metrics[off_peaks + c], abs(tau[c]))
                if chatter:
                    hp = tau[c] - lowpass[c]
                    metrics[off_hp + c] += hp * hp
                    metrics[off_hpmax + c] = max(metrics[off_hpmax + c], abs(hp))
            if kappa > 0.0:
                inside = True
                for i in range(b):
                    if abs(sample[2, i]) > kappa:
                        inside = False
                if inside:
                    metrics[M_LAYER_COUNT] += 1.0
        if t >= speed_start:
            full_velocities_into(ws.q, ws.eta, ws.velocity)
            speed = 0.0
            for i in range(position.shape[0]):
                speed += ws.velocity[position[i]] ** 2
            metrics[M_SPEED_SUM] += math.sqrt(speed)
            metrics[M_SPEED_COUNT] += 1.0
        # ---- log
        if k % log_every == 0:
            log_t[row] = t
            for i in range(n + b):
                log_z[row, i] = z[i]
            full_velocities_into(ws.q, ws.eta, ws.velocity)
            for i in range(full.shape[0]):
                log_full[row, i] = full[i]
                log_full_d[row, i] = full_d[i]
                log_full_dot[row, i] = ws.velocity[i]
            for i in range(b):
                log_y[row, i] = ws.y[i]
                log_yd[row, i] = ref_y[2 * k, i]
                for r in range(5):
                    log_sample[row, r, i] = sample[r, i]
            for c in range(ninputs):
                log_tau[row, c] = tau[c]
            log_scalars[row, 0] = sample[6, 0]
            log_scalars[row, 1] = monitor[1]
            log_scalars[row, 2] = monitor[2]
            row += 1
        if k == steps:
            break
        # ---- integrate
        if rk4:
            for i in range(nz):
                ztmp[i] = z[i] + 0.5 * dt * dz[i]
            status = closed_loop_stage(
                t + 0.5 * dt, 2 * k + 1, ztmp, theta, ref_y, ref_yd, ref_ydd, KI, Kp, Kd,
                switching, ws, k2, scratch_tau, scratch_sample, no_monitor,
            )  # fmt: skip
            for i in range(nz):
                ztmp[i] = z[i] + 0.5 * dt * k2[i]
            status += closed_loop_stage(
                t + 0.5 * dt, 2 * k + 1, ztmp, theta, ref_y, ref_yd, ref_ydd, KI, Kp, Kd,
                switching, ws, k3, scratch_tau, scratch_sample, no_monitor,
            )  # fmt: skip
            for i in range(nz):
                ztmp[i] = z[i] + dt * k3[i]
            status += closed_loop_stage(
                t + dt, 2 * k + 2, ztmp, theta, ref_y, ref_yd, ref_ydd, KI, Kp, Kd,
                switching, ws, k4, scratch_tau, scratch_sample, no_monitor,
            )  # fmt: skip
            if status != 0:
                metrics[M_FAIL_TIME] = t
                return 2
            for i in range(nz):
                z[i] += dt / 6.0 * (dz[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        else:
            for i in range(nz):
                z[i] += dt * dz[i]
        for i in range(nz):
            if not math.isfinite(z[i]):
                metrics[M_FAIL_TIME] = t + dt
                return 1
    return 0
