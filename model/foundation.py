r"""Fillet-foundation compliance: the elastic-ring series and Sainsot's polynomial.

Elastic-ring model (Zheng et al. 2022, Eqs. 2.6-2.14; Sainsot et al. 2004; Xie et al. 2018)
------------------------------------------------------------------------------------------
The gear body below the root circle is an elastic ring R_int <= r <= R_f, held fixed at the bore
(u = 0 at r = R_int) and loaded on its outer boundary by the tractions a tooth passes into it over
its root arc |theta - theta_c| <= theta_f. The paper's extracted text scrambles Eqs. 2.7-2.8, 2.14
and Appendices A-B, so the pieces are derived here from the mechanics they state:

1. *Tooth load.* A mesh force F on the line of action acts on the rigid tooth where the line crosses
   the centre line, u_F above the root circle. In the tooth frame (x radial outward along the
   centre line, y along +theta) its statically equivalent load at the junction centre J is
   q = F (-sin a_F, cos a_F, u_F cos a_F) = (F_x, F_y, M_J).
2. *Junction tractions* (cubic normal, parabolic shear, as the paper states):
   sigma_rr = eta_2 + eta_1 theta^3 and sigma_rtheta = tau_0 (1 - theta^2/theta_f^2), the shear
   vanishing at the free fillet ends. Equilibrium with q fixes the three coefficients:
   F_x = R L eta_2 2 sin(theta_f);  R F_y + M_J = R^2 L tau_0 (4 theta_f / 3);
   F_y = R L [eta_1 I_3 + tau_0 I_c], with I_3 = int theta^3 sin(theta), I_c = int (1 - theta^2/theta_f^2) cos(theta).
3. *Ring response per harmonic.* For each Fourier order n the traction pair
   (sigma_rr = P cos n theta, sigma_rtheta = Q sin n theta) is mapped to the boundary displacement
   2 mu u_r / R = (T11 P + T12 Q) cos n theta, 2 mu u_theta / R = (T21 P + T22 Q) sin n theta by the
   Michell solution of the ring (Barber, *Elasticity*, Table 9.1): four power (n >= 2) or power,
   logarithmic and rigid terms (n = 1), with u = 0 at r = R_int and the traction at r = R_f. The
   4 x 4 system is solved per harmonic; the powers are scaled to 1 at the boundary they grow
   towards, so large n and large h = R_f/R_int stay finite (the paper's "inf * 0 = nan" remark).
   The sine family is the same response rotated by pi/(2n). kappa = 3 - 4 nu (plane strain) or
   (3 - nu)/(1 + nu) (plane stress); 2 mu = E / (1 + nu), the paper's factor R_f (1 + nu)/E.
4. *Projection by virtual work.* The rigid-tooth motion (u_x, u_y, omega) conjugate to q is the
   work of the unit junction tractions on the boundary displacement. For tooth a loaded through
   tooth b, delta_a = q_a^T G(Delta_ab) q_b / F_a with
   G_ij(Delta) = int t_i(theta) . u[t_j centred at Delta](theta) R L d theta,
   summed over harmonics by Parseval. Delta = 0 gives the local compliance 1/K_f, Delta = +-2 pi/z
   the adjacent-tooth couplings 1/K_f12 and 1/K_f21 of Eq. 2.15, and Delta = +-4 pi/z the coupling
   of second neighbours, which three loaded pairs need.

The paper evaluates the displacement at the junction centre (Eq. 2.12) instead of averaging it
with the traction shape. The two agree for a rigid junction; the work form is chosen because
(a) it makes the adjacent-tooth terms exactly reciprocal (Maxwell-Betti: G(-Delta) = G(Delta)^T),
and (b) its terms decay like n^-3, while the centre-point slope d u_r / d theta converges only
conditionally (terms ~ cos(n theta_f) / n), which would need ~1e6 terms for a 1e-6 tolerance.

Series convergence follows Section 4: harmonics are added in doubling blocks until the largest
change of any dimensionless coefficient (G scaled by 2 mu L) is below ``tolerance`` (1e-6).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

from .geometry import BodyGeometry
from .ring_transfer import _transfer_outer, ring_transfer
from .sainsot import (
    SAINSOT_BOUNDS,
    SainsotRangeWarning,
    check_sainsot_range,
    sainsot_compliance,
    sainsot_range_problem,
)

__all__ = [
    "kolosov_constant",
    "cornell_plane",
    "ring_transfer",
    "RingCompliance",
    "ring_compliance",
    # Sainsot's polynomial, in model.sainsot
    "sainsot_compliance",
    "SAINSOT_BOUNDS",
    "sainsot_range_problem",
    "check_sainsot_range",
    "SainsotRangeWarning",
]


def kolosov_constant(poisson_ratio: float, plane: str) -> float:
    """Kolosov's constant kappa: 3 - 4 nu in plane strain, (3 - nu)/(1 + nu) in plane stress."""
    if plane == "strain":
        return 3.0 - 4.0 * poisson_ratio
    if plane == "stress":
        return (3.0 - poisson_ratio) / (1.0 + poisson_ratio)
    raise ValueError(f"plane must be 'strain' or 'stress' (got {plane!r})")


