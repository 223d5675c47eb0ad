"""An independent reference integration of the backlash gear equation with scipy.

    m q'' + c (q' - epsilon') + K_m(x) N(q - epsilon(x)) = W,   x = x0 + rate t,

solve_ivp(DOP853, rtol=1e-10) on each smooth piece, in q itself (the kernel integrates the mesh
deflection u = q - epsilon instead), with the contact edges q - epsilon(x) = +-b as terminal
events and a restart in the state the relative velocity enters: nothing is shared with the FMU's
kernel but the equation. The coefficients are the kernel's layout [K0, a_n, b_n, e_0, e_n, f_n].
"""


import math

import numpy as np
from scipy.integrate import solve_ivp


def _series(coef, first, harmonics, x, derivative=0):
    """mean + sum (c_n cos n x + s_n sin n x) from coef[first:], or its first derivative in x: the
    terms one by one in plain floats (the solver calls this some 10^6 times; numpy's per-call cost
    made it the reference's largest)."""
    total = 0.0 if derivative else float(coef[first])
    for n in range(1, harmonics + 1):
        c, s = float(coef[first + n]), float(coef[first + harmonics + n])
        cn, sn = math.cos(n * x), math.sin(n * x)
        total += n * (s * cn - c * sn) if derivative else c * cn + s * sn
    return total


def stiffness(coef, harmonics, x):
    return _series(coef, 0, harmonics, x)


def epsilon(coef, harmonics, x, derivative=0):
    return _series(coef, 2 * harmonics + 1, harmonics, x, derivative)


def reference_dte(coef, harmonics, mass, damping, load, rate, half_backlash, q0, v0, x0, times, damp_apart=True):
    """DTE q(t) and q'(t) at ``times`` (starting at times[0]) for constant load and phase rate."""
    b = half_backlash

    def phase(t):
        return x0 + rate * (t - times[0])

    def relative(t, y):
        """(q - epsilon, q' - epsilon') at time t."""
        x = phase(t)
        return y[0] - epsilon(coef, harmonics, x), y[1] - rate * epsilon(coef, harmonics, x, 1)

    def contact(u):
        return 1 if u > b else (-1 if u < -b else 0)

    def rhs_for(mode):
        def rhs(t, y):
            u, w = relative(t, y)
            if mode == 0:
                el, c = 0.0, (damping if damp_apart else 0.0)
            else:
                el, c = stiffness(coef, harmonics, phase(t)) * (u - mode * b), damping
            return [y[1], (load - c * w - el) / mass]

        return rhs

    def edge(level):
        def ev(t, y):
            return relative(t, y)[0] - level

        ev.terminal = True
        return ev

    out_q = np.empty(len(times))
    out_v = np.empty(len(times))
    out_q[0], out_v[0] = q0, v0
    t, y = times[0], np.array([q0, v0])
    mode = contact(relative(t, y)[0])
    i = 1
    while i < len(times):
        events = [edge(b), edge(-b)]
        sol = solve_ivp(rhs_for(mode), (t, times[-1]), y, method="DOP853", rtol=1e-10, atol=[1e-17, 1e-13],
                        events=events, dense_output=True)
        t_end = sol.t[-1]
        while i < len(times) and times[i] <= t_end:
            out_q[i], out_v[i] = sol.sol(times[i])
            i += 1
        if sol.status == 1:  # an edge was reached
            t = t_end
            y = sol.y[:, -1].copy()
            u, w = relative(t, y)
            level = b if abs(u - b) < abs(u + b) else -b
            y[0] += level - u  # exactly on the edge
            if b > 0:
                mode = (1 if w > 0 else 0) if level > 0 else (-1 if w < 0 else 0)
            else:
                mode = 1 if w > 0 else -1
            # step off the edge so the event at the start is not found again
            sol2 = solve_ivp(rhs_for(mode), (t, t + 1e-12), y, method="DOP853", rtol=1e-10, atol=[1e-17, 1e-13])
            t, y = sol2.t[-1], sol2.y[:, -1]
        else:
            break
    return out_q, out_v
