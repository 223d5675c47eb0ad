"""The elastic-ring fillet foundation: elasticity checks, Sainsot, reciprocity, convergence."""

import math

import numpy as np
import pytest

from model import load_pair, mesh_geometry
from model.foundation import (
    SainsotRangeWarning,
    kolosov_constant,
    ring_compliance,
    ring_transfer,
    sainsot_compliance,
)
from model.geometry import moment_arm
from model.ring_transfer import _hooke_tractions


def _fd_stresses(n, disp, kappa, x, h=1e-5):
    """(sigma_rr, sigma_tt, sigma_rt) / mu of 2 mu (u_r, u_theta) = (U cos n t, V sin n t), by central differences."""
    lam = (3 - kappa) / (kappa - 1)
    u, v = disp(x)
    du = (disp(x + h)[0] - disp(x - h)[0]) / (2 * h)
    dv = (disp(x + h)[1] - disp(x - h)[1]) / (2 * h)
    tr = du + (u + n * v) / x
    srr = 0.5 * (lam * tr + 2 * du)
    stt = 0.5 * (lam * tr + 2 * (u + n * v) / x)
    srt = 0.5 * (dv - (v + n * u) / x)
    return srr, stt, srt


def _equilibrium_residual(n, disp, kappa, r, h=1e-5):
    """Navier equilibrium of 2 mu (u_r, u_theta) = (U(r) cos n t, V(r) sin n t), by central differences."""

    def stresses(x):
        return _fd_stresses(n, disp, kappa, x, h)

    srr, stt, srt = stresses(r)
    d_srr = (stresses(r + h)[0] - stresses(r - h)[0]) / (2 * h)
    d_srt = (stresses(r + h)[2] - stresses(r - h)[2]) / (2 * h)
    radial = d_srr + n * srt / r + (srr - stt) / r
    tangential = d_srt - n * stt / r + 2 * srt / r
    return radial, tangential, max(abs(srr), abs(stt), abs(srt))


@pytest.mark.parametrize("kappa", [kolosov_constant(0.3, "strain"), kolosov_constant(0.3, "stress")])
@pytest.mark.parametrize("n", [2, 3, 7])
def test_michell_displacements_satisfy_navier(n, kappa):
    """Each displacement of the ring basis is an elastic equilibrium field (independent of the solve)."""
    terms = [(n - 1, -n, n), (n + 1, kappa - n - 1, kappa + n + 1), (-n - 1, n, n), (-n + 1, kappa + n - 1, -(kappa - n + 1))]
    for q, c, d in terms:
        radial, tangential, scale = _equilibrium_residual(n, lambda x: (c * x**q, d * x**q), kappa, 0.8)
        assert abs(radial) < 1e-6 * scale and abs(tangential) < 1e-6 * scale
        # and the traction formula used by the solver agrees with the finite-difference stresses
        r = 0.8
        srr, srt = _hooke_tractions(n, q, c, d, kappa)  # per unit r^(q - 1)
        fd_rr, _, fd_rt = _fd_stresses(n, lambda x: (c * x**q, d * x**q), kappa, r)
        size = max(abs(fd_rr), abs(fd_rt))
        assert abs(srr * r ** (q - 1) - fd_rr) < 1e-7 * size and abs(srt * r ** (q - 1) - fd_rt) < 1e-7 * size


@pytest.mark.parametrize("kappa", [1.8, 2.08])
def test_order_one_log_term_satisfies_navier(kappa):
    disp = lambda x: (2 * kappa * math.log(x) - 1.0, -1.0 - 2 * kappa * math.log(x))
    radial, tangential, scale = _equilibrium_residual(1, disp, kappa, 0.7)
    assert abs(radial) < 1e-6 * scale and abs(tangential) < 1e-6 * scale


@pytest.mark.parametrize("h", [1.2, 2.4, 7.0, 40.0])
def test_ring_transfer_is_reciprocal_and_finite(h):
    """Betti per harmonic: the off-diagonal transfer terms are equal; nothing overflows for large n, h."""
    t = ring_transfer(np.arange(0, 4000, 37), kolosov_constant(0.3, "stress"), h)
    assert np.all(np.isfinite(t))
    assert np.allclose(t[:, 0, 1], t[:, 1, 0], atol=1e-12)
    # a compliant body: the diagonal responses to their own tractions are positive
    assert np.all(t[:, 0, 0] > 0) and np.all(t[:, 1, 1] > 0)


def test_half_plane_limit_of_high_orders():
    """For n >> 1 the bore is invisible: 2 mu u_r / R -> (kappa + 1) / (2 n) under sigma_rr = cos n theta."""
    kappa = kolosov_constant(0.3, "strain")
    n = np.array([400, 800])
    t = ring_transfer(n, kappa, 3.0)
    assert np.allclose(t[:, 0, 0] * n, (kappa + 1) / 2, rtol=0.01)


def test_thick_ring_radial_pressure_matches_lame():
    """n = 0: uniform pressure on a ring fixed at the bore, against Lame's closed form in plane strain."""
    nu, h = 0.3, 3.0
    kappa = kolosov_constant(nu, "strain")
    radial = ring_transfer(np.array([0]), kappa, h)[0, 0, 0]
    # Lame: u = A r + B / r, sigma_rr = 2 (lambda + mu) A - 2 mu B / r^2, u(a) = 0, sigma_rr(b) = 1
    mu = 1.0
    lam = 2 * mu * nu / (1 - 2 * nu)
    a, b = 1.0 / h, 1.0
    m = np.array([[a, 1 / a], [2 * (lam + mu), -2 * mu / b**2]])
    A, B = np.linalg.solve(m, [0.0, 1.0])
    assert radial == pytest.approx(2 * mu * (A * b + B / b), rel=1e-12)