def cornell_plane(face_width: float, module: float) -> str:
    """Cornell's rule (1981): plane strain when 2 L / (pi m) > 5, plane stress otherwise."""
    return "strain" if 2.0 * face_width / (math.pi * module) > 5.0 else "stress"


def _traction_coefficients(a: float):
    """eta1, eta2, tau0 of the junction tractions (times R L) for the unit loads F_x, F_y, M_J/R.

    From the equilibrium of the module docstring (step 2) on the root arc |theta| <= a = theta_f.
    """
    i3 = 2 * (-(a**3) * math.cos(a) + 3 * a**2 * math.sin(a) + 6 * a * math.cos(a) - 6 * math.sin(a))
    ic = 2 * math.sin(a) - 2 * (a**2 * math.sin(a) + 2 * a * math.cos(a) - 2 * math.sin(a)) / a**2
    eta2 = np.array([1.0 / (2 * math.sin(a)), 0.0, 0.0])
    tau0 = np.array([0.0, 3.0 / (4 * a), 3.0 / (4 * a)])
    eta1 = (np.array([0.0, 1.0, 0.0]) - tau0 * ic) / i3
    return eta1, eta2, tau0


def _shape_coefficients(n: np.ndarray, theta_f: float):
    """Fourier coefficients of the junction tractions for the unit loads q = (F_x, F_y, M_J / R).

    Per unit R L (i.e. tractions times R L). Returns A, B, C (cos of sigma_rr, sin of sigma_rr, cos
    of sigma_rtheta), each of shape (len(n), 3); the sine of sigma_rtheta is zero for a centred tooth.
    Order 0 holds the mean values.
    """
    a = theta_f
    eta1, eta2, tau0 = _traction_coefficients(a)
    nf = n.astype(float)
    with np.errstate(divide="ignore", invalid="ignore"):
        s, co = np.sin(nf * a), np.cos(nf * a)
        int_cos = np.where(n > 0, 2 * s / nf, 2 * a)
        int_t2cos = np.where(n > 0, 2 * (a**2 * s / nf + 2 * a * co / nf**2 - 2 * s / nf**3), 2 * a**3 / 3)
        int_t3sin = np.where(
            n > 0, 2 * (-(a**3) * co / nf + 3 * a**2 * s / nf**2 + 6 * a * co / nf**3 - 6 * s / nf**4), 0.0
        )
    norm = np.where(n > 0, 1.0 / math.pi, 1.0 / (2 * math.pi))
    A = (norm * int_cos)[:, None] * eta2[None, :]
    B = (norm * int_t3sin)[:, None] * eta1[None, :]
    C = (norm * (int_cos - int_t2cos / a**2))[:, None] * tau0[None, :]
    return A, B, C


def _work_matrix(n: np.ndarray, transfer: np.ndarray, shapes, shift: float) -> np.ndarray:
    """Sum over the orders n of the work of shape i (at 0) on the field of shape j (at ``shift``)."""
    A, B, C = shapes
    cs, sn = np.cos(n * shift)[:, None], np.sin(n * shift)[:, None]
    # shifted load j: cos/sin coefficients of sigma_rr and sigma_rtheta
    Aj, Bj = A * cs - B * sn, A * sn + B * cs
    Cj, Dj = C * cs, C * sn
    t11, t12 = transfer[:, 0, 0, None], transfer[:, 0, 1, None]
    t21, t22 = transfer[:, 1, 0, None], transfer[:, 1, 1, None]
    ur_c = t11 * Aj + t12 * Dj
    # (the u_theta sine part, t21 Aj + t22 Dj, meets the measuring shape's zero sigma_rtheta sine part)
    ur_s = t11 * Bj - t12 * Cj
    ut_c = -(t21 * Bj - t22 * Cj)
    weight = np.where(n > 0, math.pi, 2 * math.pi)[:, None]
    # i indexes the measuring shape at 0 (its sigma_rtheta sine part is zero), j the shifted load.
    return (weight * A).T @ ur_c + (weight * B).T @ ur_s + (weight * C).T @ ut_c


