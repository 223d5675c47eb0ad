"""Tooth beam and Hertzian contact compliance (Zheng et al. 2022, Eqs. 2.1-2.5).

All compliances are in m/N along the line of action, all forces in N.
"""

from __future__ import annotations

import math

import numpy as np

from .geometry import BodyGeometry

__all__ = ["tooth_compliance", "hertz_deflection", "constant_hertz_stiffness"]

_GAUSS_NODES, _GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(24)


def tooth_compliance(body: BodyGeometry, alpha_f, youngs_modulus: float, poisson_ratio: float, face_width: float):
    """Beam compliance 1/K_t = 1/K_a + 1/K_b + 1/K_s of one tooth [m/N] (Eqs. 2.1-2.4).

    The tooth is a non-uniform cantilever (potential-energy method of Yang and Sun, with Tian's shear
    term). The integration variable tau runs from the load point (tau = -alpha_F) towards the
    base circle (tau = theta_b); the profile radius at tau is R_b sqrt(1 + (theta_b - tau)^2).

    When the root circle lies above the base circle (R_f > R_b, e.g. z = 50 of pair B) the integral
    stops at the root circle, tau_f = theta_b - sqrt((R_f/R_b)^2 - 1): below it is the fillet
    foundation, not tooth. When the root lies below the base circle the short radial stretch between
    them is ignored, as in the paper (for pair A it is 0.04 mm of a 2.25 mm tooth).

    A fixed 24-point Gauss-Legendre rule is used, vectorised over all load points.

    Shear term: the paper's Eq. 2.4 as printed divides by 2 E L. The potential energy it stands for,
    U_s = int 1.2 F_b^2 / (2 G A_x) dx with G = E / (2 (1 + nu)), A_x = 2 h_x L,
    h_x = R_b [sin tau + (theta_b - tau) cos tau] and dx = R_b (theta_b - tau) cos tau d tau, gives
    1/K_s = int 1.2 (1 + nu) (theta_b - tau) cos tau cos^2 a_F / (E L [sin tau + (theta_b - tau) cos tau]) d tau,
    i.e. E L, as in Tian (2004) and Wu, Zuo and Parey (2008). The bending and axial terms of
    Eqs. 2.2-2.3 agree with the same energy integrals; ``tests/test_tooth.py`` checks all three
    against a direct Cartesian integration of the involute beam.

    Parameters
    ----------
    body : BodyGeometry
    alpha_f : array_like
        Action angles of the load [rad].
    youngs_modulus : float
        E [Pa].
    poisson_ratio : float
        nu [-] (shear term only).
    face_width : float
        L [m].

    Returns
    -------
    ndarray
        Compliance [m/N], same shape as ``alpha_f``.
    """
    alpha_f = np.asarray(alpha_f, dtype=float)
    theta_b = body.base_half_angle
    if body.root_radius > body.base_radius:
        tau_end = theta_b - math.sqrt((body.root_radius / body.base_radius) ** 2 - 1.0)
    else:
        tau_end = theta_b
    lower = -alpha_f[..., None]
    span = np.maximum(tau_end - lower, 0.0)  # a load point below the root circle has no beam
    tau = lower + 0.5 * span * (_GAUSS_NODES + 1.0)
    weight = 0.5 * span * _GAUSS_WEIGHTS
    a = alpha_f[..., None]
    lever = theta_b - tau
    cos_t, sin_t = np.cos(tau), np.sin(tau)
    base = sin_t + lever * cos_t
    common = lever * cos_t / (2.0 * youngs_modulus * face_width)
    axial = common * np.sin(a) ** 2 / base
    bending = 3.0 * (1.0 + np.cos(a) * (lever * sin_t - cos_t)) ** 2 * common / base**3
    # Shear: E L in the denominator, not the 2 E L printed in Eq. 2.4 (see the docstring).
    shear = 2.4 * (1.0 + poisson_ratio) * common * np.cos(a) ** 2 / base
    return np.sum((axial + bending + shear) * weight, axis=-1)


def _hertz_scale(youngs_modulus: float, face_width: float) -> float:
    return 1.275 / (youngs_modulus**0.9 * face_width**0.8)


def hertz_deflection(force, youngs_modulus: float, face_width: float):
    """Contact approach of one tooth pair, delta_h = F / K_h [m] (Eq. 2.5).

    K_h = E^0.9 L^0.8 F^0.1 / 1.275 (SI units) is the load-dependent stiffness of the pair; in
    Eq. 2.15 it appears as 1/(2 K_h) on each body, so the pair sees 1/K_h. Written as a deflection,
    delta_h = 1.275 F^0.9 / (E^0.9 L^0.8), it stays finite (zero) at F = 0, where K_h itself tends
    to zero.
    """
    force = np.maximum(np.asarray(force, dtype=float), 0.0)
    return _hertz_scale(youngs_modulus, face_width) * force**0.9


def constant_hertz_stiffness(youngs_modulus: float, poisson_ratio: float, face_width: float) -> float:
    """Load-independent contact stiffness K_h = pi E L / (4 (1 - nu^2)) [N/m].

    The constant form quoted in Section 6.1 of the paper (after Chen); with it the load-sharing
    slope in double contact no longer changes with torque.
    """
    return math.pi * youngs_modulus * face_width / (4.0 * (1.0 - poisson_ratio**2))
