"""Test functions of fixed-point branches, and the location of their zeros.

A branch point carries the Jacobian J = dP/dx of the step map at a fixed point.
Its eigenvalues split into *trivial* ones (structural, known in advance: the
walker's step map has one exact zero eigenvalue because every image of P has the
swing foot on the ground, h_sw(P(x)) = 0, so grad h_sw is a left null vector of
J) and the *nontrivial* ones, which alone decide stability and enter every test
function below.  The trivial eigenvalues are the ``n_trivial`` of smallest
modulus (checked: they must be below ``TRIVIAL_TOL``).

Smooth test functions (the same as MatContM's fixed-point-map test functions
and COCO ``hspo_v2``'s monitor functions, AUTO's ``IPS=-1`` map mode detects the
same crossings from the multipliers), each a smooth function along the branch
that changes sign at its bifurcation:

``fold``             det(J - I) / prod_trivial(mu - 1) = prod_nontrivial (lambda - 1)
                     (computed as a determinant: smooth in J's entries).  A sign
                     change is a fold when the parameter component of the branch
                     tangent changes sign too, otherwise a ``branch_point``.
``period_doubling``  det(J + I) / prod_trivial(mu + 1) = prod_nontrivial (lambda + 1).
``neimark_sacker``   det(J (.) J - I) restricted to the nontrivial eigenvalues
                     = prod_{i<j} (lambda_i lambda_j - 1)  (the bialternate
                     product's eigenvalues are lambda_i lambda_j).  It vanishes at
                     a complex pair on the unit circle *and* at a neutral saddle
                     (two reals with lambda_i lambda_j = 1); located zeros of the
                     second kind are discarded, as MatContM does.

Location (:func:`locate_zero`): a zero is bracketed by the sign change between
two consecutive branch points and refined by Brent's method (``scipy.optimize.
brentq``) on the test function *along the branch*: each trial point is a fixed
point re-corrected on the pseudo-arclength hyperplane at that arclength (the
caller supplies ``g(sigma)``), never an interpolation.  The augmented system
(fixed point + test function = 0) is used for two-parameter curves, not here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.optimize import brentq

__all__ = ["TRIVIAL_TOL", "SMOOTH_TESTS", "split_eigenvalues", "smooth_test_values",
           "critical_eigenvalue", "locate_zero", "ZeroResult", "is_neimark_sacker"]

#: Largest modulus accepted for a structural (trivial) zero eigenvalue.
TRIVIAL_TOL = 1e-6

#: The smooth test functions, in the order they are evaluated.
SMOOTH_TESTS = ("fold", "period_doubling", "neimark_sacker")


def _sort_desc(ev: np.ndarray) -> np.ndarray:
    order = np.lexsort((-ev.imag, -np.round(np.abs(ev), 12)))
    return ev[order]


def split_eigenvalues(J: np.ndarray, n_trivial: int) -> tuple[np.ndarray, np.ndarray]:
    """(nontrivial, trivial) eigenvalues of J.

    nontrivial : complex, largest modulus first (conjugate pairs: Im >= 0 first).
    trivial : the ``n_trivial`` eigenvalues of smallest modulus.
    """
    ev = np.linalg.eigvals(J)
    by_mod = ev[np.argsort(np.abs(ev), kind="stable")]
    return _sort_desc(by_mod[n_trivial:]), by_mod[:n_trivial]


def smooth_test_values(J: np.ndarray, nontrivial: np.ndarray, trivial: np.ndarray
                       ) -> dict[str, float]:
    """The three smooth test functions at one branch point (see the module docstring)."""
    n = J.shape[0]
    eye = np.eye(n)
    fold = np.linalg.det(J - eye) / float(np.prod(trivial - 1.0).real)
    pd = np.linalg.det(J + eye) / float(np.prod(trivial + 1.0).real)
    lam = nontrivial
    ns = 1.0 + 0.0j
    for i in range(lam.size):
        for j in range(i + 1, lam.size):
            ns *= lam[i] * lam[j] - 1.0
    return {"fold": float(fold), "period_doubling": float(pd), "neimark_sacker": float(ns.real)}


def is_neimark_sacker(nontrivial: np.ndarray, tol: float = 1e-6) -> bool:
    """True when a complex pair (Im > tol) has |lambda| within ``tol`` of 1."""
    cx = nontrivial[np.abs(nontrivial.imag) > tol]
    return bool(cx.size and np.min(np.abs(np.abs(cx) - 1.0)) < tol)


def critical_eigenvalue(kind: str, nontrivial: np.ndarray) -> complex:
    """The eigenvalue that defines an event: nearest +1 (fold, branch point),
    nearest -1 (period doubling), the complex pair member with Im > 0 nearest the
    unit circle (Neimark-Sacker); otherwise the largest in modulus."""
    if nontrivial.size == 0:
        return complex("nan")
    if kind in ("fold", "branch_point"):
        return complex(nontrivial[np.argmin(np.abs(nontrivial - 1.0))])
    if kind == "period_doubling":
        return complex(nontrivial[np.argmin(np.abs(nontrivial + 1.0))])
    if kind == "neimark_sacker":
        cx = nontrivial[nontrivial.imag > 0]
        if cx.size:
            return complex(cx[np.argmin(np.abs(np.abs(cx) - 1.0))])
    return complex(nontrivial[0])


@dataclass(frozen=True)
class ZeroResult:
    """A located zero of a test function along a branch segment.

    sigma : arclength from the segment's start.  value : g(sigma) there.
    status : "ok" or "not_located"; reason : why not.
    """

    sigma: float
    value: float
    evaluations: int
    status: str
    reason: str

    @property
    def success(self) -> bool:
        return self.status == "ok"


def locate_zero(g: Callable[[float], float], a: float, b: float, *, xtol: float = 1e-13,
                max_iter: int = 100) -> ZeroResult:
    """Brent's method on g over [a, b] (g(a), g(b) of opposite signs, not re-checked
    against values computed elsewhere: g is called at both ends).

    ``g`` may raise ``ArithmeticError``/``RuntimeError`` when its trial point cannot
    be computed; that is returned as ``not_located`` with the reason.
    """
    count = [0]

    def f(s):
        count[0] += 1
        v = g(s)
        if not math.isfinite(v):
            raise RuntimeError(f"test function not finite at sigma={s:.6g}")
        return v

    try:
        fa, fb = f(a), f(b)
        if fa == 0.0:
            return ZeroResult(a, 0.0, count[0], "ok", "zero at the bracket's start")
        if fb == 0.0:
            return ZeroResult(b, 0.0, count[0], "ok", "zero at the bracket's end")
        if np.sign(fa) == np.sign(fb):
            return ZeroResult(float("nan"), float("nan"), count[0], "not_located",
                              "no sign change on re-evaluation of the bracket")
        s, info = brentq(f, a, b, xtol=xtol, rtol=4 * np.finfo(float).eps, maxiter=max_iter,
                         full_output=True, disp=False)
    except (ArithmeticError, RuntimeError, ValueError) as exc:
        return ZeroResult(float("nan"), float("nan"), count[0], "not_located", str(exc))
    if not info.converged:
        return ZeroResult(float(s), float("nan"), count[0], "not_located",
                          f"Brent's method did not converge: {info.flag}")
    return ZeroResult(float(s), float(g(s)), count[0] + 1, "ok",
                      f"Brent's method converged in {info.iterations} iterations")
