"""Two independent solvers of the load sharing, to check the production active-set Newton solver.

* :func:`two_pair_bisection` is the paper's two-pair formulation as the model solved it before it
  took n pairs: a scalar residual r(F_2) = (delta_1 + g_1) - (delta_2 + g_2) with F_1 = W - F_2,
  strictly decreasing, bracketed on [0, W] and bisected to machine precision.
* :func:`nnls_share` solves the same discrete compatibility system for any number of candidates as
  a sequence of non-negative least-squares problems (``scipy.optimize.nnls``): the Hertz law is
  frozen as a secant compliance sigma F^-0.1 (so delta_h = sigma F^-0.1 F), the remaining
  quadratic programme min 1/2 F^T C' F + g^T F, F >= 0, sum F = W is written as a least-squares
  problem through the Cholesky factor C' = L L^T (with the equality as a heavily weighted row),
  and the secant is updated until the forces stop changing.

Neither shares an algorithm with ``PairModel._solve``; they share only the compliances and gaps,
which other tests check against closed forms.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import cholesky, solve_triangular
from scipy.optimize import nnls


def two_pair_bisection(c, gap, load, hertz, iterations=200):
    """F_1, F_2 [N] of two candidate pairs; c (2, 2) compliances, gap (2,) gaps [m], hertz(F) [m]."""
    c11, c12, c21, c22 = c[0, 0], c[0, 1], c[1, 0], c[1, 1]

    def residual(f2):
        f1 = load - f2
        d1 = f1 * c11 + hertz(max(f1, 0.0)) + f2 * c12
        d2 = f2 * c22 + hertz(max(f2, 0.0)) + f1 * c21
        return (d1 + gap[0]) - (d2 + gap[1])

    if not np.isfinite(gap[1]) or residual(0.0) <= 0.0:
        return load, 0.0
    if not np.isfinite(gap[0]) or residual(load) >= 0.0:
        return 0.0, load
    lo, hi = 0.0, load
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        lo, hi = (mid, hi) if residual(mid) > 0.0 else (lo, mid)
    f2 = 0.5 * (lo + hi)
    return load - f2, f2


def nnls_share(c, gap, load, hertz_scale, exponent=0.9, rounds=200, rtol=1e-13):
    """Forces [N] of n candidate pairs by secant-Hertz fixed point over NNLS (module docstring).

    ``hertz_scale`` is sigma of delta_h = sigma F^exponent; ``exponent`` = 1 is a linear contact law.
    """
    cand = np.isfinite(gap)
    idx = np.nonzero(cand)[0]
    cc = c[np.ix_(idx, idx)]
    g = gap[idx]
    f = np.full(len(idx), load / len(idx))
    floor = 1e-6 * load
    for _ in range(rounds):
        secant = hertz_scale * np.maximum(f, floor) ** (exponent - 1.0)
        cp = cc + np.diag(secant)
        lower = cholesky(cp, lower=True)  # C' = L L^T
        # 1/2 F^T C' F + g^T F = 1/2 |L^T F + L^-1 g|^2 + const
        rhs = -solve_triangular(lower, g, lower=True)
        weight = 1e5 * np.abs(lower).max()
        a = np.vstack([lower.T, weight * np.ones((1, len(idx)))])
        b = np.concatenate([rhs, [weight * load]])
        f_new, _ = nnls(a, b, maxiter=50 * len(idx))
        done = np.max(np.abs(f_new - f)) <= rtol * load
        f = f_new
        if done:
            break
    out = np.zeros(len(gap))
    out[idx] = f
    return out
