"""Integrator kernel of the backlash gear equation (Zheng et al. 2022, Eqs. 3.6-3.8).

    m_e q'' + c q' + K_m(x) N(q) = W,    x' = z_g omega_g,

with q the dynamic transmission error [m], W = T / R_bp the line-of-action load [N], x the mesh
phase [rad] (one mesh cycle is 2 pi), K_m(x) = K0 + sum_n (a_n cos n x + b_n sin n x) and N the
dead zone of half-width b: N = q - b (drive flank, contact state +1), 0 (apart, 0), q + b (back
flank, -1).

Method: classical fourth-order Runge-Kutta on a fixed sub-step that tiles the communication step,
with each contact edge |q| = b located as an event. A trial step is taken with the right-hand side
of the current contact state (a smooth, linear extension across the edge). If it ends in another
state, the crossing time is found on the step's cubic Hermite interpolant by bisection, the step is
repeated up to that time, q is put exactly on the edge, and integration continues in the state the
velocity enters. So every sub-step integrates a smooth right-hand side and keeps fourth order.

The same source runs compiled by numba when numba is importable (``COMPILED``), and as plain
Python otherwise; both follow the same IEEE operations and are tested to agree.

This module is copied into every FMU's resources, so it must depend on numpy (and optionally numba)
only.
"""

import math

import numpy as np

try:  # pragma: no cover - exercised through both paths in the tests
    from numba import njit as _njit

    COMPILED = True

    def _jit(fn):
        return _njit(cache=False, nogil=True)(fn)

except ImportError:  # pragma: no cover
    COMPILED = False

    def _jit(fn):
        return fn


# Layout of the state vector.
TIME, DTE, DTE_RATE, PHASE, CONTACT = 0, 1, 2, 3, 4
STATE_SIZE = 5
# Layout of the parameter vector.
MASS, DAMPING, LOAD, PHASE_RATE, HALF_BACKLASH, DAMP_APART, MAX_STEP = 0, 1, 2, 3, 4, 5, 6
PARAM_SIZE = 7

TWO_PI = 2.0 * math.pi
MAX_EVENTS_PER_STEP = 16


