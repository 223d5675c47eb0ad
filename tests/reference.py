"""An independent reference integration of the backlash gear equation with scipy.

solve_ivp(DOP853, rtol=1e-10) on each smooth piece, with the contact edges |q| = b as terminal
events and a restart in the state the velocity enters: nothing is shared with the FMU's kernel but
the equation itself.
"""


import numpy as np
from scipy.integrate import solve_ivp


def stiffness(coef, harmonics, x):
    n = np.arange(1, harmonics + 1)
    return coef[0] + np.sum(coef[1 : harmonics + 1] * np.cos(n * x) + coef[harmonics + 1 :] * np.sin(n * x))


def reference_dte(coef, harmonics, mass, damping, load, rate, half_backlash, q0, v0, x0, times, damp_apart=True):
    """DTE q(t) and q'(t) at ``times`` (starting at times[0]) for constant load and phase rate."""
    b = half_backlash

    def contact(q):
        return 1 if q > b else (-1 if q < -b else 0)

    def rhs_for(mode):
        def rhs(t, y):
            q, v = y
            x = x0 + rate * (t - times[0])
            if mode == 0:
                el, c = 0.0, (damping if damp_apart else 0.0)
            else:
                el, c = stiffness(coef, harmonics, x) * (q - mode * b), damping
            return [v, (load - c * v - el) / mass]

        return rhs

    def edge(level):
        def ev(t, y):
            return y[0] - level

        ev.terminal = True
        return ev

    out_q = np.empty(len(times))
    out_v = np.empty(len(times))
    out_q[0], out_v[0] = q0, v0
    t, y, mode = times[0], np.array([q0, v0]), contact(q0)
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
            level = b if abs(y[0] - b) < abs(y[0] + b) else -b
            y[0] = level
            v = y[1]
            if b > 0:
                mode = (1 if v > 0 else 0) if level > 0 else (-1 if v < 0 else 0)
            else:
                mode = 1 if v > 0 else -1
            # step off the edge so the event at the start is not found again
            sol2 = solve_ivp(rhs_for(mode), (t, t + 1e-12), y, method="DOP853", rtol=1e-10, atol=[1e-17, 1e-13])
            t, y = sol2.t[-1], sol2.y[:, -1]
        else:
            break
    return out_q, out_v
