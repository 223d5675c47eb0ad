"""Integrator kernel of the backlash gear equation (Zheng et al. 2022, Eqs. 3.6-3.8).

    m_e q'' + c q' + K_m(x) N(q) = W,    x' = z_g omega_g,

with q the dynamic transmission error [m], W = T / R_bp the line-of-action load [N], x the mesh
phase [rad] (one mesh cycle is 2 pi), K_m(x) = K0 + sum_n (a_n cos n x + b_n sin n x) and N the
dead zone of half-width b: N = q - b (drive flank, contact state +1), 0 (apart, 0), q + b (back
flank, -1).

Method: classical fourth-order Runge-Kutta on a fixed sub-step that tiles the communication step,
with each contact edge |q| = b located as an event.

Energy bookkeeping (for the energy audit of a drivetrain), per communication step with the load W
and the gear's line speed u_g = R_bg omega_g held:

* dissipated energy, int c q'^2 dt, by the RK4 quadrature of each accepted sub-step,
  h/6 (v1^2 + 2 v2^2 + 2 v3^2 + v4^2) with c of its contact state;
* input work int T omega_p dt = W int (q' + u_g) dt = W (Delta q + u_g h), and output work
  int R_bg F omega_g dt = u_g int F dt = u_g (W h - m Delta q'): the RK4 update
  m (v_new - v) = h/6 sum (W - F_i) makes both the integrator's own quadrature of the force;
* potential energy 1/2 K_m(x) N(q)^2 at the step end. A trial step is taken with the right-hand side
of the current contact state (a smooth, linear extension across the edge). If it ends in another
state, the crossing time is found on the step's cubic Hermite interpolant by bisection, the step is
repeated up to that time, q is put exactly on the edge, and integration continues in the state the
velocity enters. So every sub-step integrates a smooth right-hand side and keeps fourth order.

The same source runs compiled by numba when numba is importable (``COMPILED``), and as plain
Python otherwise (:func:`interpreted` loads that twin); both follow the same IEEE operations and
are tested to agree. Every function is at module level, so numba can cache the compiled code on
disk: a module loaded with ``_CACHE = True`` preset in its namespace compiles with
``cache=True`` (the slave's ``load_kernel`` does that from a per-user copy of this file, so every
process after the first loads the machine code instead of compiling it).

``sweep_point`` integrates a whole frequency point of a stepped sweep (the transient cycles and
the recorded samples) in one call, step for step what the same communication steps through
``advance`` give.

This module is copied into every FMU's resources, so it must depend on numpy (and optionally numba)
only.
"""

import importlib.util
import math

import numpy as np

# Set in the module's namespace before it runs (see the module docstring and ``interpreted``).
_INTERPRETED = globals().get("_INTERPRETED", False)
_CACHE = globals().get("_CACHE", False)

COMPILED = False
if not _INTERPRETED:
    try:  # pragma: no cover - exercised through both paths in the tests
        from numba import njit as _njit

        COMPILED = True
    except ImportError:  # pragma: no cover
        pass


def _jit(fn):
    """numba's njit (with the on-disk cache when ``_CACHE``), or the plain function."""
    return _njit(cache=bool(_CACHE))(fn) if COMPILED else fn


# Layout of the state vector: K_m, the mesh force and the potential energy are outputs at its time;
# the dissipated energy and the input and output work accumulate from t = 0; GEAR_SPEED is the gear
# speed the last step held (the pinion mass model keeps omega_p across a change of it).
TIME, DTE, DTE_RATE, PHASE, CONTACT, STIFFNESS, FORCE = 0, 1, 2, 3, 4, 5, 6
DISSIPATED, INPUT_WORK, OUTPUT_WORK, POTENTIAL, GEAR_SPEED = 7, 8, 9, 10, 11
STATE_SIZE = 12
# Layout of the parameter vector; LINE_SPEED is u_g = R_bg omega_g [m/s].
MASS, DAMPING, LOAD, PHASE_RATE, HALF_BACKLASH, DAMP_APART, MAX_STEP, LINE_SPEED = 0, 1, 2, 3, 4, 5, 6, 7
PARAM_SIZE = 8

TWO_PI = 2.0 * math.pi
MAX_EVENTS_PER_STEP = 16


@_jit
def _stiffness_cs(coef, harmonics, c1, s1):
    """K_m at the phase whose cosine and sine are c1, s1 (harmonics by angle addition)."""
    k = coef[0]
    cn = c1
    sn = s1
    for n in range(1, harmonics + 1):
        k += coef[n] * cn + coef[harmonics + n] * sn
        cn, sn = cn * c1 - sn * s1, sn * c1 + cn * s1
    return k

