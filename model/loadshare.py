r"""Load sharing in single, double and extended tooth contact (Zheng et al. 2022, Eqs. 2.15-2.22).

Two pinion teeth are modelled at a time: tooth 1 with action angle a and tooth 2 one base pitch
behind it (a - 2 pi / z_p). With the load W = T / R_bp, the deflection of tooth pair j along the
line of action is (Eq. 2.15)

    delta_j = F_j c_jj + delta_h(F_j) + F_k c_jk,

where c_jj sums the beam and local foundation compliances of pinion and gear, delta_h is the Hertz
approach of the pair and c_jk the adjacent-tooth foundation couplings of both bodies.

Deformation compatibility (Eqs. 2.19-2.20, written for any contact state): both loaded pairs see
the same mesh approach, delta_1 + g_1 = delta_2 + g_2, where g_j >= 0 is the rigid-body normal gap
of pair j (zero on its theoretical path, :mod:`model.separation` outside). With F_1 + F_2 = W, the
residual r(F_2) = (delta_1 + g_1) - (delta_2 + g_2) is strictly decreasing in F_2, since
-dr/dF_2 = c_11 + c_22 - 2 c_12 + delta_h'(F_1) + delta_h'(F_2) > 0. Hence: r(0) <= 0 means tooth
2 is not in contact, r(W) >= 0 means tooth 1 is not, and otherwise the root in (0, W) is found by
bisection (vectorised over all mesh positions, to machine precision).

Extended-contact bounds (Eq. 2.21): the approach start phi_1 is where the incoming pair touches
with zero force, r(F_2 = 0) = 0 before beta2; the recess end phi_2 is where the outgoing pair lets
go, r(F_2 = W) = 0 after beta3. Both are found by bracketed root finding (vectorised bracket refinement) with the exact gap.
(The extracted Eq. 2.21 labels these with the force of the other pair; the mechanics above
decides.) The explicit Eq. 2.22 is linear in T and would give extensions about a hundred times
too small (MODEL.md section 4); it is not used.

In the extended zones the contact is the mating tip corner, so the stiffness parts of the extended
pair are evaluated at the ends of its theoretical path (the paper's remark that
K(alpha + d alpha) ~ K(alpha) over such small shifts).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .foundation import RingCompliance, check_sainsot_range, cornell_plane, ring_compliance, sainsot_compliance
from .geometry import MeshGeometry, mesh_geometry, moment_arm, rolls_at
from .pair import GearPair
from .separation import approach_gap, recess_gap
from .stiffness import constant_hertz_stiffness, hertz_deflection, tooth_compliance

__all__ = ["ModelOptions", "PairModel", "build_model", "TripleContactError", "LoadSharing", "triple_contact_torque"]


class TripleContactError(ValueError):
    """A third tooth pair would come into contact (extended contact ratio >= 2); not modelled."""


@dataclass(frozen=True)
class ModelOptions:
    """Switches of the mesh-stiffness model.

    Attributes
    ----------
    etc : bool
        Model the load-dependent extended tooth contact (default) or keep the theoretical intervals.
    foundation : {"series", "sainsot"}
        Elastic-ring series (default, with adjacent-tooth coupling) or Sainsot's polynomial (local
        term only, plane strain, no coupling).
    hertz : {"load", "constant"}
        Load-dependent Eq. 2.5 (default) or the constant pi E L / (4 (1 - nu^2)).
    plane : {"auto", "strain", "stress"} or None
        ``None`` takes the pair's setting; "auto" applies Cornell's rule.
    stiffness_definition : {"paper", "transmission_error"}
        Eq. 3.1, sum of F_j / delta_j (default), or (T / R_bp) / loaded approach.
    series_tolerance : float
        Convergence tolerance of the ring series (1e-6, Section 4).
    """

    etc: bool = True
    foundation: str = "series"
    hertz: str = "load"
    plane: str | None = None
    stiffness_definition: str = "paper"
    series_tolerance: float = 1e-6

    def __post_init__(self):
        if self.foundation not in ("series", "sainsot"):
            raise ValueError(f"foundation must be 'series' or 'sainsot' (got {self.foundation!r})")
        if self.hertz not in ("load", "constant"):
            raise ValueError(f"hertz must be 'load' or 'constant' (got {self.hertz!r})")
        if self.plane not in (None, "auto", "strain", "stress"):
            raise ValueError(f"plane must be 'auto', 'strain' or 'stress' (got {self.plane!r})")
        if self.stiffness_definition not in ("paper", "transmission_error"):
            raise ValueError(
                f"stiffness_definition must be 'paper' or 'transmission_error' (got {self.stiffness_definition!r})"
            )
        if not 0.0 < self.series_tolerance < 1e-2:
            raise ValueError(f"series_tolerance must be in (0, 1e-2) (got {self.series_tolerance})")


@dataclass(frozen=True)
class LoadSharing:
    """Solution of the load sharing at a set of mesh positions (arrays of one shape)."""

    force: tuple[np.ndarray, np.ndarray]  # F_1, F_2 [N]
    deflection: tuple[np.ndarray, np.ndarray]  # delta_1, delta_2 [m]
    approach: np.ndarray  # loaded mesh approach delta_j + g_j of the loaded pairs [m]


@dataclass(frozen=True)
class PairModel:
    """A gear pair with everything that does not depend on the torque precomputed."""

    pair: GearPair
    options: ModelOptions
    mesh: MeshGeometry
    plane: str
    ring_pinion: RingCompliance | None
    ring_gear: RingCompliance | None

    @property
    def pitch(self) -> float:
        """Mesh cycle 2 pi / z_p [rad]."""
        return self.mesh.cycle

    def _hertz(self, force):
        p = self.pair
        if self.options.hertz == "constant":
            k = constant_hertz_stiffness(p.youngs_modulus, p.poisson_ratio, p.face_width)
            return np.maximum(force, 0.0) / k
        return hertz_deflection(force, p.youngs_modulus, p.face_width)

    def _points(self, pinion_action):
        """Action angles and moment arms on pinion and gear, clamped to the theoretical path."""
        lo, hi = self.mesh.pinion_tooth_range
        a_p = np.clip(pinion_action, lo, hi)
        _, roll_g = rolls_at(self.mesh, a_p)
        a_g = roll_g - self.mesh.gear.base_half_angle
        return (a_p, moment_arm(self.mesh.pinion, a_p)), (a_g, moment_arm(self.mesh.gear, a_g))

    def compliances(self, alpha):
        """Linear compliances [m/N] of the two tooth pairs at mesh positions ``alpha``.

        Returns c11, c22 (beam + local foundation of pinion and gear, without Hertz) and c12, c21
        (foundation coupling: deflection of pair 1 per unit F_2, and of pair 2 per unit F_1).
        """
        p = self.pair
        alpha = np.asarray(alpha, dtype=float)
        (p1, u1), (g1, v1) = self._points(alpha)
        (p2, u2), (g2, v2) = self._points(alpha - self.pitch)
        mg = self.mesh
        beam = lambda body, a: tooth_compliance(body, a, p.youngs_modulus, p.poisson_ratio, p.face_width)
        c11 = beam(mg.pinion, p1) + beam(mg.gear, g1)
        c22 = beam(mg.pinion, p2) + beam(mg.gear, g2)
        if self.options.foundation == "sainsot":
            sf = lambda body, a, u: sainsot_compliance(body, a, u, p.youngs_modulus, p.face_width, warn=False)
            c11 = c11 + sf(mg.pinion, p1, u1) + sf(mg.gear, g1, v1)
            c22 = c22 + sf(mg.pinion, p2, u2) + sf(mg.gear, g2, v2)
            zero = np.zeros_like(c11)
            return c11, c22, zero, zero
        rp, rg = self.ring_pinion, self.ring_gear
        c11 = c11 + rp.compliance(p1, u1, p1, u1, 0) + rg.compliance(g1, v1, g1, v1, 0)
        c22 = c22 + rp.compliance(p2, u2, p2, u2, 0) + rg.compliance(g2, v2, g2, v2, 0)
        # Pinion: tooth 2 trails tooth 1, one pitch towards +theta of the loaded-flank frame; gear:
        # its tooth of pair 2 is one pitch towards -theta (see model.foundation for the frame).
        c12 = rp.compliance(p1, u1, p2, u2, +1) + rg.compliance(g1, v1, g2, v2, -1)
        c21 = rp.compliance(p2, u2, p1, u1, -1) + rg.compliance(g2, v2, g1, v1, +1)
        return c11, c22, c12, c21

    def gaps(self, alpha):
        """Rigid gaps g_1 (recess of pair 1) and g_2 (approach of pair 2) [m]; inf without ETC."""
        alpha = np.asarray(alpha, dtype=float)
        if self.options.etc:
            return recess_gap(self.mesh, alpha), approach_gap(self.mesh, alpha)
        g1 = np.where(alpha <= self.mesh.beta3, 0.0, np.inf)
        g2 = np.where(alpha >= self.mesh.beta2, 0.0, np.inf)
        return g1, g2

    def share(self, alpha, load: float, iterations: int = 64) -> LoadSharing:
        """Solve the load sharing of teeth 1 and 2 at ``alpha`` for a line-of-action load W [N] > 0."""
        alpha = np.asarray(alpha, dtype=float)
        c11, c22, c12, c21 = self.compliances(alpha)
        g1, g2 = self.gaps(alpha)

        def residual(f2):
            f1 = load - f2
            d1 = f1 * c11 + self._hertz(f1) + f2 * c12
            d2 = f2 * c22 + self._hertz(f2) + f1 * c21
            with np.errstate(invalid="ignore"):
                return (d1 + g1) - (d2 + g2)

        r0 = residual(np.zeros_like(alpha))
        rw = residual(np.full_like(alpha, load))
        lo, hi = np.zeros_like(alpha), np.full_like(alpha, load)
        for _ in range(iterations):
            mid = 0.5 * (lo + hi)
            pos = residual(mid) > 0.0
            lo, hi = np.where(pos, mid, lo), np.where(pos, hi, mid)
        f2 = 0.5 * (lo + hi)
        f2 = np.where(r0 <= 0.0, 0.0, np.where(rw >= 0.0, load, f2))
        f1 = load - f2
        d1 = f1 * c11 + self._hertz(f1) + f2 * c12
        d2 = f2 * c22 + self._hertz(f2) + f1 * c21
        approach = np.where(f1 > 0.0, d1 + np.where(np.isfinite(g1), g1, 0.0), d2 + np.where(np.isfinite(g2), g2, 0.0))
        return LoadSharing(force=(f1, f2), deflection=(d1, d2), approach=approach)

    def contact_bounds(self, load: float) -> tuple[float, float]:
        """Ends of the extended contact (phi_1, phi_2) [rad] for a line-of-action load W [N] (Eq. 2.21).

        phi_1 < beta2 is where the incoming pair 2 touches with zero force; phi_2 > beta3 is where
        the outgoing pair 1 lets go. Without ETC or at W = 0 they are beta2 and beta3.

        Raises
        ------
        TripleContactError
            If the extended contact ratio reaches 2 (a third pair would touch).
        """
        mg = self.mesh
        if not self.options.etc or load <= 0.0:
            return mg.beta2, mg.beta3

        def start_residual(a):  # r(F2 = 0): positive where pair 2 is pressed into contact
            c11, _, _, c21 = self.compliances(a)
            _, g2 = self.gaps(a)
            return load * (c11 - c21) + self._hertz(load) - g2

        def end_residual(a):  # -r(F2 = W): positive where pair 1 is still pressed into contact
            _, c22, c12, _ = self.compliances(a)
            g1, _ = self.gaps(a)
            return load * (c22 - c12) + self._hertz(load) - g1

        lo1 = mg.beta3 - self.pitch  # before this, the previous tooth is still on its theoretical path
        hi2 = mg.beta2 + self.pitch
        if start_residual(lo1) > 0.0 or end_residual(hi2) > 0.0:
            raise self._triple(load)
        phi1 = _bracketed_root(start_residual, lo1, mg.beta2)
        phi2 = _bracketed_root(end_residual, mg.beta3, hi2)
        if phi2 - phi1 >= self.pitch:
            raise self._triple(load)
        return phi1, phi2

    def _triple(self, load: float) -> TripleContactError:
        torque = load * self.mesh.pinion.base_radius
        return TripleContactError(
            f"pair {self.pair.name!r} at torque {torque:.6g} N.m: the extended contact ratio reaches 2, so a third "
            f"tooth pair would come into contact (triple contact is not modelled, as in the paper); "
            f"lower the torque or run with ETC off"
        )


def triple_contact_torque(model: PairModel, upper: float = 1e5, rtol: float = 1e-6) -> float:
    """Lowest pinion torque T3 [N m] at which a third tooth pair would come into contact.

    The extended contact ratio grows monotonically with the load (Section 6.1, Fig. 6.3), so T3 is
    found by bisection on whether :meth:`PairModel.contact_bounds` reports triple contact, to a
    relative width ``rtol``. Without ETC the contact ratio is the involute one and does not depend
    on the load: T3 is infinite. Returns ``inf`` when T3 lies above ``upper``.
    """
    if not model.options.etc:
        return math.inf
    rbp = model.mesh.pinion.base_radius

    def triple(torque: float) -> bool:
        try:
            model.contact_bounds(torque / rbp)
        except TripleContactError:
            return True
        return False

    if not triple(upper):
        return math.inf
    lo, hi = 0.0, upper
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if triple(mid) else (mid, hi)
    return hi


def _bracketed_root(fn, lo: float, hi: float, samples: int = 33, levels: int = 4) -> float:
    """Root of a smooth vectorised scalar function with one sign change in [lo, hi].

    Each level evaluates ``samples`` points at once and keeps the sub-interval holding the sign
    change, shrinking the bracket 32-fold; after four levels (about 1e-7 of the start width) linear
    interpolation leaves an error of order (width)^2, far below 1e-12 rad.
    """
    f_lo = f_hi = None
    for _ in range(levels):
        x = np.linspace(lo, hi, samples)
        f = fn(x)
        change = np.nonzero(np.sign(f[:-1]) != np.sign(f[1:]))[0]
        if len(change) == 0:
            raise RuntimeError("no sign change in the extended-contact bracket")
        i = change[0]
        lo, hi, f_lo, f_hi = float(x[i]), float(x[i + 1]), float(f[i]), float(f[i + 1])
    return lo - f_lo * (hi - lo) / (f_hi - f_lo)


def build_model(pair: GearPair, options: ModelOptions | None = None) -> PairModel:
    """Precompute geometry and fillet-foundation series of a pair (everything torque-independent)."""
    options = options or ModelOptions()
    mesh = mesh_geometry(pair)
    plane = options.plane or pair.plane
    if plane == "auto":
        plane = cornell_plane(pair.face_width, pair.module)
    ring_p = ring_g = None
    if options.foundation == "sainsot":
        check_sainsot_range(mesh, plane)
    if options.foundation == "series":
        args = (pair.youngs_modulus, pair.poisson_ratio, pair.face_width, plane, options.series_tolerance)
        ring_p = ring_compliance(mesh.pinion, *args)
        ring_g = ring_p if mesh.gear == mesh.pinion else ring_compliance(mesh.gear, *args)
    return PairModel(pair=pair, options=options, mesh=mesh, plane=plane, ring_pinion=ring_p, ring_gear=ring_g)
