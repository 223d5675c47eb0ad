"""The tooth beam compliance (Eqs. 2.1-2.4) against a direct Cartesian integration of the same beam.

Independent of the paper's parametric forms: the involute is traced in the tooth's own frame
(x along the centre line, y the half thickness), and the potential energies of bending, shear and
axial compression of a cantilever clamped at the base circle are integrated in x.
"""

import math

import numpy as np
import pytest

from beam_reference import cartesian_compliance
from model import load_pair, mesh_geometry
from model.stiffness import crack_root_half_thickness, cracked_tooth_compliance, tooth_compliance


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


@pytest.mark.parametrize("name", ["A", "B-1.75"])
@pytest.mark.parametrize("depth_fraction, angle_deg", [(0.2, 45.0), (0.6, 45.0), (0.9, 70.0)])
def test_cracked_beam_matches_cartesian_integration(name, depth_fraction, angle_deg):
    """A root crack (Chen and Shao 2011) from shallow to nearly through the half tooth, against the
    Cartesian energy integrals with the cracked sections written out independently."""
    pair = load_pair(name)
    g = mesh_geometry(pair)
    body = g.pinion
    if body.root_radius > body.base_radius:
        body = type(body)(**{**body.__dict__, "root_radius": body.base_radius * 0.999})
    h_c = crack_root_half_thickness(body)
    assert h_c == pytest.approx(body.base_radius * math.sin(body.base_half_angle), rel=1e-14)
    nu = math.radians(angle_deg)
    depth = depth_fraction * h_c / math.sin(nu)
    args = (pair.youngs_modulus, pair.poisson_ratio, pair.face_width)
    lo, hi = g.pinion_tooth_range
    for a in np.linspace(lo, hi, 5):
        ours = float(cracked_tooth_compliance(body, a, *args, depth, nu))
        ref = cartesian_compliance(body, a, *args, crack_tip=h_c - depth * math.sin(nu))
        assert ours == pytest.approx(ref, rel=1e-6)
        assert ours > float(tooth_compliance(body, a, *args)) * (1 + 0.01 * depth_fraction)


def test_a_vanishing_crack_is_the_whole_tooth_and_deeper_is_softer():
    pair = load_pair("B-1.37")
    g = mesh_geometry(pair)
    body = g.pinion
    args = (pair.youngs_modulus, pair.poisson_ratio, pair.face_width)
    a = np.linspace(*g.pinion_tooth_range, 7)
    whole = tooth_compliance(body, a, *args)
    np.testing.assert_allclose(cracked_tooth_compliance(body, a, *args, 1e-12, 0.7), whole, rtol=1e-11)
    h_c = crack_root_half_thickness(body)
    c = [cracked_tooth_compliance(body, a, *args, f * h_c / math.sin(0.7), 0.7) for f in (0.25, 0.5, 0.75)]
    assert np.all(c[0] < c[1]) and np.all(c[1] < c[2])
    with pytest.raises(ValueError, match="centre line"):
        cracked_tooth_compliance(body, a, *args, h_c / math.sin(0.7), 0.7)


def test_root_above_base_circle_shortens_the_beam():
    pair = load_pair("B-1.75")
    body = mesh_geometry(pair).pinion
    assert body.root_radius > body.base_radius
    longer = type(body)(**{**body.__dict__, "root_radius": body.base_radius * 0.999})
    a = np.linspace(0.1, 0.4, 4)
    args = (pair.youngs_modulus, pair.poisson_ratio, pair.face_width)
    assert np.all(tooth_compliance(body, a, *args) < tooth_compliance(longer, a, *args))