@pytest.fixture(scope="module")
def pair_b():
    pair = load_pair("B-1.75")
    return pair, mesh_geometry(pair)


def _path(g, count=7):
    lo, hi = g.pinion_tooth_range
    a = np.linspace(lo, hi, count)
    return a, moment_arm(g.pinion, a)


@pytest.mark.parametrize("name, bore", [("A", 0.004), ("A", 0.008), ("B-1.75", 0.011), ("B-1.75", 0.030)])
def test_ring_series_reproduces_sainsot_in_plane_strain(name, bore):
    """k = 0, plane strain, inside Sainsot's bounds (h in [2, 7]): within 10 % along the whole path."""
    pair = load_pair(name, {"bore_radius": bore})
    g = mesh_geometry(pair)
    ring = ring_compliance(g.pinion, pair.youngs_modulus, pair.poisson_ratio, pair.face_width, "strain")
    a, u = _path(g)
    ratio = ring.compliance(a, u, a, u, 0) / sainsot_compliance(g.pinion, a, u, pair.youngs_modulus, pair.face_width)
    assert np.all(np.abs(ratio - 1) < 0.10), ratio
    assert abs(ratio.mean() - 1) < 0.05


def test_sainsot_warns_outside_its_bounds():
    pair = load_pair("B-1.75", {"bore_radius": 0.06})  # h = 1.19 < 1.4
    g = mesh_geometry(pair)
    a, u = _path(g, 3)
    with pytest.warns(SainsotRangeWarning, match="h in"):
        sainsot_compliance(g.pinion, a, u, pair.youngs_modulus, pair.face_width)


def test_adjacent_tooth_terms_are_reciprocal(pair_b):
    """Maxwell-Betti: G(-pitch) = G(+pitch)^T; the series are summed independently for the two shifts."""
    pair, g = pair_b
    ring = ring_compliance(g.pinion, pair.youngs_modulus, pair.poisson_ratio, pair.face_width, "stress")
    assert np.allclose(ring.behind, ring.ahead.T, rtol=1e-10, atol=1e-12 * np.abs(ring.local).max())
    a, u = _path(g)
    a2, u2 = a[::-1], u[::-1]
    c12 = ring.compliance(a, u, a2, u2, +1)
    c21 = ring.compliance(a2, u2, a, u, -1)
    assert np.allclose(c12, c21, rtol=1e-10)


def test_compliances_positive_and_coupling_smaller(pair_b):
    pair, g = pair_b
    ring = ring_compliance(g.pinion, pair.youngs_modulus, pair.poisson_ratio, pair.face_width, "stress")
    assert np.all(np.linalg.eigvalsh(ring.local) > 0)  # the local work matrix is an energy
    a, u = _path(g)
    local = ring.compliance(a, u, a, u, 0)
    coupling = ring.compliance(a, u, a, u, 1)
    assert np.all(local > 0)
    assert np.all(np.abs(coupling) < local)


def test_series_converges(pair_b):
    pair, g = pair_b
    args = (g.pinion, pair.youngs_modulus, pair.poisson_ratio, pair.face_width, "stress")
    coarse = ring_compliance(*args, tolerance=1e-4)
    fine = ring_compliance(*args, tolerance=1e-6)
    reference = ring_compliance(*args, tolerance=1e-8, max_terms=1 << 19)
    assert fine.change < 1e-6 and fine.terms > coarse.terms
    err_coarse = np.abs(coarse.local - reference.local).max()
    err_fine = np.abs(fine.local - reference.local).max()
    assert err_fine < err_coarse
    assert err_fine / np.abs(reference.local).max() < 2e-6


def test_plane_stress_more_compliant_than_plane_strain(pair_b):
    pair, g = pair_b
    a, u = _path(g)
    c = {
        plane: ring_compliance(g.pinion, pair.youngs_modulus, pair.poisson_ratio, pair.face_width, plane).compliance(a, u, a, u, 0)
        for plane in ("strain", "stress")
    }
    assert np.all(c["stress"] > c["strain"])


def test_theta_f_sensitivity_is_moderate():
    """The fillet definition is a parameter; -10 % and +3 % (the root land is nearly closed) on theta_f move the local compliance by less than 25 %."""
    pair = load_pair("B-1.75")
    g = mesh_geometry(pair)
    base = g.pinion.fillet_half_angle
    a, u = _path(g, 5)
    values = []
    for factor in (0.9, 1.0, 1.03):
        p = load_pair("B-1.75", {"fillet_half_angle": base * factor})
        gg = mesh_geometry(p)
        ring = ring_compliance(gg.pinion, p.youngs_modulus, p.poisson_ratio, p.face_width, "stress")
        values.append(ring.compliance(a, u, a, u, 0))
    lo, mid, hi = values
    assert np.all(lo > mid) and np.all(mid > hi)  # a wider root is stiffer
    assert np.all(np.abs(lo / mid - 1) < 0.25) and np.all(np.abs(hi / mid - 1) < 0.25)