@dataclass(frozen=True)
class RingCompliance:
    """Work matrices of one gear body's fillet foundation.

    ``shifted[s + coupling_range]`` is G(s 2 pi/z) for s = -coupling_range..coupling_range,
    dimensionless: the compliance of tooth a loaded through tooth b, s pitches away towards +theta,
    is qhat_a^T G(s) qhat_b / (2 mu L F_a F_b), with qhat = (F_x, F_y, M_J / R_f). ``local`` is
    G(0); ``ahead`` and ``behind`` are the adjacent-tooth G(+1) and G(-1); G(+-2) couples a tooth
    with its second neighbour (needed once three pairs share the load).
    """

    shifted: np.ndarray
    shear_modulus: float
    face_width: float
    root_radius: float
    kappa: float
    terms: int
    change: float

    @property
    def coupling_range(self) -> int:
        """Largest tooth distance (in pitches) whose coupling was summed."""
        return (len(self.shifted) - 1) // 2

    @property
    def local(self) -> np.ndarray:
        return self.shifted[self.coupling_range]

    @property
    def ahead(self) -> np.ndarray:
        return self.shifted[self.coupling_range + 1]

    @property
    def behind(self) -> np.ndarray:
        return self.shifted[self.coupling_range - 1]

    def matrix(self, shift_teeth: int) -> np.ndarray:
        """G for a load ``shift_teeth`` pitches away in the tooth frame; zero beyond the coupling range."""
        if abs(shift_teeth) > self.coupling_range:
            return np.zeros((3, 3))
        return self.shifted[shift_teeth + self.coupling_range]

    def compliance(self, alpha_a, arm_a, alpha_b, arm_b, shift_teeth: int):
        """Foundation compliance [m/N] of tooth a (load F_a) due to a unit load on tooth b.

        Parameters
        ----------
        alpha_a, arm_a : array_like
            Action angle [rad] and moment arm u_F [m] of the measured tooth.
        alpha_b, arm_b : array_like
            The same for the loaded tooth, ``shift_teeth`` pitches away in +theta.
        """
        qa = _unit_load(alpha_a, arm_a, self.root_radius)
        qb = _unit_load(alpha_b, arm_b, self.root_radius)
        g = self.matrix(shift_teeth)
        return np.einsum("...i,ij,...j->...", qa, g, qb) / (2.0 * self.shear_modulus * self.face_width)

    def compliance_matrix(self, alpha, arm, shifts) -> np.ndarray:
        """Foundation compliances [m/N] between every two of several teeth, all at once.

        Parameters
        ----------
        alpha, arm : array_like, shape (..., n)
            Action angle [rad] and moment arm [m] of n teeth.
        shifts : sequence of int, length n
            Position of each tooth in pitches towards +theta of this body's loaded-flank frame.

        Returns
        -------
        ndarray, shape (..., n, n)
            Entry [j, k]: deflection of tooth j per unit load on tooth k (zero beyond the coupling
            range); symmetric by Maxwell-Betti, since G(-s) = G(s)^T.
        """
        q = _unit_load(alpha, arm, self.root_radius)
        shifts = np.asarray(shifts, dtype=int)
        distance = shifts[None, :] - shifts[:, None]
        reach = self.coupling_range
        g = self.shifted[np.clip(distance, -reach, reach) + reach]
        g = np.where((np.abs(distance) <= reach)[:, :, None, None], g, 0.0)
        return np.einsum("...ji,jkil,...kl->...jk", q, g, q) / (2.0 * self.shear_modulus * self.face_width)


def _unit_load(alpha_f, arm, radius: float) -> np.ndarray:
    alpha_f = np.asarray(alpha_f, dtype=float)
    arm = np.asarray(arm, dtype=float)
    return np.stack([-np.sin(alpha_f), np.cos(alpha_f), arm * np.cos(alpha_f) / radius], axis=-1)


