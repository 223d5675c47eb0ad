"""Sainsot's polynomial fillet-foundation compliance (Sainsot, Velex and Duverger, J. Mech. Des. 126
(2004) 748-752), the paper's alternative to the elastic ring, with the range it was fitted on.

1/K_f = cos^2(alpha_F) / (E L) [L* (u_F / S_f)^2 + M* (u_F / S_f) + P* (1 + Q* tan^2 alpha_F)], the
coefficients L*, M*, P*, Q* functions of h = R_f / R_int and theta_f fitted in plane strain for
1.4 <= h <= 7 and 0.01 <= theta_f <= 0.12 rad; outside that the model warns (``SainsotRangeWarning``).
"""

from __future__ import annotations

import warnings

import numpy as np

from .geometry import BodyGeometry, MeshGeometry

__all__ = [
    "sainsot_compliance",
    "SAINSOT_BOUNDS",
    "sainsot_range_problem",
    "check_sainsot_range",
    "SainsotRangeWarning",
]

SAINSOT_BOUNDS = {"h": (1.4, 7.0), "theta_f": (0.01, 0.12)}


class SainsotRangeWarning(UserWarning):
    """Sainsot's polynomial is used outside the range it was fitted on."""


_SAINSOT = {
    "L": (-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045),
    "M": (60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086),
    "P": (-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236),
    "Q": (-6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904),
}


def sainsot_range_problem(body: BodyGeometry, label: str = "body") -> str | None:
    """Why Sainsot's polynomial is outside its fitted range for this body, or None if it is inside."""
    h, tf = body.root_to_bore_ratio, body.fillet_half_angle
    (h_lo, h_hi), (t_lo, t_hi) = SAINSOT_BOUNDS["h"], SAINSOT_BOUNDS["theta_f"]
    if h_lo <= h <= h_hi and t_lo <= tf <= t_hi:
        return None
    return (
        f"Sainsot's polynomial is fitted for h in [{h_lo}, {h_hi}] and theta_f in [{t_lo}, {t_hi}] rad; "
        f"the {label} has h = {h:.3f}, theta_f = {tf:.4f}"
    )


def sainsot_compliance(body: BodyGeometry, alpha_f, arm, youngs_modulus: float, face_width: float, warn: bool = True):
    """Local fillet-foundation compliance delta_f / F [m/N] of Sainsot, Velex and Duverger (2004).

    delta_f = F cos^2(a_F) / (E L) [L* (u_F/S_f)^2 + M* (u_F/S_f) + P* (1 + Q* tan^2 a_F)], with
    X* = A/theta_f^2 + B h^2 + C h/theta_f + D/theta_f + E h + F (coefficients in MODEL.md
    section 3). Fitted in plane strain for h in [1.4, 7] and theta_f in [0.01, 0.12]; outside
    those bounds a :class:`SainsotRangeWarning` is issued.
    """
    h, tf = body.root_to_bore_ratio, body.fillet_half_angle
    problem = sainsot_range_problem(body)
    if warn and problem:
        warnings.warn(problem, SainsotRangeWarning, stacklevel=2)
    coef = {k: a / tf**2 + b * h**2 + c * h / tf + d / tf + e * h + f for k, (a, b, c, d, e, f) in _SAINSOT.items()}
    alpha_f = np.asarray(alpha_f, dtype=float)
    ratio = np.asarray(arm, dtype=float) / body.junction_arc
    bracket = coef["L"] * ratio**2 + coef["M"] * ratio + coef["P"] * (1.0 + coef["Q"] * np.tan(alpha_f) ** 2)
    return np.cos(alpha_f) ** 2 / (youngs_modulus * face_width) * bracket


def check_sainsot_range(mesh: MeshGeometry, plane: str) -> None:
    """Warn (SainsotRangeWarning) when Sainsot's polynomial is used outside what it was fitted for."""
    if plane != "strain":
        warnings.warn(
            "Sainsot's polynomial was fitted in plane strain; this pair is evaluated in plane stress",
            SainsotRangeWarning,
            stacklevel=3,
        )
    for label, body in (("pinion", mesh.pinion), ("gear", mesh.gear)):
        problem = sainsot_range_problem(body, label)
        if problem:
            warnings.warn(problem, SainsotRangeWarning, stacklevel=3)
