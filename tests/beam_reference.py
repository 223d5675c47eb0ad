"""An independent tooth beam: the involute traced in the tooth's own frame (x along the centre
line, y the half thickness) and the potential energies of bending, shear and axial compression of a
cantilever clamped at the base circle integrated in x with scipy's quad, optionally with the
cracked sections of Chen and Shao (2011). Used by tests/test_tooth.py and tests/test_hunting.py.
"""

import math

from scipy.integrate import quad
from scipy.optimize import brentq


def cartesian_compliance(body, alpha_f, e, nu, width, crack_tip=None):
    """The beam clamped at the base circle; ``crack_tip`` h_q [m]: a root crack whose tip lies h_q
    from the centre line, so that sections with y > h_q have the thickness y + h_q (Chen and Shao
    2011), with quad told where that starts."""
    rb, theta_b = body.base_radius, body.base_half_angle

    def point(u):  # involute point of roll angle u: polar radius and angle from the centre line
        r = rb * math.sqrt(1 + u * u)
        psi = theta_b - (u - math.atan(u))
        return r * math.cos(psi), r * math.sin(psi)

    def dx_du(u):
        r = rb * math.sqrt(1 + u * u)
        psi = theta_b - (u - math.atan(u))
        return rb * u / math.sqrt(1 + u * u) * math.cos(psi) + r * math.sin(psi) * u * u / (1 + u * u)

    u_load = alpha_f + theta_b
    x1, y1 = point(u_load)
    # the load acts at the centre line (Yang and Sun's convention used by Eqs. 2.2-2.4)
    g = e / (2 * (1 + nu))
    ca, sa = math.cos(alpha_f), math.sin(alpha_f)

    def integrand(u, kind):
        x, y = point(u)
        thickness = y + crack_tip if crack_tip is not None and y > crack_tip else 2 * y
        area, inertia = thickness * width, thickness**3 * width / 12
        if kind == "bending":
            f = ((x1 - x) * ca - y1 * sa) ** 2 / (e * inertia)
        elif kind == "shear":
            f = 1.2 * ca**2 / (g * area)
        else:
            f = sa**2 / (e * area)
        return f * dx_du(u)

    points = None
    if crack_tip is not None and point(u_load)[1] < crack_tip:  # the limit line meets the flank below the load
        points = [brentq(lambda u: point(u)[1] - crack_tip, 0.0, u_load, xtol=1e-15)]
    return sum(quad(integrand, 0.0, u_load, args=(k,), points=points, epsabs=0, epsrel=1e-11, limit=200)[0]
               for k in ("bending", "shear", "axial"))