def _shape_parts(n: np.ndarray, theta_f: float):
    """The junction-traction coefficients of :func:`_shape_coefficients` split as X = c_X cos(n a) + s_X sin(n a).

    For orders n > 0 (real n allowed: every part is a polynomial in 1/n), a = theta_f. Returns
    (c_A, s_A, c_B, s_B, c_C, s_C), each of shape (len(n), 3) over the unit loads:
    A = (2/pi) sin(n a)/n eta2; B = (2/pi) (-a^3 c/n + 3 a^2 s/n^2 + 6 a c/n^3 - 6 s/n^4) eta1;
    C = (1/pi) (-4 c/(a n^2) + 4 s/(a^2 n^3)) tau0 (the integrals of ``_shape_coefficients`` with
    s = sin(n a), c = cos(n a)).
    """
    a = theta_f
    eta1, eta2, tau0 = _traction_coefficients(a)
    nf = np.asarray(n, dtype=float)[:, None]
    zero = np.zeros((len(nf), 3))
    s_a = 2.0 / (math.pi * nf) * eta2
    c_b = 2.0 / math.pi * (-(a**3) / nf + 6 * a / nf**3) * eta1
    s_b = 2.0 / math.pi * (3 * a**2 / nf**2 - 6 / nf**4) * eta1
    c_c = -4.0 / (math.pi * a * nf**2) * tau0
    s_c = 4.0 / (math.pi * a**2 * nf**3) * tau0
    return zero, s_a, c_b, s_b, c_c, s_c


def _term_products(n: np.ndarray, kappa: float, theta_f: float):
    """Shift-independent parts of the work-matrix term of order n with the bore invisible (``_transfer_outer``).

    The term of ``_work_matrix`` at order n for a load ``shift`` away is S K + N L with
    S = cos(n shift), N = sin(n shift), K = pi [t11 (A A + B B) - t12 B C - t21 C B + t22 C C] and
    L = pi [t11 (B A - A B) + t12 A C - t21 C A] (products X Y of the measuring shape i and the
    load shape j, outer over the loads). Each product of X = c_X cos + s_X sin and Y is
    (c c + s s)/2 + (c c - s s)/2 cos(2 n a) + (c s + s c)/2 sin(2 n a), a = theta_f.

    Returns K and L, each of shape (3, len(n), 3, 3): the constant, cos(2 n a) and sin(2 n a)
    parts, all rational in n.
    """
    c_a, s_a, c_b, s_b, c_c, s_c = _shape_parts(n, theta_f)
    t = _transfer_outer(np.asarray(n, dtype=float), kappa)
    t11, t12, t21, t22 = (t[:, i, j, None, None] for i, j in ((0, 0), (0, 1), (1, 0), (1, 1)))
    parts = {"A": (c_a, s_a), "B": (c_b, s_b), "C": (c_c, s_c)}

    def product(x, y):
        (cx, sx), (cy, sy) = parts[x], parts[y]
        cc = cx[:, :, None] * cy[:, None, :]
        ss = sx[:, :, None] * sy[:, None, :]
        cs = cx[:, :, None] * sy[:, None, :] + sx[:, :, None] * cy[:, None, :]
        return np.stack([0.5 * (cc + ss), 0.5 * (cc - ss), 0.5 * cs])

    k = math.pi * (
        t11 * (product("A", "A") + product("B", "B"))
        - t12 * product("B", "C")
        - t21 * product("C", "B")
        + t22 * product("C", "C")
    )
    l = math.pi * (t11 * (product("B", "A") - product("A", "B")) + t12 * product("A", "C") - t21 * product("C", "A"))
    return k, l


def _frequency_parts(products, theta_f: float, shift: float):
    """The term S K + N L of :func:`_term_products` as a sum of sinusoids in n.

    With the products of S, N and cos(2 n a), sin(2 n a) written as sums, the term is
    sum_w [P_w cos(n w) + Q_w sin(n w)] over w = shift, shift + 2 a and shift - 2 a:
    P = K0, (Kc - Ls)/2, (Kc + Ls)/2 and Q = L0, (Ks + Lc)/2, (Lc - Ks)/2.

    Returns [(w, P, Q)] for the three frequencies.
    """
    (k0, kc, ks), (l0, lc, ls) = products
    two_a = 2.0 * theta_f
    return [
        (shift, k0, l0),
        (shift + two_a, 0.5 * (kc - ls), 0.5 * (ks + lc)),
        (shift - two_a, 0.5 * (kc + ls), 0.5 * (lc - ks)),
    ]


def _wrapped(w: float) -> float:
    """|w| reduced to [0, pi]: the distance of w from the nearest multiple of 2 pi."""
    return abs(math.remainder(w, 2.0 * math.pi))


_TAIL_DIFFERENCES = 10  # most terms of the summation by parts
_GAUSS_U, _GAUSS_W = np.polynomial.legendre.leggauss(24)