@_jit
def stiffness(coef, harmonics, x):
    return _stiffness_cs(coef, harmonics, math.cos(x), math.sin(x))

@_jit
def _acceleration(q, v, k, mode, p):
    """q'' for stiffness k in contact state ``mode``."""
    b = p[HALF_BACKLASH]
    if mode == 1:
        return (p[LOAD] - p[DAMPING] * v - k * (q - b)) / p[MASS]
    if mode == -1:
        return (p[LOAD] - p[DAMPING] * v - k * (q + b)) / p[MASS]
    damping = p[DAMPING] if p[DAMP_APART] > 0.0 else 0.0
    return (p[LOAD] - damping * v) / p[MASS]

@_jit
def _rk4(q, v, h, k_start, k_mid, k_end, mode, p):
    """One classical RK4 step of length h, given K_m at the start, middle and end of the step.

    Returns q, q' at its end and the RK4 quadrature of int q'^2 dt over it.
    """
    a1 = _acceleration(q, v, k_start, mode, p)
    v2 = v + 0.5 * h * a1
    a2 = _acceleration(q + 0.5 * h * v, v2, k_mid, mode, p)
    v3 = v + 0.5 * h * a2
    a3 = _acceleration(q + 0.5 * h * v2, v3, k_mid, mode, p)
    v4 = v + h * a3
    a4 = _acceleration(q + h * v3, v4, k_end, mode, p)
    square = h / 6.0 * (v * v + 2.0 * v2 * v2 + 2.0 * v3 * v3 + v4 * v4)
    return q + h / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4), v + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4), square

@_jit
def _damping_of(mode, p):
    """The damping coefficient acting in contact state ``mode`` [N s/m]."""
    if mode != 0 or p[DAMP_APART] > 0.0:
        return p[DAMPING]
    return 0.0

@_jit
def _contact(q, b):
    """Contact state of a DTE q with half backlash b: 1 drive flank, 0 apart, -1 back flank."""
    if q > b:
        return 1
    if q < -b:
        return -1
    return 0

@_jit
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

@_jit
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

@_jit
def outputs(state, coef, harmonics, p):
    """Store K_m(x) and the mesh force K_m N(q) + c q' (c per the contact state) in the state."""
    k = stiffness(coef, harmonics, state[PHASE])
    q = state[DTE]
    v = state[DTE_RATE]
    b = p[HALF_BACKLASH]
    mode = int(state[CONTACT])
    if mode == 1:
        force = k * (q - b) + p[DAMPING] * v
    elif mode == -1:
        force = k * (q + b) + p[DAMPING] * v
    else:
        force = p[DAMPING] * v if p[DAMP_APART] > 0.0 else 0.0
    state[STIFFNESS] = k
    state[FORCE] = force
    if mode == 1:
        state[POTENTIAL] = 0.5 * k * (q - b) * (q - b)
    elif mode == -1:
        state[POTENTIAL] = 0.5 * k * (q + b) * (q + b)
    else:
        state[POTENTIAL] = 0.0

