"""The tooth beam compliance (Eqs. 2.1-2.4) against a direct Cartesian integration of the same beam.

Independent of the paper's parametric forms: the involute is traced in the tooth's own frame
(x along the centre line, y the half thickness), and the potential energies of bending, shear and
axial compression of a cantilever clamped at the base circle are integrated in x.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from model import load_pair, mesh_geometry
from model.stiffness import tooth_compliance


def cartesian_compliance(body, alpha_f, e, nu, width):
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
        area, inertia = 2 * y * width, (2 * y) ** 3 * width / 12
        if kind == "bending":
            f = ((x1 - x) * ca - y1 * sa) ** 2 / (e * inertia)
        elif kind == "shear":
            f = 1.2 * ca**2 / (g * area)
        else:
            f = sa**2 / (e * area)
        return f * dx_du(u)

    return sum(quad(integrand, 0.0, u_load, args=(k,), epsabs=0, epsrel=1e-11, limit=200)[0] for k in ("bending", "shear", "axial"))


@pytest.mark.parametrize("name", ["A", "B-1.75"])
def test_beam_compliance_matches_cartesian_integration(name):
    pair = load_pair(name)
    g = mesh_geometry(pair)
    body = g.pinion
    if body.root_radius > body.base_radius:  # compare on the stretch both integrate: clamp at the base circle
        body = type(body)(**{**body.__dict__, "root_radius": body.base_radius * 0.999})
    lo, hi = g.pinion_tooth_range
    for a in np.linspace(lo, hi, 5):
        ours = float(tooth_compliance(body, a, pair.youngs_modulus, pair.poisson_ratio, pair.face_width))
        ref = cartesian_compliance(body, a, pair.youngs_modulus, pair.poisson_ratio, pair.face_width)
        assert ours == pytest.approx(ref, rel=1e-6)


def test_root_above_base_circle_shortens_the_beam():
    pair = load_pair("B-1.75")
    body = mesh_geometry(pair).pinion
    assert body.root_radius > body.base_radius
    longer = type(body)(**{**body.__dict__, "root_radius": body.base_radius * 0.999})
    a = np.linspace(0.1, 0.4, 4)
    args = (pair.youngs_modulus, pair.poisson_ratio, pair.face_width)
    assert np.all(tooth_compliance(body, a, *args) < tooth_compliance(longer, a, *args))
