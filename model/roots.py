"""Bracketing root finders on arrays of brackets at once: the load-sharing solver's contact bounds
and the contact-ratio torques find many roots of one vectorised residual together.
"""

from __future__ import annotations

import numpy as np

__all__ = ["illinois", "bisect_predicate"]


def illinois(fn, a, b, f_a, f_b, xtol: float = 1e-14, ftol: float = 1e-10, iterations: int = 80, rtol: float = 0.0):
    """Roots of a vectorised function with one sign change in each bracket [a_i, b_i] (Illinois).

    Regula falsi that scales the residual of an end kept twice (Anderson and Bjorck's
    m = 1 - f_c / f_b, Illinois' 1/2 where m <= 0; Dowell and Jarratt, BIT 11 (1971) 168-174;
    Anderson and Bjorck, BIT 13 (1973) 253-264): superlinear, and the bracket always holds the
    root. A bracket is done when it is narrower than ``xtol + rtol max(|a|, |b|)`` or its residual
    is below ``ftol`` times the larger finite end residual of its starting bracket (with the
    residual's slope, ``ftol`` = 1e-10 places the root to about 1e-10 of the bracket width);
    ``fn(x, index)`` is evaluated only for the brackets not done (``index`` says which). Where the
    residual is at its round-off floor (or inf: no value there) the regula falsi steps stall; a
    bracket that has not halved in three steps takes a bisection step.

    Returns the final brackets as (b, a, f_b): b the last iterate, a the other end.
    """
    a, b = np.array(a, dtype=float), np.array(b, dtype=float)
    f_a, f_b = np.array(f_a, dtype=float), np.array(f_b, dtype=float)
    finite = lambda f: np.abs(np.where(np.isfinite(f), f, 0.0))  # noqa: E731
    f_scale = ftol * np.maximum(finite(f_a), finite(f_b))

    def closed(lo, hi):
        return np.abs(hi - lo) <= xtol + rtol * np.maximum(np.abs(lo), np.abs(hi))

    reference = np.abs(b - a)  # the width the next halving is measured against
    stalled = np.zeros(len(a), dtype=int)
    done = closed(a, b) | (np.abs(f_b) <= f_scale)
    for _ in range(iterations):
        todo = np.nonzero(~done)[0]
        if not len(todo):
            break
        at, bt, fat, fbt = a[todo], b[todo], f_a[todo], f_b[todo]
        with np.errstate(invalid="ignore", divide="ignore"):
            c = bt - fbt * (bt - at) / (fbt - fat)
        inside = np.isfinite(c) & (c > np.minimum(at, bt)) & (c < np.maximum(at, bt))
        c = np.where(inside & (stalled[todo] < 3), c, 0.5 * (at + bt))
        f_c = fn(c, todo)
        cross = np.sign(f_c) != np.sign(fbt)  # the root lies between b and c
        with np.errstate(invalid="ignore", divide="ignore"):
            m = 1.0 - f_c / fbt
        m = np.where(np.isfinite(m) & (m > 0.0), m, 0.5)
        a[todo], f_a[todo] = np.where(cross, bt, at), np.where(cross, fbt, m * fat)
        b[todo], f_b[todo] = c, f_c
        width = np.abs(b[todo] - a[todo])
        halved = width <= 0.5 * reference[todo]
        reference[todo] = np.where(halved, width, reference[todo])
        stalled[todo] = np.where(halved | (stalled[todo] >= 3), 0, stalled[todo] + 1)
        done[todo] = closed(a[todo], b[todo]) | (np.abs(f_c) <= f_scale[todo])
    return b, a, f_b


def bisect_predicate(pred, outside, inside, iterations: int = 64):
    """Boundaries between ``outside`` (pred False) and ``inside`` (pred True) points, by bisection."""
    outside, inside = np.array(outside, dtype=float), np.array(inside, dtype=float)
    for _ in range(iterations):
        mid = 0.5 * (outside + inside)
        ok = pred(mid)
        inside, outside = np.where(ok, mid, inside), np.where(ok, outside, mid)
    return inside