@_jit
def advance(state, coef, harmonics, p, duration):
    """Integrate ``duration`` seconds in place; returns the number of contact events, -1 if not finite.

    The state is written back only when the step ends finite.
    """
    b = p[HALF_BACKLASH]
    rate = p[PHASE_RATE]
    steps = int(math.ceil(duration / p[MAX_STEP] - 1e-9))
    if steps < 1:
        steps = 1
    h_nominal = duration / steps
    q = state[DTE]
    v = state[DTE_RATE]
    q_start = q
    v_start = v
    dissipated = 0.0
    x0 = state[PHASE]
    mode = int(state[CONTACT])
    # The phase at the sub-step ends is x0 + i rate h, its cosine and sine follow by rotation.
    ch = math.cos(0.5 * rate * h_nominal)
    sh = math.sin(0.5 * rate * h_nominal)
    c0 = math.cos(x0)
    s0 = math.sin(x0)
    k0 = _stiffness_cs(coef, harmonics, c0, s0)
    events = 0
    for i in range(steps):
        cm = c0 * ch - s0 * sh
        sm = s0 * ch + c0 * sh
        c1 = cm * ch - sm * sh
        s1 = sm * ch + cm * sh
        if (i & 63) == 63:  # re-anchor the rotation on the exact phase against round-off drift
            x1 = x0 + (i + 1) * rate * h_nominal
            c1 = math.cos(x1)
            s1 = math.sin(x1)
        km = _stiffness_cs(coef, harmonics, cm, sm)
        k1 = _stiffness_cs(coef, harmonics, c1, s1)
        qn, vn, sq = _rk4(q, v, h_nominal, k0, km, k1, mode, p)
        new_mode = _contact(qn, b)
        if new_mode != mode:
            # Locate the edge crossings inside this sub-step, each on a smooth right-hand side.
            xs = x0 + i * rate * h_nominal
            t_in = 0.0
            guard = 0
            while new_mode != mode and guard < MAX_EVENTS_PER_STEP:
                if mode == 1:
                    level = b
                elif mode == -1:
                    level = -b
                else:
                    level = b if qn > b else -b
                h = h_nominal - t_in
                tau = _crossing(q, v, qn, vn, h, level)
                xa = xs + rate * t_in
                ka = stiffness(coef, harmonics, xa)
                qe, ve, sq_e = _rk4(q, v, tau, ka, stiffness(coef, harmonics, xa + 0.5 * rate * tau),
                                    stiffness(coef, harmonics, xa + rate * tau), mode, p)
                dissipated += _damping_of(mode, p) * sq_e
                q = level
                v = ve
                mode = _entered(level, ve, b)
                t_in += tau
                events += 1
                guard += 1
                h = h_nominal - t_in
                if h <= 1e-12 * h_nominal:
                    qn, vn, sq = q, v, 0.0
                    break
                xa = xs + rate * t_in
                qn, vn, sq = _rk4(q, v, h, stiffness(coef, harmonics, xa), stiffness(coef, harmonics, xa + 0.5 * rate * h),
                                  k1, mode, p)
                new_mode = _contact(qn, b)
            dissipated += _damping_of(mode, p) * sq  # the last piece, integrated in this state
            mode = new_mode
        else:
            dissipated += _damping_of(mode, p) * sq
        q = qn
        v = vn
        c0 = c1
        s0 = s1
        k0 = k1
        if not (math.isfinite(q) and math.isfinite(v)):
            return -1
    x = x0 + rate * duration
    load = p[LOAD]
    line = p[LINE_SPEED]
    state[TIME] = state[TIME] + duration
    state[DISSIPATED] = state[DISSIPATED] + dissipated
    state[INPUT_WORK] = state[INPUT_WORK] + load * ((q - q_start) + line * duration)
    state[OUTPUT_WORK] = state[OUTPUT_WORK] + line * (load * duration - p[MASS] * (v - v_start))
    state[DTE] = q
    state[DTE_RATE] = v
    state[PHASE] = x - TWO_PI * math.floor(x / TWO_PI)
    state[CONTACT] = float(mode)
    outputs(state, coef, harmonics, p)
    return events

@_jit
def interpolate(grid, table, value, out):
    """Linear interpolation of the rows of ``table`` at ``value`` on ``grid``, clamped at the ends.

    Returns -1 or +1 when ``value`` lies below or above the grid (clamped), else 0.
    """
    n = grid.shape[0]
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
    return 0


@_jit
def sweep_point(state, coef, harmonics, p, period, transient_cycles, samples_per_cycle, q_out, contact_out):
    """One frequency point of a stepped sweep in one call; returns 0, or -1 if a step diverged.

    ``transient_cycles`` communication steps of one period each, then ``len(q_out)`` steps of
    period / samples_per_cycle with q and the contact state sampled after each: the same
    ``advance`` calls, in the same order, as the step-by-step path (``p`` holds the point's phase
    rate, line speed and sub-step limit). A diverged step leaves the state as it was before that step.
    """
    for _ in range(transient_cycles):
        if advance(state, coef, harmonics, p, period) < 0:
            return -1
    h = period / samples_per_cycle
    for j in range(q_out.shape[0]):
        if advance(state, coef, harmonics, p, h) < 0:
            return -1
        q_out[j] = state[DTE]
        contact_out[j] = int(state[CONTACT])
    return 0


# The contact state as a plain Python function (the slave calls it outside the integrator).
contact_state = getattr(_contact, "py_func", _contact)


def interpreted():
    """This module's plain-Python twin: the same source run without numba (for hosts without it,
    and for the tests that compare the two)."""
    spec = importlib.util.spec_from_file_location(__name__ + "_interpreted", __file__)
    module = importlib.util.module_from_spec(spec)
    module.__dict__["_INTERPRETED"] = True
    spec.loader.exec_module(module)
    return module


def new_state():
    """A zeroed state vector (time, q, q', phase, contact state, K_m, mesh force, energies, held gear speed)."""
    return np.zeros(STATE_SIZE)


def new_params():
    """A zeroed parameter vector (mass, damping, load, phase rate, b, damp-apart flag, max step, line speed)."""
    return np.zeros(PARAM_SIZE)
