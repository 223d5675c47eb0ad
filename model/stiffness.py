"""Tooth beam and Hertzian contact compliance (Zheng et al. 2022, Eqs. 2.1-2.5).

All compliances are in m/N along the line of action, all forces in N.
"""

from __future__ import annotations

import math

import numpy as np

from .geometry import BodyGeometry

__all__ = [
    "tooth_compliance",
    "cracked_tooth_compliance",
    "crack_root_half_thickness",
    "crack_tip_half_thickness",
    "hertz_deflection",
    "constant_hertz_stiffness",
]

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
    tau_end = _beam_root_angle(body)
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


def _beam_root_angle(body: BodyGeometry) -> float:
    """tau at the clamped end of the beam [rad]: the base circle, or the root circle above it."""
    theta_b = body.base_half_angle
    if body.root_radius > body.base_radius:
        return theta_b - math.sqrt((body.root_radius / body.base_radius) ** 2 - 1.0)
    return theta_b


def _section_half_thickness(theta_b: float, tau):
    """h_x / R_b of the involute tooth at tau: sin tau + (theta_b - tau) cos tau (Eqs. 2.2-2.4)."""
    return np.sin(tau) + (theta_b - tau) * np.cos(tau)


def crack_root_half_thickness(body: BodyGeometry) -> float:
    """h_c [m]: the tooth's half thickness where a root crack starts, at the clamped end of the beam
    (the base circle, or the root circle where it lies above; Wu, Zuo and Parey 2008)."""
    return body.base_radius * float(_section_half_thickness(body.base_half_angle, _beam_root_angle(body)))


def crack_tip_half_thickness(body: BodyGeometry, depth: float, angle: float) -> float:
    """h_q = h_c - q sin(nu) [m]: the crack tip's distance from the tooth's centre line, for a
    straight crack of depth q [m] at the angle nu [rad] to the centre line (Chen and Shao 2011)."""
    return crack_root_half_thickness(body) - depth * math.sin(angle)


def _crack_limit_angle(theta_b: float, tau_end: float, eta: float) -> float:
    """tau* [rad] where the section's half thickness falls to h_q = eta R_b, towards the tip.

    h_x / R_b rises from tau = -pi/2 (where it is -1) to tau = 0 (d/dtau = -(theta_b - tau) sin tau)
    and falls slightly from there to the base (tau = theta_b); it exceeds eta at the root end, so the
    cracked sections are one interval [tau*, tau_end] with tau* on the rising branch.
    """
    hi = min(0.0, tau_end)
    lo = -0.5 * math.pi
    for _ in range(200):  # bisection to the last bit: deterministic and cheap (once per call)
        mid = 0.5 * (lo + hi)
        if mid == lo or mid == hi:
            break
        if _section_half_thickness(theta_b, mid) > eta:
            hi = mid
        else:
            lo = mid
    return hi


def _beam_quadrature(
    lower, upper, a, theta_b: float, youngs_modulus: float, poisson_ratio: float, face_width: float, eta: float | None
):
    """Energy integrals of Eqs. 2.2-2.4 over tau in [lower, upper] (24-point Gauss), for sections of
    width 2 h_x (``eta`` None) or, cracked, h_x + h_q with h_q = eta R_b (see cracked_tooth_compliance)."""
    span = np.maximum(upper - lower, 0.0)
    tau = lower[..., None] + 0.5 * span[..., None] * (_GAUSS_NODES + 1.0)
    weight = 0.5 * span[..., None] * _GAUSS_WEIGHTS
    a = a[..., None]
    lever = theta_b - tau
    cos_t, sin_t = np.cos(tau), np.sin(tau)
    half = sin_t + lever * cos_t
    thickness = 2.0 * half if eta is None else half + eta  # section thickness / R_b
    common = lever * cos_t / (youngs_modulus * face_width * thickness)
    axial = common * np.sin(a) ** 2
    bending = 12.0 * (1.0 + np.cos(a) * (lever * sin_t - cos_t)) ** 2 * common / thickness**2
    shear = 2.4 * (1.0 + poisson_ratio) * common * np.cos(a) ** 2
    return np.sum((axial + bending + shear) * weight, axis=-1)


def cracked_tooth_compliance(
    body: BodyGeometry,
    alpha_f,
    youngs_modulus: float,
    poisson_ratio: float,
    face_width: float,
    depth: float,
    angle: float,
):
    r"""Beam compliance of a tooth with a root crack [m/N]: Eqs. 2.2-2.4 with the cracked sections of
    Tian (2004), Wu, Zuo and Parey (2008) and Chen and Shao (2011).

    The crack is straight, of depth q [m], and starts at the clamped end of the beam on the loaded
    (tensile) side, at the angle nu [rad] to the tooth's centre line, so its tip lies
    h_q = h_c - q sin(nu) from the centre line (:func:`crack_tip_half_thickness`; the crack tip stays
    on its side of the centre line, h_q > 0, the first case of those papers). The material beyond the
    crack tip's line parallel to the centre line no longer carries stress: a section whose half
    thickness h_x exceeds h_q keeps h_x on the uncracked side and h_q on the cracked side,

        A_x = (h_x + h_q) L,    I_x = (h_x + h_q)^3 L / 12    (h_x > h_q),

    and the sections nearer the tip (h_x <= h_q) are whole, A_x = 2 h_x L, I_x = (2 h_x)^3 L / 12. In
    the variables of :func:`tooth_compliance` (h_x = R_b [sin tau + (theta_b - tau) cos tau],
    dx = R_b (theta_b - tau) cos tau dtau) the energy integrals U = int M^2 / (2 E I_x) dx +
    int 1.2 F_b^2 / (2 G A_x) dx + int F_a^2 / (2 E A_x) dx become those of Eqs. 2.2-2.4 with the
    section thickness 2 h_x / R_b replaced by t = (h_x + h_q) / R_b:

        1/K_a = int (theta_b - tau) cos tau sin^2 a / (E L t) dtau,
        1/K_b = int 12 [1 + cos a ((theta_b - tau) sin tau - cos tau)]^2 (theta_b - tau) cos tau / (E L t^3) dtau,
        1/K_s = int 2.4 (1 + nu) (theta_b - tau) cos tau cos^2 a / (E L t) dtau.

    As in those papers the moments stay about the centre line (the cracked section's centroid shifts
    by (h_x - h_q) / 2; the shift is neglected) and the fillet foundation is that of the whole tooth.
    The integrals are split where h_x = h_q, so each Gauss rule sees a smooth integrand.

    Parameters as :func:`tooth_compliance`, plus ``depth`` q [m] and ``angle`` nu [rad].
    """
    alpha_f = np.asarray(alpha_f, dtype=float)
    theta_b = body.base_half_angle
    tau_end = _beam_root_angle(body)
    eta = crack_tip_half_thickness(body, depth, angle) / body.base_radius
    if not eta > 0.0:
        raise ValueError(
            f"the crack tip must stay short of the tooth's centre line: q sin(nu) < h_c = "
            f"{crack_root_half_thickness(body):.6g} m (got q = {depth}, nu = {angle})"
        )
    lower = -alpha_f
    upper = np.full_like(lower, tau_end)
    split = np.clip(_crack_limit_angle(theta_b, tau_end, eta), lower, upper)
    args = (alpha_f, theta_b, youngs_modulus, poisson_ratio, face_width)
    return _beam_quadrature(lower, split, *args, None) + _beam_quadrature(split, upper, *args, eta)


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
