"""Compiled stance-phase dynamics: right-hand side, variational equations, contact force.

State x, shape (8,): [phi, psi, theta_st, theta_sw, dphi, dpsi, dtheta_st,
dtheta_sw] (docs/model.md order, non-dimensional).  Parameters p: float64 (13,) in
``PARAM_NAMES`` order (``Parameters.as_array()``).

Every function here is numba-compiled with ``cache=True`` (the cache lives in
``__pycache__`` beside this package's sources, or in ``NUMBA_CACHE_DIR``).  The
generated equations (``_generated``) are compiled for float64; their derivatives
are generated too (forward mode), so the step map compiles no complex128 code
(``rhs`` on complex128 serves the complex-step cross-check ``state_jacobian_cs``).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from passivewalk.model import _generated as G

jit = nb.njit(cache=True, nogil=True, error_model="numpy")
#: For small kernels with one caller in the step map: inlined at numba-IR level, so
#: they are not compiled as separate kernels (each of which links, optimises and
#: generates machine code for all the equations it calls once more).  Called from
#: Python they compile as usual.
jit_inline = nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")

eom = jit(G.eom)
eom_derivatives = jit(G.eom_derivatives)
swing_height = jit(G.swing_height)
swing_height_rate = jit(G.swing_height_rate)
swing_height_gradient = jit(G.swing_height_gradient)
impact_pre = jit(G.impact_pre)
impact_post = jit(G.impact_post)
impact_pre_derivatives = jit(G.impact_pre_derivatives)
impact_post_derivatives = jit(G.impact_post_derivatives)
contact_force = jit(G.contact_force)
energy = jit(G.energy)
points = jit(G.points)
velocities = jit(G.velocities)
frames = jit(G.frames)

#: Complex-step size.  Complex steps have no subtractive cancellation, so a
#: step far below sqrt(eps) gives derivatives exact to rounding.
CS_STEP = 1e-30

N_STATE = 8
N_VAR = N_STATE + N_STATE * N_STATE


@jit
def solve_linear(A, b, x):
    """Solve A x = b (n x n) by Gaussian elimination with partial pivoting.

    Pivots are chosen on |Re|, so the function is analytic in its inputs and
    serves complex-step differentiation.  A and b are overwritten.
    """
    n = b.shape[0]
    for k in range(n):
        piv = k
        best = abs(A[k, k].real)
        for i in range(k + 1, n):
            v = abs(A[i, k].real)
            if v > best:
                best = v
                piv = i
        if piv != k:
            for j in range(n):
                tmp = A[k, j]
                A[k, j] = A[piv, j]
                A[piv, j] = tmp
            tmp = b[k]
            b[k] = b[piv]
            b[piv] = tmp
        inv = 1.0 / A[k, k]
        for i in range(k + 1, n):
            f = A[i, k] * inv
            if f != 0:
                for j in range(k + 1, n):
                    A[i, j] -= f * A[k, j]
                b[i] -= f * b[k]
    for k in range(n - 1, -1, -1):
        s = b[k]
        for j in range(k + 1, n):
            s -= A[k, j] * x[j]
        x[k] = s / A[k, k]


@jit
def rhs(x, p, out):
    """dx/dt of the stance phase into ``out`` (8,); x may be float64 or complex128."""
    q = x[0:4]
    u = x[4:8]
    M = np.empty((4, 4), dtype=x.dtype)
    F = np.empty(4, dtype=x.dtype)
    eom(q, u, p, M, F)
    ud = np.empty(4, dtype=x.dtype)
    solve_linear(M, F, ud)
    for i in range(4):
        out[i] = u[i]
        out[4 + i] = ud[i]


@jit
def solve_spd4(M, F):
    """Solve M z = F for symmetric positive definite M (4, 4) by LDL^T, unrolled in
    scalars (no sqrt, no loops); returns z as a 4-tuple.  Reads M's lower triangle."""
    d0 = M[0, 0]
    l10 = M[1, 0] / d0
    l20 = M[2, 0] / d0
    l30 = M[3, 0] / d0
    d1 = M[1, 1] - l10 * l10 * d0
    l21 = (M[2, 1] - l20 * l10 * d0) / d1
    l31 = (M[3, 1] - l30 * l10 * d0) / d1
    d2 = M[2, 2] - l20 * l20 * d0 - l21 * l21 * d1
    l32 = (M[3, 2] - l30 * l20 * d0 - l31 * l21 * d1) / d2
    d3 = M[3, 3] - l30 * l30 * d0 - l31 * l31 * d1 - l32 * l32 * d2
    y0 = F[0]
    y1 = F[1] - l10 * y0
    y2 = F[2] - l20 * y0 - l21 * y1
    y3 = F[3] - l30 * y0 - l31 * y1 - l32 * y2
    z3 = y3 / d3
    z2 = y2 / d2 - l32 * z3
    z1 = y1 / d1 - l21 * z2 - l31 * z3
    z0 = y0 / d0 - l10 * z1 - l20 * z2 - l30 * z3
    return z0, z1, z2, z3


@jit
def rhs_work(x, p, out, M, F):
    """dx/dt into ``out`` (8,) with caller-provided work arrays M (4, 4), F (4,).

    The integrator's hot path: no allocation, M (symmetric positive definite)
    solved by ``solve_spd4``.  float64 only.
    """
    eom(x[0:4], x[4:8], p, M, F)
    z0, z1, z2, z3 = solve_spd4(M, F)
    for i in range(4):
        out[i] = x[4 + i]
    out[4] = z0
    out[5] = z1
    out[6] = z2
    out[7] = z3


