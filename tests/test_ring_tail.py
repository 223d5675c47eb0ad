"""The ring series with its closed-form tail against the brute-force sum of every harmonic.

``ring_compliance(method="tail")`` sums the first N orders and the rest in closed form
(summation by parts, Euler-Maclaurin). The reference is the brute-force sum of every order up to
2^18, with one Richardson step on the partial sums at 2^17 and 2^18 (the terms fall like n^-3, so
the remainder falls like N^-2): its own truncation is below 1e-8 of the largest coefficient.
Covered: h = R_f / R_int from 1.2 to 20 and theta_f from 0.1 to 0.49 of the pitch, i.e. from a
wide root land to an almost closed one (the slowest oscillation of the terms).
"""

import dataclasses
import math

import numpy as np
import pytest

from model import load_pair, mesh_geometry
from model import foundation as F

PAIR = load_pair("B-1.37")
BODY = mesh_geometry(PAIR).pinion
CASES = [(z, h, frac) for z in (18, 50, 100) for h in (1.2, 5.0, 20.0) for frac in (0.1, 0.49)]


def _body(teeth, h, frac):
    return dataclasses.replace(BODY, teeth=teeth, fillet_half_angle=frac * 2 * math.pi / teeth,
                               bore_radius=BODY.root_radius / h)


def _brute(body):
    """Every order up to 2^18 term by term, then S(2N) + (S(2N) - S(N)) / 3 (no tail formula)."""
    kappa = F.kolosov_constant(0.3, "strain")
    shifts = [s * 2 * math.pi / body.teeth for s in range(-2, 3)]
    args = (kappa, body.root_to_bore_ratio, body.fillet_half_angle, shifts)
    half = F._exact_terms(np.arange(1 << 17), *args)
    full = half + F._exact_terms(np.arange(1 << 17, 1 << 18), *args)
    return full + (full - half) / 3.0


@pytest.mark.parametrize("teeth,h,frac", CASES)
def test_tail_matches_brute_force(teeth, h, frac):
    body = _body(teeth, h, frac)
    tail = F.ring_compliance(body, PAIR.youngs_modulus, 0.3, 0.02, "strain")
    reference = _brute(body)
    scale = np.abs(reference[2]).max()
    error = np.abs(tail.shifted - reference).max() / scale
    assert tail.terms < 20_000 and tail.change < 1e-6
    assert error < 1e-6
    assert error < 2.0 * tail.change + 2e-8  # the reported accuracy is honest
    # Without the tail the same N orders are far off: the tail is what makes them enough.
    shifts = [s * 2 * math.pi / teeth for s in range(-2, 3)]
    kappa = F.kolosov_constant(0.3, "strain")
    truncated = F._exact_terms(np.arange(tail.terms), kappa, h, body.fillet_half_angle, shifts)
    assert np.abs(truncated - reference).max() / scale > 30 * max(error, 1e-8)


def test_frequency_split_reproduces_each_term():
    """The sinusoid split of one order's term (the tail's input) equals the term itself."""
    kappa, theta_f = F.kolosov_constant(0.3, "stress"), 0.06
    n = np.arange(1500, 1508)
    transfer = F.ring_transfer(n, kappa, 3.0)
    shapes = F._shape_coefficients(n, theta_f)
    products = F._term_products(n.astype(float), kappa, theta_f)
    for shift in (0.0, 0.1257, -0.2513):
        direct = np.array([F._work_matrix(n[i:i + 1], transfer[i:i + 1], tuple(x[i:i + 1] for x in shapes), shift)
                           for i in range(len(n))])
        split = sum(p * np.cos(n * w)[:, None, None] + q * np.sin(n * w)[:, None, None]
                    for w, p, q in F._frequency_parts(products, theta_f, shift))
        assert np.abs(direct - split).max() <= 1e-12 * np.abs(direct).max()


def test_pair_bodies_tail_against_brute_force():
    """The built-in pairs' bodies: the default (tail) series equals the brute-force one within 1e-6."""
    for name in ("A", "B-1.75", "hcr-40-60"):
        pair = load_pair(name)
        g = mesh_geometry(pair)
        for body in (g.pinion, g.gear):
            args = (body, pair.youngs_modulus, pair.poisson_ratio, pair.face_width, "stress")
            tail = F.ring_compliance(*args)
            reference = F.ring_compliance(*args, method="brute")  # today's default (65 536 orders)
            assert np.abs(tail.shifted - reference.shifted).max() / np.abs(reference.local).max() < 1e-6
