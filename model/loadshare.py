r"""Load sharing among any number of loaded tooth pairs, with extended tooth contact and relief.

Zheng et al. (2022), Eqs. 2.15-2.22, written for n pairs (the paper stops at two). The pinion teeth
near the mesh are labelled by an offset j: tooth j has the action angle alpha - j 2 pi / z_p, so
j = 0 is the paper's tooth pair 1 and j = 1 its pair 2.

Deflection of tooth pair j along the line of action (Eq. 2.15 for n pairs):

    delta_j = sum_k C_jk F_k + delta_h(F_j),

with C_jj the beam and local foundation compliances of pinion and gear and C_jk (j != k) the
fillet-foundation coupling of both bodies between teeth |k - j| pitches apart (the ring series of
:mod:`model.foundation` gives it for adjacent teeth and for second neighbours; C is symmetric by
Maxwell-Betti). delta_h is the Hertz approach of the pair (Eq. 2.5).

Compatibility (Eqs. 2.19-2.20 for n pairs): every loaded pair sees the same mesh approach Delta,
and a pair carries load only where its unloaded normal gap g_j closes:

    delta_j + g_j = Delta   if F_j > 0,      delta_j + g_j >= Delta   if F_j = 0,
    F_j >= 0,               sum_j F_j = W = T / R_bp.

g_j is the rigid-body separation of :mod:`model.separation` outside the theoretical path (zero on
it) plus the tip and root relief of both bodies (:mod:`model.modification`). This is the
complementarity (KKT) system of the strictly convex problem

    min  1/2 F^T C F + sum_j H(F_j) + g^T F     subject to  F >= 0,  sum_j F_j = W,

with H' = delta_h and Delta its multiplier, so the solution exists and is unique. It is solved by a
primal-dual active-set iteration with a Newton solve of the active equations (vectorised over all
mesh positions); the set is final when no loaded pair has F_j < 0 and no unloaded pair is pressed
into contact. With two candidate pairs it reduces to the paper's two-pair bisection.

Contact bounds (Eq. 2.21 for n pairs): a tooth is in contact where it would be pressed in if it
were left out: r(a) = Delta' - sum_k C_jk F'_k - g_j(a) > 0, with (F', Delta') the solution
without tooth j. Its entry a_in and exit a_out are the sign changes of r, found on a grid over
its search window (1.5 pitches beyond each end of the theoretical path) and refined by the
Illinois method to machine precision. The paper's bounds are phi_1 = a_in + 2 pi / z_p (where
pair 2 touches) and phi_2 = a_out, and the extended contact ratio is ECR = (a_out - a_in) z_p / 2 pi.
The explicit Eq. 2.22 is linear in T and would give extensions about a hundred times too small
(MODEL.md section 4); it is not used.

Up to ``MAX_LOADED_PAIRS`` = 3 pairs may share the load (ECR < 3): the foundation coupling is
summed up to second neighbours. A higher ECR is refused with :class:`ContactRatioError`.

In the extended zones the contact is the mating tip corner, so the stiffness parts of the extended
pair are evaluated at the ends of its theoretical path (the paper's remark that
K(alpha + d alpha) ~ K(alpha) over such small shifts).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .foundation import RingCompliance, check_sainsot_range, cornell_plane, ring_compliance, sainsot_compliance
from .geometry import MeshGeometry, mesh_geometry, moment_arm, rolls_at
from .modification import Relief, pair_reliefs, relief_at, roll_length
from .pair import GearPair
from .roots import bisect_predicate, illinois
from .separation import approach_contact, contact_radii, recess_contact
from .stiffness import _hertz_scale, constant_hertz_stiffness, tooth_compliance

__all__ = [
    "ModelOptions",
    "PairModel",
    "build_model",
    "ContactRatioError",
    "LoadSharing",
    "MAX_LOADED_PAIRS",
]

MAX_LOADED_PAIRS = 3
SEARCH_PITCHES = 1.5  # how far beyond each end of the theoretical path a tooth may touch [pitches]
_GRID = 65  # samples of the contact residual over one tooth's search window


# The fillet-foundation models of ModelOptions.foundation.
FOUNDATIONS = ("series", "sainsot", "rigid")


class ContactRatioError(ValueError):
    """More tooth pairs would share the load than the model supports (ECR >= MAX_LOADED_PAIRS)."""


@dataclass(frozen=True)
class ModelOptions:
    """Switches of the mesh-stiffness model.

    Attributes
    ----------
    etc : bool
        Model the load-dependent extended tooth contact (default) or keep the theoretical intervals.
    foundation : {"series", "sainsot", "rigid"}
        Elastic-ring series (default, with adjacent-tooth coupling), Sainsot's polynomial (local
        term only, plane strain, no coupling), or "rigid": the teeth only (beam and contact), on a
        body that does not deform, for a user whose shaft or body model already carries the body's
        compliance (the ring's wind-up from the bore to the root and the teeth's rotation at their
        root; :mod:`model.terms` shows how much that is).
    hertz : {"load", "constant"}
        Load-dependent Eq. 2.5 (default) or the constant pi E L / (4 (1 - nu^2)).
    plane : {"auto", "strain", "stress"} or None
        ``None`` takes the pair's setting; "auto" applies Cornell's rule.
    stiffness_definition : {"paper", "transmission_error"}
        Eq. 3.1, sum of F_j / delta_j (default), or (T / R_bp) / loaded approach.
    series_tolerance : float
        Convergence tolerance of the ring series (1e-6, Section 4).
    coupling_range : int
        Foundation coupling between teeth up to this many pitches apart: 2 (default) couples
        adjacent teeth and second neighbours; 1 drops the second-neighbour term (for comparison).
    relief_contact : {"exact", "conjugate"}
        Where a relieved pair's gap is taken: where the modified profiles really touch, their
        smallest distance (default, :mod:`model.flank_contact`), or the reliefs added at the
        conjugate point of the involutes (the first-order rule of earlier versions, kept for
        comparison: it overstates a steep relief's gap by rho (slope R_b / s)^2 / 2).
    """

    etc: bool = True
    foundation: str = "series"
    hertz: str = "load"
    plane: str | None = None
    stiffness_definition: str = "paper"
    series_tolerance: float = 1e-6
    coupling_range: int = MAX_LOADED_PAIRS - 1
    relief_contact: str = "exact"

    def __post_init__(self):
        if self.relief_contact not in ("exact", "conjugate"):
            raise ValueError(f"relief_contact must be 'exact' or 'conjugate' (got {self.relief_contact!r})")
        if self.foundation not in FOUNDATIONS:
            raise ValueError(f"foundation must be one of {', '.join(FOUNDATIONS)} (got {self.foundation!r})")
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
        if self.coupling_range not in range(1, MAX_LOADED_PAIRS):
            raise ValueError(f"coupling_range must be in [1, {MAX_LOADED_PAIRS - 1}] (got {self.coupling_range!r})")


@dataclass(frozen=True)
class LoadSharing:
    """Solution of the load sharing at a set of mesh positions.

    Arrays of shape (..., n) run over the candidate teeth ``offsets`` (tooth j has the action angle
    alpha - j 2 pi / z_p); ``approach`` has the shape of the positions.
    """

    offsets: tuple[int, ...]
    force: np.ndarray  # F_j [N]
    deflection: np.ndarray  # delta_j, elastic deflection of pair j [m]
    gap: np.ndarray  # g_j, unloaded normal gap (rigid separation + relief) [m]; inf: cannot touch
    #   (off the search window, or outside the contact interval when one was given)
    approach: np.ndarray  # Delta, the loaded mesh approach (static transmission error) [m]
    compliance: np.ndarray | None = None  # C_jk (..., n, n) [m/N]; beam part zero where gap is inf

    @property
    def pairs_in_contact(self) -> np.ndarray:
        """Number of loaded tooth pairs at each position."""
        return np.count_nonzero(self.force > 0.0, axis=-1)


@dataclass(frozen=True)
class PairModel:
    """A gear pair with everything that does not depend on the torque precomputed."""

    pair: GearPair
    options: ModelOptions
    mesh: MeshGeometry
    plane: str
    ring_pinion: RingCompliance | None
    ring_gear: RingCompliance | None
    relief_pinion: Relief = Relief()
    relief_gear: Relief = Relief()
    # Torque-independent parts (gaps, compliances) at the position sets every torque revisits: the
    # contact-bound grid and the mesh positions of a cycle. Not an input: a copy starts empty.
    _memo: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    @property
    def pitch(self) -> float:
        """Mesh cycle 2 pi / z_p [rad]."""
        return self.mesh.cycle

    @property
    def modified(self) -> bool:
        """True when either body carries a tip or root relief."""
        return self.relief_pinion.active or self.relief_gear.active

    def _hertz(self, force):
        """Hertz approach delta_h(F) [m], extended as an odd function to F < 0 (for the Newton steps)."""
        p = self.pair
        force = np.asarray(force, dtype=float)
        if self.options.hertz == "constant":
            return force / constant_hertz_stiffness(p.youngs_modulus, p.poisson_ratio, p.face_width)
        return _hertz_scale(p.youngs_modulus, p.face_width) * np.sign(force) * np.abs(force) ** 0.9

    def deflection(self, c, force) -> np.ndarray:
        """delta_j = sum_k C_jk F_k + delta_h(F_j) [m] for compliances c (..., n, n) and forces (..., n) [N]."""
        return np.einsum("...jk,...k->...j", c, force) + self._hertz(force)

    def _hertz_slope(self, force, floor: float):
        """d delta_h / dF [m/N]; |F| is floored at ``floor`` where the 0.9 power law is singular."""
        p = self.pair
        if self.options.hertz == "constant":
            return np.full(
                np.shape(force), 1.0 / constant_hertz_stiffness(p.youngs_modulus, p.poisson_ratio, p.face_width)
            )
        return 0.9 * _hertz_scale(p.youngs_modulus, p.face_width) * np.maximum(np.abs(force), floor) ** -0.1

    def _points(self, pinion_action):
        """Action angles and moment arms on pinion and gear, clamped to the theoretical path."""
        lo, hi = self.mesh.pinion_tooth_range
        a_p = np.clip(pinion_action, lo, hi)
        _, roll_g = rolls_at(self.mesh, a_p)
        a_g = roll_g - self.mesh.gear.base_half_angle
        return (a_p, moment_arm(self.mesh.pinion, a_p)), (a_g, moment_arm(self.mesh.gear, a_g))

    def search_window(self) -> tuple[float, float]:
        """Action angles [rad] between which a pinion tooth may touch (beyond them its gap is inf)."""
        lo, hi = self.mesh.pinion_tooth_range
        if not self.options.etc:
            return lo, hi
        return lo - SEARCH_PITCHES * self.pitch, hi + SEARCH_PITCHES * self.pitch

    def candidate_offsets(self, alpha_min: float, alpha_max: float, span=None) -> tuple[int, ...]:
        """Offsets j of every tooth whose action angle alpha - j pitch enters ``span`` (action angles
        [rad]; by default the search window) for some alpha in [alpha_min, alpha_max]."""
        lo, hi = self.search_window() if span is None else span
        first = math.ceil((alpha_min - hi) / self.pitch - 1e-9)
        last = math.floor((alpha_max - lo) / self.pitch + 1e-9)
        return tuple(range(first, last + 1))

    def compliance_matrix(self, alpha, offsets, needed=None) -> np.ndarray:
        """Linear compliances C_jk [m/N] of the teeth ``offsets`` at mesh positions ``alpha``.

        Returns an array of shape alpha.shape + (n, n): C_jj is the beam and local foundation
        compliance of pinion and gear (without Hertz), C_jk the foundation coupling (deflection of
        pair j per unit load on pair k). Pinion tooth j sits j pitches towards +theta of the pinion's
        loaded-flank frame, its mate j pitches towards -theta of the gear's (see model.foundation).

        ``needed`` (..., n), optional, marks the teeth that can carry load; the beam compliance (the
        costly quadrature) of the others is left at zero, which is exact for what it multiplies:
        their zero force.
        """
        offsets = np.asarray(offsets, dtype=int)
        actions = np.asarray(alpha, dtype=float)[..., None] - offsets * self.pitch
        (ap, up), (ag, ug) = self._points(actions)
        mg = self.mesh
        if needed is None:
            diag = self._beam(mg.pinion, ap) + self._beam(mg.gear, ag)
        else:
            needed = np.broadcast_to(needed, ap.shape)
            diag = np.zeros(ap.shape)
            diag[needed] = self._beam(mg.pinion, ap[needed]) + self._beam(mg.gear, ag[needed])
        if self.options.foundation == "rigid":
            return diag[..., None] * np.eye(len(offsets))
        if self.options.foundation == "sainsot":  # local terms only: added on the diagonal
            diag = diag + self._local_foundation(mg.pinion, ap, up)
            diag = diag + self._local_foundation(mg.gear, ag, ug)
            return diag[..., None] * np.eye(len(offsets))
        c = self.foundation_compliance("pinion", ap, up, offsets) + self.foundation_compliance("gear", ag, ug, offsets)
        return c + diag[..., None] * np.eye(len(offsets))

    def _local_foundation(self, body, alpha_f, arm) -> np.ndarray:
        """Sainsot's local foundation compliance [m/N] of ``body`` at action angles ``alpha_f`` and
        moment arms ``arm`` (its range was checked when the model was built)."""
        p = self.pair
        return sainsot_compliance(body, alpha_f, arm, p.youngs_modulus, p.face_width, warn=False)

    def foundation_compliance(self, side: str, alpha_f, arm, offsets) -> np.ndarray:
        """C^f_jk [m/N], shape alpha_f.shape[:-1] + (n, n): the foundation of one body alone (``side``
        "pinion" or "gear"), deflection of pair j per unit load on pair k, for the teeth ``offsets`` at
        that body's action angles ``alpha_f`` and moment arms ``arm`` (..., n). The ring series with
        its coupling, Sainsot's local terms on the diagonal, or zeros for a rigid body. The
        compliance matrix holds both bodies' plus the beams (:meth:`compliance_matrix`;
        :mod:`model.terms` splits them)."""
        offsets = np.asarray(offsets, dtype=int)
        n = len(offsets)
        body = self.mesh.pinion if side == "pinion" else self.mesh.gear
        if self.options.foundation == "rigid":
            return np.zeros(np.shape(alpha_f)[:-1] + (n, n))
        if self.options.foundation == "sainsot":
            return self._local_foundation(body, alpha_f, arm)[..., None] * np.eye(n)
        ring = self.ring_pinion if side == "pinion" else self.ring_gear
        assert ring is not None  # the series foundation has its rings
        # pinion tooth j sits j pitches towards +theta, its mate j pitches towards -theta
        return ring.compliance_matrix(alpha_f, arm, offsets if side == "pinion" else -offsets)

    def _beam(self, body, alpha_f) -> np.ndarray:
        """Beam compliance of ``body`` at action angles ``alpha_f`` [m/N], the quadrature once per
        distinct angle (every tooth beyond an end of the path is evaluated at that end)."""
        p = self.pair
        values, inverse = np.unique(np.asarray(alpha_f, dtype=float), return_inverse=True)
        return tooth_compliance(body, values, p.youngs_modulus, p.poisson_ratio, p.face_width)[
            inverse.reshape(np.shape(alpha_f))
        ]

    def tooth_gap(self, action) -> np.ndarray:
        """Unloaded normal gap g [m] of the tooth pair whose pinion tooth has action angle ``action``.

        Zero on the theoretical path and the exact rigid separation of :mod:`model.separation`
        outside it (with ETC). With a relief it is the smallest distance between the modified
        profiles (:mod:`model.flank_contact`), or with ``relief_contact="conjugate"`` the rigid gap
        plus both reliefs at the conjugate point. ``inf`` where the pair cannot touch: outside the
        search window, or off the theoretical path without ETC.
        """
        a = np.asarray(action, dtype=float)
        mg = self.mesh
        lo, hi = mg.pinion_tooth_range
        w_lo, w_hi = self.search_window()
        before, after = a < lo, a > hi
        if self.options.etc:
            g_app, r_app = approach_contact(mg, a + self.pitch)
            g_rec, r_rec = recess_contact(mg, a)
            gap = np.where(before, g_app, np.where(after, g_rec, 0.0))
        else:
            gap = np.where(before | after, np.inf, 0.0)
        gap = np.where((a < w_lo) | (a > w_hi), np.inf, gap)
        if self.modified and self.options.relief_contact == "exact":
            # where the modified profiles really touch: their smallest distance, which is the rigid
            # separation above when the reliefs vanish (imported here: flank_contact's numba loops,
            # and numba itself, 0.4 s, are needed only by a modified pair)
            from .flank_contact import modified_gap

            gap = np.array(np.broadcast_to(gap, np.broadcast_shapes(gap.shape, a.shape)))
            near = np.isfinite(gap)
            gap[near] = modified_gap(mg, self.relief_pinion, self.relief_gear, np.broadcast_to(a, gap.shape)[near])
            return gap
        if self.modified:
            gp, gg = mg.pinion, mg.gear
            roll_p, roll_g = rolls_at(mg, a)
            s_p, s_g = gp.base_radius * roll_p, gg.base_radius * roll_g
            if self.options.etc:
                # extended zones: the mating tip corner touches the flank at the corner's radius
                s_p = np.where(before, roll_length(gp.base_radius, r_app), s_p)
                s_g = np.where(after, roll_length(gg.base_radius, r_rec), s_g)
            gap = gap + relief_at(self.relief_pinion, s_p) + relief_at(self.relief_gear, s_g)
        return gap

    def contact_rolls(self, action) -> tuple[np.ndarray, np.ndarray]:
        """Roll lengths s_p, s_g [m], on the pinion and the gear flank, of where the unloaded tooth pair
        of pinion action angle ``action`` [rad] touches or comes nearest.

        For a relieved pair (``relief_contact="exact"``) the closest points of the modified profiles
        (:func:`model.flank_contact.modified_contact`), which a steep relief moves by up to a
        millimetre; otherwise where the unmodified flanks meet (:func:`model.separation.contact_radii`).
        """
        a = np.asarray(action, dtype=float)
        mg = self.mesh
        r_p, r_g = contact_radii(mg, a)
        s_p, s_g = roll_length(mg.pinion.base_radius, r_p), roll_length(mg.gear.base_radius, r_g)
        if self.modified and self.options.relief_contact == "exact":
            from .flank_contact import modified_contact  # as in gap: only a modified pair needs it

            w_lo, w_hi = self.search_window()
            near = (a >= w_lo) & (a <= w_hi)
            _, s_p[near], s_g[near] = modified_contact(mg, self.relief_pinion, self.relief_gear, a[near])
        return s_p, s_g

    def share(
        self,
        alpha,
        load,
        offsets=None,
        exclude: int | None = None,
        interval=None,
        keep: bool = False,
        extra_gap=None,
        extra_compliance=None,
    ) -> LoadSharing:
        """Solve the load sharing at mesh positions ``alpha`` for a line-of-action load W [N] > 0.

        Parameters
        ----------
        alpha : array_like
            Mesh positions [rad].
        load : float or array_like
            W = T / R_bp [N], > 0; an array broadcast against ``alpha`` solves several loads at
            once (for example shape (L, 1) against positions (P,) gives results of shape (L, P)).
        offsets : sequence of int, optional
            Candidate teeth; by default every tooth that can touch at these positions.
        exclude : int, optional
            An offset held out of contact (its force is zero), for the contact-bound residual.
        interval : (a_in, a_out), optional
            The contact interval of one tooth (:meth:`contact_interval`) when already known: teeth
            outside it are left out and those inside start loaded, so the active set is right from
            the first Newton solve (the result is the same, only faster). Each end may be an array
            broadcast like ``load``.
        keep : bool
            Keep the torque-independent parts at these positions for later calls (a position set
            that every torque of a table revisits).
        extra_gap : array_like, optional
            Gap [m] added to each tooth pair's own, broadcast against (..., len(offsets)): the
            per-tooth deviations of one mesh cycle (:mod:`model.hunting`).
        extra_compliance : array_like, optional
            Compliance [m/N] added to each tooth pair's own (the diagonal C_jj), broadcast like
            ``extra_gap``: a cracked tooth's beam (:mod:`model.hunting`).
        """
        w = np.asarray(load, dtype=float)
        if not np.all(w > 0.0):
            raise ValueError(f"load W must be > 0 N (got {load})")
        alpha = np.asarray(alpha, dtype=float)
        if offsets is None:
            span = None if interval is None else (float(np.min(interval[0])), float(np.max(interval[1])))
            offsets = self.candidate_offsets(float(alpha.min()), float(alpha.max()), span)
        offsets = tuple(int(j) for j in offsets)
        off = np.asarray(offsets)
        action, gap, c = self._parts(alpha, offsets, keep)
        extra = None if extra_gap is None else np.asarray(extra_gap, dtype=float)
        soft = None if extra_compliance is None else np.asarray(extra_compliance, dtype=float)
        shape = np.broadcast_shapes(
            alpha.shape,
            w.shape,
            *(() if interval is None else (np.shape(interval[0]), np.shape(interval[1]))),
            *(() if extra is None else (extra.shape[:-1],)),
            *(() if soft is None else (soft.shape[:-1],)),
        )
        n = len(offsets)
        if shape != alpha.shape:  # several loads or intervals at these positions
            action = np.broadcast_to(action, shape + (n,))
            gap = np.broadcast_to(gap, shape + (n,))
            c = np.broadcast_to(c, shape + (n, n))
        if extra is not None:
            gap = gap + extra
        if soft is not None:
            c = c + np.broadcast_to(soft, shape + (n,))[..., None] * np.eye(n)
        start = None
        if interval is not None:
            margin = 1e-9 * self.pitch
            a_in = np.asarray(interval[0], dtype=float)[..., None]
            a_out = np.asarray(interval[1], dtype=float)[..., None]
            gap = np.where((action >= a_in - margin) & (action <= a_out + margin), gap, np.inf)
            start = np.isfinite(gap) & (action > a_in) & (action < a_out)
        allowed = np.isfinite(gap)
        if exclude is not None:
            allowed = allowed & (off != exclude)
            start = None if start is None else start & allowed
        force, approach = self._solve(
            c, np.where(allowed, gap, np.inf), w if w.shape == shape else np.broadcast_to(w, shape), start
        )
        deflection = self.deflection(c, force)
        return LoadSharing(
            offsets=offsets, force=force, deflection=deflection, gap=gap, approach=approach, compliance=c
        )

    def _parts(self, alpha: np.ndarray, offsets: tuple[int, ...], keep: bool = False):
        """Action angles, gaps and compliances (beam part where the gap is finite) of the teeth ``offsets``.

        They do not depend on the torque. With ``keep`` (the bound grid, a cycle's positions) they
        are kept, read-only, so a torque table computes them once.
        """
        key = (alpha.shape, alpha.tobytes(), offsets)
        hit = self._memo.get(key)
        if hit is None:
            action = alpha[..., None] - np.asarray(offsets) * self.pitch
            gap = self.tooth_gap(action)
            c = self.compliance_matrix(alpha, offsets, needed=np.isfinite(gap))
            hit = (action, gap, c)
            if keep and len(self._memo) < 16:
                for array in hit:
                    array.flags.writeable = False
                self._memo[key] = hit
        return hit

    def _solve(self, c, gap, load, start=None):
        """Primal-dual active-set solution of the n-pair compatibility system (module docstring).

        ``load`` is W [N], a float or an array of the positions' shape (several loads at once).
        ``start`` is an optional first guess of the loaded teeth (..., n); by default the teeth with
        the smallest gap. Returns the forces (..., n) [N] and the approach Delta (...) [m]; Delta is
        nan where no tooth can touch.
        """
        shape = gap.shape
        n = shape[-1]
        c = c.reshape(-1, n, n)
        gap = gap.reshape(-1, n)
        m = len(gap)
        # W per position (one load, or several solved at once); the active-set tolerance is scaled
        # per load, so solving loads together gives what solving them one by one gives.
        if np.ndim(load) == 0:
            w, uniform = np.full(m, float(load)), True
        else:
            w = np.broadcast_to(np.asarray(load, dtype=float), shape[:-1]).reshape(-1)
            uniform = m == 0 or bool(np.all(w == w[0]))
        group = np.zeros(m, dtype=int) if uniform else np.unique(w, return_inverse=True)[1].reshape(-1)
        finite = np.isfinite(gap)
        g = np.where(finite, gap, 0.0)
        any_finite = finite.any(axis=1)
        g_min = np.min(np.where(finite, gap, np.inf), axis=1, keepdims=True)
        active = finite & (gap <= g_min)
        if start is not None:
            guess = start.reshape(-1, n) & finite
            active = np.where(guess.any(axis=1, keepdims=True), guess, active)
        force = np.where(active, w[:, None] / np.maximum(active.sum(axis=1, keepdims=True), 1), 0.0)
        approach = np.zeros(m)
        eye = np.eye(n, dtype=bool)
        diag = np.arange(n)
        scale = None
        # Many positions (a table's torques x positions): only those whose active set is new, and in
        # Newton only those not yet converged, are solved again. Few: all of them each time, which
        # costs less than picking them out.
        subset = m >= 256
        rows = slice(None)  # the positions whose active set is new (all, at first)
        for _ in range(4 * n + 8):
            # Newton on the active equations: sum_k C_jk F_k + delta_h(F_j) + g_j - Delta = 0 (j active),
            # F_j = 0 (j inactive), sum_j F_j = W.
            act, cr, gr, wr, fin = active[rows], c[rows], g[rows], w[rows], any_finite[rows]
            fr, ar = force[rows], approach[rows]
            both = act[:, :, None] & act[:, None, :]
            jac0 = np.zeros((len(act), n + 1, n + 1))
            jac0[:, :n, :n] = np.where(both, cr, 0.0) + np.where(eye & ~act[:, :, None], 1.0, 0.0)
            jac0[:, :n, n] = np.where(act, -1.0, 0.0)
            jac0[:, n, :n] = np.where(act, 1.0, 0.0)
            jac0[~fin, n, n] = 1.0
            live = slice(None)  # rows of this round whose Newton steps are not yet at round-off (all, at first)
            for _ in range(60):
                al, fl, wl = act[live], fr[live], wr[live]
                jac = jac0[live]
                if isinstance(live, slice):  # a view: the Hertz slopes must not land in jac0
                    jac = jac.copy()
                jac[:, diag, diag] += np.where(al, self._hertz_slope(fl, 1e-9 * wl[:, None]), 0.0)
                res = np.empty((len(al), n + 1, 1))
                res[:, :n, 0] = np.where(al, self.deflection(cr[live], fl) + gr[live] - ar[live, None], fl)
                res[:, n, 0] = np.where(fin[live], fl.sum(axis=1) - wl, ar[live])
                step = np.linalg.solve(jac, res)[..., 0]
                fr[live] = fl - step[:, :n]
                ar[live] = ar[live] - step[:, n]
                going = np.max(np.abs(step[:, :n]), axis=1) > 4e-16 * wl
                if not going.any():
                    break
                if subset and not going.all():
                    live = np.arange(len(act))[live][going]
            if not isinstance(rows, slice):  # (a slice gave views: force and approach are updated already)
                force[rows], approach[rows] = fr, ar
            elastic = self.deflection(cr, fr)
            if scale is None:
                spread = np.where(any_finite, np.abs(approach - np.where(any_finite, g_min[:, 0], 0.0)), 0.0)
                if uniform:
                    scale = np.full(m, max(float(np.max(spread, initial=0.0)), 1e-300))
                else:
                    scale = np.zeros(group.max() + 1)
                    np.maximum.at(scale, group, spread)
                    scale = np.maximum(scale, 1e-300)[group]
            pressed = ar[:, None] - (elastic + gr) > 1e-12 * scale[rows, None]
            new = (act & (fr > 0.0)) | (~act & finite[rows] & pressed)
            changed = np.any(new != act, axis=1)
            if not changed.any():
                break
            if subset:
                rows = np.arange(m)[rows][changed]
                active[rows] = new[changed]
            else:
                active = new
            force[rows] = np.where(active[rows], force[rows], 0.0)
        else:
            raise RuntimeError("load sharing: the active-set iteration did not settle")
        force = np.where(active, np.maximum(force, 0.0), 0.0)
        approach = np.where(any_finite, approach, np.nan)
        return force.reshape(shape), approach.reshape(shape[:-1])

    def _contact_residual(self, action, load, keep: bool = False) -> np.ndarray:
        """r(a) of the module docstring [m] for a tooth at action angles ``action``: > 0 in contact.

        ``load`` is W [N], a float or an array broadcast against ``action``. At W = 0 (a float) it
        is min_k g_k - g_j over the other teeth (the limit T -> 0+): >= 0 in contact.
        """
        action = np.asarray(action, dtype=float)
        offs = self.candidate_offsets(float(action.min()), float(action.max()))
        off = np.asarray(offs)
        if np.ndim(load) == 0 and load <= 0.0:
            gap = self.tooth_gap(action[..., None] - off * self.pitch)
            others = np.where(off != 0, gap, np.inf)
            return np.min(others, axis=-1) - gap[..., offs.index(0)]
        sol = self.share(action, load, offs, exclude=0, keep=keep)
        own = offs.index(0)
        assert sol.compliance is not None  # share() always returns it
        c_row = sol.compliance[..., own, :]
        pushed = np.einsum("...k,...k->...", c_row, sol.force)
        r = sol.approach - pushed - sol.gap[..., own]
        return np.where(np.isnan(sol.approach), np.inf, r)

    def contact_interval(self, load: float) -> tuple[float, float]:
        """Action angles (a_in, a_out) [rad] of one pinion tooth where it enters and leaves contact.

        Raises
        ------
        ContactRatioError
            If the extended contact ratio reaches ``MAX_LOADED_PAIRS``.
        """
        a_in, a_out = self.contact_intervals([load])
        return float(a_in[0]), float(a_out[0])

    def contact_intervals(self, loads) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`contact_interval` for several loads W [N] at once (arrays a_in, a_out [rad]).

        The grid residuals of all loads are one vectorised solve on the grid's kept compliances,
        and the Illinois iterations refine the bounds of all loads together.

        Raises
        ------
        ContactRatioError
            If the extended contact ratio reaches ``MAX_LOADED_PAIRS`` at one of the loads.
        """
        loads = np.asarray(loads, dtype=float).reshape(-1)
        mg = self.mesh
        lo, hi = mg.pinion_tooth_range
        a_in = np.full(len(loads), lo)
        a_out = np.full(len(loads), hi)
        if not self.modified and not self.options.etc:
            return a_in, a_out
        w_lo, w_hi = self.search_window()
        x = np.linspace(w_lo, w_hi, _GRID)
        if not self.options.etc:  # the theoretical ends must be grid points
            x[0], x[-1] = lo, hi
        rows = np.nonzero(loads > 0.0)[0]
        residual = {}
        if len(rows):
            r_all = self._contact_residual(x, loads[rows, None], keep=True)
            residual = {int(i): r_all[k] for k, i in enumerate(rows)}
        for unloaded in np.nonzero(loads <= 0.0)[0]:
            if self.modified:
                residual[int(unloaded)] = self._contact_residual(x, 0.0)
        brackets = []  # (row, end, lo, hi, f_lo, f_hi)
        for i, r in residual.items():
            load = float(loads[i])
            inside = r >= 0.0 if load <= 0.0 else r > 0.0
            hits = np.nonzero(inside)[0]
            if len(hits) == 0 or not inside[hits[0] : hits[-1] + 1].all():
                raise ValueError(
                    self._no_contact_reason(
                        load,
                        "no tooth pair comes into contact"
                        if len(hits) == 0
                        else "a tooth pair loses contact in mid-path",
                    )
                )
            i0, i1 = int(hits[0]), int(hits[-1])
            if self.options.etc and (i0 == 0 or i1 == len(x) - 1):
                raise self._too_many(load)
            if i0 == 0:
                a_in[i] = x[i0]
            else:
                brackets.append((i, 0, x[i0 - 1], x[i0], r[i0 - 1], r[i0]))
            if i1 == len(x) - 1:
                a_out[i] = x[i1]
            else:
                brackets.append((i, 1, x[i1 + 1], x[i1], r[i1 + 1], r[i1]))
        for zero in (True, False):
            chosen = [b for b in brackets if (loads[b[0]] <= 0.0) == zero]
            if not chosen:
                continue
            row, end, lo_b, hi_b, f_lo, f_hi = (np.array(v) for v in zip(*chosen))
            if zero:
                roots = bisect_predicate(lambda a: self._contact_residual(a, 0.0) >= 0.0, lo_b, hi_b)
            else:
                roots = illinois(
                    lambda a, index, row=row: self._contact_residual(a, loads[row[index]]), lo_b, hi_b, f_lo, f_hi
                )[0]
            a_in[row[end == 0]] = roots[end == 0]
            a_out[row[end == 1]] = roots[end == 1]
        for i in range(len(loads)):
            if (a_out[i] - a_in[i]) / self.pitch >= MAX_LOADED_PAIRS:
                raise self._too_many(float(loads[i]))
        return a_in, a_out

    def contact_bounds(self, load: float) -> tuple[float, float]:
        """Ends of the extended contact (phi_1, phi_2) [rad] for a line-of-action load W [N] (Eq. 2.21).

        phi_1 is the mesh position at which pair 2 (the tooth one pitch behind) touches, phi_2
        where pair 1 lets go; ECR = 1 + (phi_2 - phi_1) z_p / 2 pi. Without ETC or relief, or at
        W = 0 without relief, they are beta2 and beta3.

        Raises
        ------
        ContactRatioError
            If the extended contact ratio reaches ``MAX_LOADED_PAIRS``.
        """
        return self.bounds_of(self.contact_interval(load))

    def bounds_of(self, interval: tuple[float, float]) -> tuple[float, float]:
        """(phi_1, phi_2) [rad] of a contact interval (a_in, a_out) of one tooth."""
        if not self.modified and interval == self.mesh.pinion_tooth_range:
            return self.mesh.beta2, self.mesh.beta3  # exactly, not beta2 - pitch + pitch
        return interval[0] + self.pitch, interval[1]

    def _no_contact_reason(self, load: float, what: str) -> str:
        """Why the contact search found no interval: the reliefs where the pair has any, else the
        deflection the load gives against the tooth's size (a torque, or a modulus, off by orders)."""
        p = self.pair
        torque = load * self.mesh.pinion.base_radius
        if self.modified:
            return f"pair {p.name!r} at {torque:g} N.m: {what}; the relief amounts are too large for this torque"
        single = float(self.compliance_matrix(np.array([self.mesh.beta1]), (0,))[0, 0, 0]) * load
        single += float(self._hertz(load))
        return (
            f"pair {p.name!r} at {torque:g} N.m: {what}: the load would deflect one tooth pair by about "
            f"{single:.3g} m, {single / p.module:.3g} modules, far beyond the small deflections the model's "
            f"geometry holds for; check the torque and youngs_modulus = {p.youngs_modulus:g} Pa"
        )

    def _too_many(self, load: float) -> ContactRatioError:
        torque = load * self.mesh.pinion.base_radius
        return ContactRatioError(
            f"pair {self.pair.name!r} at torque {torque:.6g} N.m: the extended contact ratio reaches "
            f"{MAX_LOADED_PAIRS}, so {MAX_LOADED_PAIRS + 1} tooth pairs would share the load (the model "
            f"supports up to {MAX_LOADED_PAIRS}); lower the torque or run with ETC off"
        )


def build_model(pair: GearPair, options: ModelOptions | None = None) -> PairModel:
    """Precompute geometry, reliefs and fillet-foundation series of a pair (everything torque-independent)."""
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
        ring_p = ring_compliance(mesh.pinion, *args, coupling_range=options.coupling_range)
        ring_g = (
            ring_p
            if mesh.gear == mesh.pinion
            else ring_compliance(mesh.gear, *args, coupling_range=options.coupling_range)
        )
    relief_p, relief_g = pair_reliefs(pair, mesh)
    return PairModel(
        pair=pair,
        options=options,
        mesh=mesh,
        plane=plane,
        ring_pinion=ring_p,
        ring_gear=ring_g,
        relief_pinion=relief_p,
        relief_gear=relief_g,
    )