@jit
def lu_factor(A, piv):
    """In-place LU factorization with partial pivoting (float64)."""
    n = A.shape[0]
    for k in range(n):
        m = k
        best = abs(A[k, k])
        for i in range(k + 1, n):
            if abs(A[i, k]) > best:
                best = abs(A[i, k])
                m = i
        piv[k] = m
        if m != k:
            for j in range(n):
                tmp = A[k, j]
                A[k, j] = A[m, j]
                A[m, j] = tmp
        inv = 1.0 / A[k, k]
        for i in range(k + 1, n):
            A[i, k] *= inv
            f = A[i, k]
            for j in range(k + 1, n):
                A[i, j] -= f * A[k, j]


@jit
def lu_solve(LU, piv, b):
    """Solve in place with the factors of ``lu_factor``."""
    n = b.shape[0]
    for k in range(n):
        m = piv[k]
        if m != k:
            tmp = b[k]
            b[k] = b[m]
            b[m] = tmp
    for i in range(n):
        for j in range(i):
            b[i] -= LU[i, j] * b[j]
    for i in range(n - 1, -1, -1):
        for j in range(i + 1, n):
            b[i] -= LU[i, j] * b[j]
        b[i] /= LU[i, i]


@jit_inline
def state_jacobian(x, p, f, Df):
    """f = dx/dt (8,) and its Jacobian Df (8, 8) from the generated derivatives.

    du/dt = M^-1 F, so d(du/dt)/dq_k = M^-1 (dF/dq_k - dM/dq_k du/dt) and
    d(du/dt)/du_k = M^-1 dF/du_k (M does not depend on u).
    """
    q = x[0:4]
    u = x[4:8]
    M = np.empty((4, 4))
    F = np.empty(4)
    dM = np.empty((4, 4, 4))
    dFq = np.empty((4, 4))
    dFu = np.empty((4, 4))
    eom_derivatives(q, u, p, M, F, dM, dFq, dFu)
    piv = np.empty(4, dtype=np.int64)
    lu_factor(M, piv)
    lu_solve(M, piv, F)            # F now holds du/dt
    col = np.empty(4)
    for i in range(N_STATE):
        for j in range(N_STATE):
            Df[i, j] = 0.0
    for i in range(4):
        f[i] = u[i]
        f[4 + i] = F[i]
        Df[i, 4 + i] = 1.0
    for k in range(4):
        for r in range(4):
            acc = dFq[k, r]
            for c in range(4):
                acc -= dM[k, r, c] * F[c]
            col[r] = acc
        lu_solve(M, piv, col)
        for r in range(4):
            Df[4 + r, k] = col[r]
        for r in range(4):
            col[r] = dFu[k, r]
        lu_solve(M, piv, col)
        for r in range(4):
            Df[4 + r, 4 + k] = col[r]


@jit
def rhs_variational(y, p, out):
    """State plus variational equations, y = [x (8), Phi (8x8 row-major)]:
    dx/dt = f(x), dPhi/dt = Df(x) Phi, with Df from the generated derivatives."""
    x = y[0:N_STATE]
    f = np.empty(N_STATE)
    Df = np.empty((N_STATE, N_STATE))
    state_jacobian(x, p, f, Df)
    for i in range(N_STATE):
        out[i] = f[i]
    # Rows 0-3 of Df are [0 I]: those rows of dPhi/dt are rows 4-7 of Phi.
    for i in range(4):
        for j in range(N_STATE):
            out[N_STATE + N_STATE * i + j] = y[N_STATE + N_STATE * (4 + i) + j]
    for i in range(4, N_STATE):
        for j in range(N_STATE):
            acc = 0.0
            for k in range(N_STATE):
                acc += Df[i, k] * y[N_STATE + N_STATE * k + j]
            out[N_STATE + N_STATE * i + j] = acc


@jit
def state_jacobian_cs(x, p, Df):
    """Df (8, 8) by complex steps of ``rhs`` (a cross-check of ``state_jacobian``)."""
    xc = np.empty(N_STATE, dtype=np.complex128)
    fc = np.empty(N_STATE, dtype=np.complex128)
    for k in range(N_STATE):
        for i in range(N_STATE):
            xc[i] = x[i]
        xc[k] += 1j * CS_STEP
        rhs(xc, p, fc)
        for i in range(N_STATE):
            Df[i, k] = fc[i].imag / CS_STEP


@jit
def normal_force(x, xdot, p):
    """Normal (z) component of the ground force on the stance foot."""
    out = np.empty(3)
    contact_force(x[0:4], x[4:8], xdot[4:8], p, out)
    return out[2]


@jit
def hip_height(x, p):
    """Height of the stance hip above the slope:
    R2 + cos(psi) (R1 + (1 - R1 - R2) cos(theta_st)) (torus centre R2 + R1 cos(psi) high)."""
    R1 = p[2]
    R2 = p[3]
    return R2 + np.cos(x[1]) * (R1 + (1.0 - R1 - R2) * np.cos(x[2]))


@jit
def foot_height(x, p):
    """Swing-foot height h_sw(q)."""
    out = np.empty(1, dtype=x.dtype)
    swing_height(x[0:4], p, out)
    return out[0]


@jit
def foot_height_rate(x, p):
    """d h_sw / dt at state x."""
    out = np.empty(1, dtype=x.dtype)
    swing_height_rate(x[0:4], x[4:8], p, out)
    return out[0]


@jit
def foot_height_gradient(x, p, grad):
    """Gradient of h_sw with respect to the full state (8,) (zero in the rates)."""
    g = np.empty(4)
    swing_height_gradient(x[0:4], p, g)
    for k in range(4):
        grad[k] = g[k]
        grad[4 + k] = 0.0


def rhs_py(x: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Convenience: dx/dt as a new float64 array (compiled)."""
    out = np.empty(N_STATE)
    rhs(np.asarray(x, dtype=np.float64), p, out)
    return out