def _build(jit):
    """Create the kernel functions, each passed through ``jit`` (numba's njit, or identity)."""

    @jit
    def _stiffness(coef, harmonics, x):
        k = coef[0]
        c1 = math.cos(x)
        s1 = math.sin(x)
        cn = c1
        sn = s1
        for n in range(1, harmonics + 1):
            k += coef[n] * cn + coef[harmonics + n] * sn
            cn, sn = cn * c1 - sn * s1, sn * c1 + cn * s1
        return k


    @jit
    def _acceleration(q, v, x, mode, coef, harmonics, p):
        b = p[HALF_BACKLASH]
        if mode == 1:
            elastic = _stiffness(coef, harmonics, x) * (q - b)
            damping = p[DAMPING]
        elif mode == -1:
            elastic = _stiffness(coef, harmonics, x) * (q + b)
            damping = p[DAMPING]
        else:
            elastic = 0.0
            damping = p[DAMPING] if p[DAMP_APART] > 0.0 else 0.0
        return (p[LOAD] - damping * v - elastic) / p[MASS]


    @jit
    def _rk4(q, v, x, h, mode, coef, harmonics, p):
        rate = p[PHASE_RATE]
        xm = x + 0.5 * h * rate
        xe = x + h * rate
        a1 = _acceleration(q, v, x, mode, coef, harmonics, p)
        q2 = q + 0.5 * h * v
        v2 = v + 0.5 * h * a1
        a2 = _acceleration(q2, v2, xm, mode, coef, harmonics, p)
        q3 = q + 0.5 * h * v2
        v3 = v + 0.5 * h * a2
        a3 = _acceleration(q3, v3, xm, mode, coef, harmonics, p)
        q4 = q + h * v3
        v4 = v + h * a3
        a4 = _acceleration(q4, v4, xe, mode, coef, harmonics, p)
        qn = q + h / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4)
        vn = v + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
        return qn, vn


    @jit
    def _contact(q, b):
        if q > b:
            return 1
        if q < -b:
            return -1
        return 0


    @jit
    def _entered(level, v, b):
        """Contact state entered when leaving the edge q = level with velocity v."""
        if b > 0.0:
            if level > 0.0:
                return 1 if v > 0.0 else 0
            return -1 if v < 0.0 else 0
        if v > 0.0:
            return 1
        if v < 0.0:
            return -1
        return 0


    @jit
    def _crossing(q0, v0, q1, v1, h, level):
        """Time in (0, h) where the cubic Hermite interpolant of the step reaches ``level``."""
        lo = 0.0
        hi = 1.0
        f_lo = q0 - level
        for _ in range(60):
            s = 0.5 * (lo + hi)
            s2 = s * s
            s3 = s2 * s
            value = (2 * s3 - 3 * s2 + 1) * q0 + (s3 - 2 * s2 + s) * h * v0 + (-2 * s3 + 3 * s2) * q1 + (s3 - s2) * h * v1
            f = value - level
            if (f > 0.0) == (f_lo > 0.0):
                lo = s
                f_lo = f
            else:
                hi = s
        return 0.5 * (lo + hi) * h


    @jit
    def _advance(state, coef, harmonics, p, duration):
        b = p[HALF_BACKLASH]
        rate = p[PHASE_RATE]
        steps = int(math.ceil(duration / p[MAX_STEP] - 1e-9))
        if steps < 1:
            steps = 1
        h_nominal = duration / steps
        t0 = state[TIME]
        q = state[DTE]
        v = state[DTE_RATE]
        x = state[PHASE]
        mode = int(state[CONTACT])
        events = 0
        for i in range(steps):
            remaining = h_nominal
            guard = 0
            while remaining > 0.0:
                h = remaining
                qn, vn = _rk4(q, v, x, h, mode, coef, harmonics, p)
                new_mode = _contact(qn, b)
                if new_mode == mode or guard >= MAX_EVENTS_PER_STEP:
                    q = qn
                    v = vn
                    x += rate * h
                    mode = new_mode
                    remaining = 0.0
                else:
                    if mode == 1:
                        level = b
                    elif mode == -1:
                        level = -b
                    else:
                        level = b if qn > b else -b
                    tau = _crossing(q, v, qn, vn, h, level)
                    qe, ve = _rk4(q, v, x, tau, mode, coef, harmonics, p)
                    q = level
                    v = ve
                    x += rate * tau
                    mode = _entered(level, ve, b)
                    remaining -= tau
                    if remaining <= 1e-12 * h_nominal:
                        remaining = 0.0
                    events += 1
                    guard += 1
            if not (math.isfinite(q) and math.isfinite(v)):
                return -1
        state[TIME] = t0 + duration
        state[DTE] = q
        state[DTE_RATE] = v
        state[PHASE] = x - TWO_PI * math.floor(x / TWO_PI)
        state[CONTACT] = float(mode)
        return events


    @jit
    def _interpolate(grid, table, value, out):
        """Linear interpolation of the rows of ``table`` at ``value`` on ``grid`` (clamped); returns the clamp flag."""
        n = grid.shape[0]
        flag = 0
        if value <= grid[0]:
            for j in range(table.shape[1]):
                out[j] = table[0, j]
            return -1 if value < grid[0] else 0
        if value >= grid[n - 1]:
            for j in range(table.shape[1]):
                out[j] = table[n - 1, j]
            return 1 if value > grid[n - 1] else 0
        lo = 0
        hi = n - 1
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if grid[mid] <= value:
                lo = mid
            else:
                hi = mid
        w = (value - grid[lo]) / (grid[hi] - grid[lo])
        for j in range(table.shape[1]):
            out[j] = (1.0 - w) * table[lo, j] + w * table[hi, j]
        return flag


    return _advance, _stiffness, _interpolate


_compiled = _build(_jit)
_python = _build(lambda fn: fn)
advance, stiffness, interpolate = _compiled
# The interpreted twins, for hosts without numba and for the equivalence tests.
advance_python, stiffness_python, interpolate_python = _python


def new_state():
    """A zeroed state vector (time, q, q', phase, contact state)."""
    return np.zeros(STATE_SIZE)


def new_params():
    """A zeroed parameter vector (mass, damping, load, phase rate, b, damp-apart flag, max step)."""
    return np.zeros(PARAM_SIZE)


def contact_state(q, b):
    """Contact state of a DTE q with half backlash b: 1 drive flank, 0 apart, -1 back flank."""
    if q > b:
        return 1
    if q < -b:
        return -1
    return 0