def _series_tail(start: int, kappa: float, theta_f: float, shifts):
    """sum_{n >= start} of the work-matrix terms in closed form, per shift (shape (len(shifts), 3, 3)),
    and the size of the last correction taken.

    Valid when the bore is invisible from ``start`` on (``_transfer_outer``). Per frequency w of
    :func:`_frequency_parts`, with G(n) = P(n) - i Q(n) and z = exp(i w):

    * w != 0: summation by parts, sum_{n >= N} G(n) z^n = z^N / (1 - z) sum_j (z / (1 - z))^j
      Delta^j G(N), with the forward differences Delta^j G(N) of the rational G. Delta^j G falls
      like n^-(3+j), so the j-th term shrinks like ((3 + j) / (2 N sin(w/2)))^j; terms are added
      until they stop shrinking (the sum is asymptotic).
    * w = 0 (the local term's non-oscillating part): Euler-Maclaurin about the midpoints,
      sum_{n >= N} f(n) = int_{N - 1/2}^inf f(x) dx - f'(N - 1/2) / 24 + O(f'''(N)), the
      integral by Gauss-Legendre in u = (N - 1/2) / x, on which its integrand is rational and
      smooth.
    """
    n = np.arange(start, start + _TAIL_DIFFERENCES + 1, dtype=float)
    at_n = _term_products(n, kappa, theta_f)
    m = start - 0.5
    u = 0.5 * (_GAUSS_U + 1.0)
    at_gauss = at_ends = None
    out = np.zeros((len(shifts), 3, 3))
    last = 0.0
    for i, shift in enumerate(shifts):
        for index, (w, p, q) in enumerate(_frequency_parts(at_n, theta_f, shift)):
            if _wrapped(w) < 1e-12:  # cos(n w) = 1 and sin(n w) = 0: Euler-Maclaurin on P
                if at_gauss is None:
                    at_gauss = _term_products(m / u, kappa, theta_f)
                    at_ends = _term_products(np.array([start - 1.0, float(start)]), kappa, theta_f)
                pu = _frequency_parts(at_gauss, theta_f, shift)[index][1]
                pe = _frequency_parts(at_ends, theta_f, shift)[index][1]
                correction = -(pe[1] - pe[0]) / 24.0
                out[i] += np.einsum("k,kij->ij", 0.5 * _GAUSS_W * m / u**2, pu) + correction
                last = max(last, float(np.max(np.abs(correction))))
                continue
            z = complex(math.cos(w), math.sin(w))
            ratio = z / (1.0 - z)
            diff = p - 1j * q  # G at start .. start + J
            factor = complex(math.cos(w * start), math.sin(w * start)) / (1.0 - z)
            acc = np.zeros((3, 3), dtype=complex)
            previous = math.inf
            for _ in range(_TAIL_DIFFERENCES):
                term = factor * diff[0]
                size = float(np.max(np.abs(term)))
                if size >= previous:  # the asymptotic series has started to grow (or reached round-off)
                    break
                acc += term
                previous = size
                factor *= ratio
                diff = diff[1:] - diff[:-1]
            out[i] += acc.real
            last = max(last, previous)
    return out, last


def _exact_terms(orders: np.ndarray, kappa: float, h: float, theta_f: float, shifts) -> np.ndarray:
    """Sum over ``orders`` of the work matrices, one per shift angle [rad] (shape (len(shifts), 3, 3))."""
    transfer = ring_transfer(orders, kappa, h)
    shapes = _shape_coefficients(orders, theta_f)
    return np.stack([_work_matrix(orders, transfer, shapes, s) for s in shifts])


def _decoupled_order(h: float) -> int:
    """First order n with 2 n ln h > 18 ln 10, from which ``_transfer_high`` uses ``_transfer_outer``."""
    return int(math.floor(18.0 * math.log(10.0) / (2.0 * math.log(h)))) + 1


def _tail_series(kappa, h, theta_f, shifts, coupling_range, tolerance, max_terms):
    """ring_compliance's "tail" sum: the first N orders term by term and the rest in closed form
    (:func:`_series_tail`), N doubled from its start until the last tail correction is below
    ``tolerance``; (total, N, change), or None when that needs more than ``max_terms`` orders."""
    slowest = min(
        w for s in shifts for w in (_wrapped(s), _wrapped(s + 2 * theta_f), _wrapped(s - 2 * theta_f)) if w > 1e-12
    )
    start = max(1024, 2 * _decoupled_order(h), math.ceil(8.0 / slowest))
    exact: Any = 0.0  # becomes the summed terms' array
    summed = 0
    while start <= max_terms:
        exact = exact + _exact_terms(np.arange(summed, start), kappa, h, theta_f, shifts)
        summed = start
        tail, last = _series_tail(start, kappa, theta_f, shifts)
        change = last / np.max(np.abs(exact[coupling_range]))
        if change < tolerance:
            return exact + tail, start, change
        start *= 2
    return None


