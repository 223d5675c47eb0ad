"""The elastic ring's boundary response per Fourier order: the Michell solution of a ring fixed at its
bore and loaded on its outer boundary (Barber, *Elasticity*, Table 9.1), step 3 of the derivation in
:mod:`model.foundation`.

For each order n the traction pair (sigma_rr = P cos n theta, sigma_rtheta = Q sin n theta) at r = R_f
gives the boundary displacement 2 mu u_r / R = (T11 P + T12 Q) cos n theta, 2 mu u_theta / R =
(T21 P + T22 Q) sin n theta; ``ring_transfer`` returns T for many orders at once, with the powers
scaled so that large n and large h = R_f / R_int stay finite.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["ring_transfer"]


def _hooke_tractions(n, q, c, d, kappa):
    """Boundary tractions (sigma_rr, sigma_rtheta) of the displacement 2 mu (u_r, u_theta) = (c, d) r^q.

    Hooke's law in terms of kappa: sigma = mu [(3 - kappa)/(kappa - 1) tr(eps) I + 2 eps], the same
    expression in plane strain and plane stress. Returned per unit r^(q - 1).
    """
    lam = (3.0 - kappa) / (kappa - 1.0)
    srr = 0.5 * (lam * (q * c + c + n * d) + 2 * q * c)
    srt = 0.5 * (q * d - d - n * c)
    return srr, srt


def _transfer_coupled(n: np.ndarray, kappa: float, h: float):
    """2 x 2 ring transfer for orders n >= 2 by the full 4 x 4 solve (arrays of shape (len(n), 2, 2))."""
    n = n.astype(float)[:, None]
    rho = 1.0 / h
    # Michell terms r^n, r^(n+2), r^-n, r^(-n+2) (times cos n theta) of the stress function; their
    # displacements are 2 mu (u_r, u_theta) = (c, d) r^q (cos, sin)(n theta) with q = p - 1.
    q = np.concatenate([n - 1, n + 1, -n - 1, -n + 1], axis=-1)
    nn = np.broadcast_to(n, q.shape)
    c = np.concatenate([-n, kappa - n - 1, n, kappa + n - 1], axis=-1)
    d = np.concatenate([n, kappa + n + 1, n, -(kappa - n + 1)], axis=-1)
    # The decaying terms are scaled to 1 at the bore, the growing ones to 1 at R_f, so that no
    # power of h overflows (values at the other boundary underflow harmlessly to 0).
    val_in = np.where(q < 0, 1.0, rho ** np.abs(q))
    val_out = np.where(q < 0, rho ** np.abs(q), 1.0)
    srr, srt = _hooke_tractions(nn, q, c, d, kappa)
    m = np.stack([c * val_in, d * val_in, srr * val_out, srt * val_out], axis=1)
    rhs = np.zeros((len(n), 4, 2))
    rhs[:, 2, 0] = 1.0
    rhs[:, 3, 1] = 1.0
    coef = np.linalg.solve(m, rhs)
    ur = np.einsum("ni,nij->nj", c * val_out, coef)
    ut = np.einsum("ni,nij->nj", d * val_out, coef)
    return np.stack([ur, ut], axis=1)


def _transfer_outer(n: np.ndarray, kappa: float):
    """2 x 2 transfer when the bore is invisible (h^(-2n) below round-off): growing terms only.

    Closed-form solution of the 2 x 2 traction system of the terms r^n and r^(n+2) at r = R_f.
    """
    n = n.astype(float)
    q1, c1, d1 = n - 1, -n, n
    q2, c2, d2 = n + 1, kappa - n - 1, kappa + n + 1
    s11, s21 = _hooke_tractions(n, q1, c1, d1, kappa)
    s12, s22 = _hooke_tractions(n, q2, c2, d2, kappa)
    det = s11 * s22 - s12 * s21
    # coefficients for unit P: ( s22, -s21) / det; for unit Q: (-s12, s11) / det
    out = np.empty((len(n), 2, 2))
    out[:, 0, 0] = (c1 * s22 - c2 * s21) / det
    out[:, 0, 1] = (-c1 * s12 + c2 * s11) / det
    out[:, 1, 0] = (d1 * s22 - d2 * s21) / det
    out[:, 1, 1] = (-d1 * s12 + d2 * s11) / det
    return out


def _transfer_high(n: np.ndarray, kappa: float, h: float):
    """2 x 2 ring transfer for orders n >= 2 (arrays of shape (len(n), 2, 2))."""
    # Past this order h^(-2n) < 1e-18: the bore no longer changes the boundary response.
    decoupled = n.astype(float) * 2.0 * math.log(h) > 18.0 * math.log(10.0)
    out = np.empty((len(n), 2, 2))
    if (~decoupled).any():
        out[~decoupled] = _transfer_coupled(n[~decoupled], kappa, h)
    if decoupled.any():
        out[decoupled] = _transfer_outer(n[decoupled], kappa)
    return out


def _transfer_one(kappa: float, h: float) -> np.ndarray:
    """2 x 2 ring transfer for n = 1, the order that carries the net force.

    Terms (Barber, Table 9.1): r^3 cos, r^-1 cos (scaled by rho^2), the single-valued pair
    (kappa + 1) r theta sin(theta) - (kappa - 1) r ln(r) cos(theta), whose displacement is
    2 mu (u_r, u_theta) = (2 kappa ln r - 1, -1 - 2 kappa ln r)(cos, sin), and a rigid translation.
    """
    rho = 1.0 / h

    def disp(r):
        ln = math.log(r)
        return (
            np.array([(kappa - 2) * r**2, (rho / r) ** 2, 2 * kappa * ln - 1.0, 1.0]),
            np.array([(kappa + 2) * r**2, (rho / r) ** 2, -1.0 - 2 * kappa * ln, -1.0]),
        )

    # Tractions at r = 1 from Hooke's law (see _hooke_tractions), term by term.
    srr = np.array([2.0, -2.0 * rho**2, kappa + 3.0, 0.0])
    srt = np.array([2.0, -2.0 * rho**2, -(kappa - 1.0), 0.0])
    u_in, v_in = disp(rho)
    m = np.array([u_in, v_in, srr, srt])
    coef = np.linalg.solve(m, np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]))
    u_out, v_out = disp(1.0)
    return np.array([u_out @ coef, v_out @ coef])


def _transfer_zero(kappa: float, h: float) -> tuple[float, float]:
    """Axisymmetric response: uniform pressure -> 2 mu u_r / R, uniform shear -> 2 mu u_theta / R."""
    rho = 1.0 / h
    # 2 mu u_r = a r + b / r, sigma_rr = 2 a / (kappa - 1) - b / r^2; u_r(rho) = 0, sigma_rr(1) = 1.
    a, b = np.linalg.solve(np.array([[rho, 1.0 / rho], [2.0 / (kappa - 1.0), -1.0]]), [0.0, 1.0])
    # 2 mu u_theta = c r + d / r, sigma_rtheta = -d / r^2; u_theta(rho) = 0, sigma_rtheta(1) = 1.
    torsion = h**2 - 1.0
    return float(a + b), torsion


def ring_transfer(orders, kappa: float, h: float) -> np.ndarray:
    """Dimensionless boundary response of the ring fixed at the bore, per Fourier order.

    Parameters
    ----------
    orders : array_like of int
        Fourier orders n >= 0.
    kappa : float
        Kolosov's constant.
    h : float
        R_f / R_int > 1.

    Returns
    -------
    ndarray, shape (len(orders), 2, 2)
        T such that (2 mu u_r / R_f, 2 mu u_theta / R_f) = T @ (P, Q) for boundary tractions
        sigma_rr = P cos(n theta), sigma_rtheta = Q sin(n theta). For n = 0 the entries are the
        uniform-pressure and uniform-shear responses on the diagonal.
    """
    orders = np.asarray(orders, dtype=int)
    out = np.zeros((len(orders), 2, 2))
    high = orders >= 2
    if high.any():
        out[high] = _transfer_high(orders[high], kappa, h)
    if (orders == 1).any():
        out[orders == 1] = _transfer_one(kappa, h)
    if (orders == 0).any():
        radial, torsion = _transfer_zero(kappa, h)
        out[orders == 0] = np.array([[radial, 0.0], [0.0, torsion]])
    return out