def _brute_series(kappa, h, theta_f, shifts, coupling_range, tolerance, max_terms):
    """ring_compliance's "brute" sum: orders added in doubling blocks until the largest change over a
    block is below ``tolerance`` (at least 256 orders) or ``max_terms`` are summed; (total, N, change)."""
    total = _exact_terms(np.arange(0, 64), kappa, h, theta_f, shifts)
    start, change = 64, math.inf
    block = start
    while not ((change < tolerance and start >= 256) or start >= max_terms):
        part = _exact_terms(np.arange(start, start + block), kappa, h, theta_f, shifts)
        total = total + part
        change = float(np.max(np.abs(part)) / np.max(np.abs(total[coupling_range])))
        start += block
        block = start  # doubling
    return total, start, change


def ring_compliance(
    body: BodyGeometry,
    youngs_modulus: float,
    poisson_ratio: float,
    face_width: float,
    plane: str,
    tolerance: float = 1e-6,
    max_terms: int = 1 << 18,
    coupling_range: int = 2,
    method: str = "tail",
) -> RingCompliance:
    """Fillet-foundation work matrices of one body by the elastic-ring series (Eqs. 2.9-2.14).

    Parameters
    ----------
    body : BodyGeometry
        Supplies R_f, h = R_f/R_int, theta_f and z.
    youngs_modulus, poisson_ratio : float
        E [Pa], nu [-].
    face_width : float
        L [m].
    plane : {"strain", "stress"}
        Selects Kolosov's constant.
    tolerance : float
        Accuracy of the dimensionless coefficients, relative to the largest local one (Section 4,
        Eq. 4.3: 1e-6).
    max_terms : int
        Most orders summed term by term.
    coupling_range : int
        Sum the coupling of teeth up to this many pitches apart (default 2: adjacent teeth and
        second neighbours, enough for three loaded pairs).
    method : {"tail", "brute"}
        "tail" (default): the first N orders term by term and the rest in closed form
        (:func:`_series_tail`). N is at least 1024, twice the order from which the bore is
        invisible, and 8 / w_min for the slowest oscillation w_min of the terms (a nearly closed
        root land makes it small); N doubles until the last tail correction is below
        ``tolerance``. "brute": harmonics are added in doubling blocks until the largest change
        over a block is below ``tolerance``. The terms fall like n^-3, so that takes some 65 000
        orders; it is kept as the reference the tail is tested against.

    Returns
    -------
    RingCompliance
        ``terms`` is the number of orders summed term by term, ``change`` the accuracy estimate
        (the last tail correction, or the last block's change), relative to the largest local
        coefficient.
    """
    kappa = kolosov_constant(poisson_ratio, plane)
    h = body.root_to_bore_ratio
    pitch = 2.0 * math.pi / body.teeth
    if not 1 <= coupling_range < body.teeth // 2:
        raise ValueError(f"coupling_range must be in [1, z/2) = [1, {body.teeth // 2}) (got {coupling_range})")
    if method not in ("tail", "brute"):
        raise ValueError(f"method must be 'tail' or 'brute' (got {method!r})")
    shifts = [s * pitch for s in range(-coupling_range, coupling_range + 1)]
    theta_f = body.fillet_half_angle
    series = None
    if method == "tail":
        series = _tail_series(kappa, h, theta_f, shifts, coupling_range, tolerance, max_terms)
    if series is None:  # "brute", or the tail cannot reach the tolerance within max_terms orders
        series = _brute_series(kappa, h, theta_f, shifts, coupling_range, tolerance, max_terms)
    total, start, change = series
    if change >= tolerance:
        warnings.warn(
            f"fillet-foundation series not converged: change {change:.2e} after {start} terms",
            RuntimeWarning,
            stacklevel=1,
        )
    shear = youngs_modulus / (2.0 * (1.0 + poisson_ratio))
    return RingCompliance(
        shifted=total,
        shear_modulus=shear,
        face_width=face_width,
        root_radius=body.root_radius,
        kappa=kappa,
        terms=start,
        change=change,
    )
