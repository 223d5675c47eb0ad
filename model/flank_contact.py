r"""Where modified flanks really touch: the unloaded gap of a tooth pair with profile modifications.

A relief moves each flank point inward by C(s) along its normal, so the two modified surfaces no
longer touch at the conjugate point of the involutes. The unloaded gap of a pair is the smallest
closure over all the points that can meet:

    g = min over P [ d(P) + C_own(s_P) + C_mate(s_foot(P)) ],

with P a point of one body's flank, d(P) its exact rigid normal gap to the mate's unmodified
involute (all involutes of a base circle are parallel curves: d = R_b (theta_P + inv alpha_P -
Theta), as in :mod:`model.separation`), s_P its roll length and s_foot the roll length of the mate's
flank point on the same normal (the mate's base tangent through P). P runs over the pinion flank
facing the gear flank and over the gear flank facing the pinion flank; the tip corners are the ends
of these ranges, so the extended-contact separations of the unmodified pair come out at the
corners, and the conjugate point (d = 0) on the theoretical path.

Taking the modifications at the conjugate point instead (the first-order rule) overstates a steep
relief's gap: near the contact d(P) = sigma^2 / (2 rho), 1/rho = 1/s_p + 1/s_g (the involutes'
radii of curvature are their roll lengths), with sigma the distance along the common tangent, and
a relief of slope beta in roll length is C0 + beta (R_b / s) sigma there. The minimum is at
sigma* = -rho beta R_b / s, lower by rho (beta R_b / s)^2 / 2: for 20 um over the last 2 mm of roll
of pair B's tips, about 3 um.

The modification is applied along the mate's normal rather than its own; they differ by the angle
between the normals at P, so the error is C (1 - cos), of order C sigma^2 / rho^2: below 1e-3 C here.
Each minimisation is a golden-section search over the radius of P (the sum is convex along a
flank: a convex rigid gap plus convex polynomial reliefs), within the radii whose foot lies on the
mate's flank.
"""

from __future__ import annotations

import math

import numpy as np

from .geometry import MeshGeometry, inv
from .modification import Relief, relief_at, roll_length
from .separation import _flank_base_angles

__all__ = ["modified_gap", "pinion_point_gap", "gear_point_gap"]

_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0
_ITERATIONS = 60  # the bracket shrinks to 0.618^60 = 3e-13 of the flank's radial extent


def _involute_angle(base_radius: float, r):
    with np.errstate(invalid="ignore"):
        return inv(np.arccos(np.clip(base_radius / r, -1.0, 1.0)))


def pinion_point_gap(mesh: MeshGeometry, alpha, radius):
    """(d [m], r_g [m]): the rigid normal gap from the pinion flank point at ``radius`` of tooth
    pair 1 at mesh position ``alpha`` to the conjugate gear involute (R_bg times the gear rotation
    that brings it there), and that point's radius about the gear centre. At the tip radius this is
    :func:`model.separation.recess_contact`."""
    gp, gg = mesh.pinion, mesh.gear
    theta_p, theta_g = _flank_base_angles(mesh, np.asarray(alpha, dtype=float) + gp.base_half_angle)
    angle = theta_p - _involute_angle(gp.base_radius, radius)
    x = radius * np.cos(angle) - mesh.centre_distance
    y = radius * np.sin(angle)
    r_g = np.hypot(x, y)
    phi = np.arctan2(y, x) + _involute_angle(gg.base_radius, r_g) - theta_g
    phi = (phi + math.pi) % (2 * math.pi) - math.pi
    return gg.base_radius * phi, r_g


def gear_point_gap(mesh: MeshGeometry, alpha, radius):
    """(d [m], r_p [m]): the rigid normal gap from the gear flank point at ``radius`` that meets the
    pinion tooth of action angle ``alpha`` - 2 pi / z_p (tooth pair 2 at mesh position ``alpha``) to
    that pinion involute (R_bp times the pinion rotation), and the point's radius about the pinion
    centre. At the gear tip radius this is :func:`model.separation.approach_contact`."""
    gp, gg = mesh.pinion, mesh.gear
    theta_p, theta_g = _flank_base_angles(mesh, np.asarray(alpha, dtype=float) + gp.base_half_angle
                                          - 2 * math.pi / gp.teeth)
    angle = theta_g - _involute_angle(gg.base_radius, radius)
    x = mesh.centre_distance + radius * np.cos(angle)
    y = radius * np.sin(angle)
    r_p = np.hypot(x, y)
    phi = np.arctan2(y, x) + _involute_angle(gp.base_radius, r_p) - theta_p
    return gp.base_radius * phi, r_p


def _bisect_radius(fn, lo, hi, target):
    """The radius in [lo, hi] where the monotone ``fn`` crosses ``target`` (elementwise; lo where
    fn(lo) is already on the target's side of fn(hi), hi where fn(hi) is)."""
    f_lo = fn(lo) - target
    for _ in range(_ITERATIONS):
        mid = 0.5 * (lo + hi)
        f_mid = fn(mid) - target
        same = np.sign(f_mid) == np.sign(f_lo)
        lo, f_lo = np.where(same, mid, lo), np.where(same, f_mid, f_lo)
        hi = np.where(same, hi, mid)
    return 0.5 * (lo + hi)


def _golden_minimum(fn, lo, hi):
    """min of the unimodal ``fn`` over [lo, hi] (elementwise), by golden-section search."""
    a, b = lo.copy(), hi.copy()
    c = b - _GOLDEN * (b - a)
    d = a + _GOLDEN * (b - a)
    fc, fd = fn(c), fn(d)
    for _ in range(_ITERATIONS):
        left = fc <= fd
        b = np.where(left, d, b)
        a = np.where(left, a, c)
        c_new = np.where(left, b - _GOLDEN * (b - a), d)
        d_new = np.where(left, c, a + _GOLDEN * (b - a))
        f_new = fn(np.where(left, c_new, d_new))
        fc, fd = np.where(left, f_new, fd), np.where(left, fc, f_new)
        c, d = c_new, d_new
    return np.minimum(np.minimum(fc, fd), np.minimum(fn(lo), fn(hi)))


def _side(point_gap, own, mate, relief_own: Relief, relief_mate: Relief, alpha):
    """Smallest modified gap over one body's flank points that face the mate's flank."""
    lo_own = max(own.base_radius, own.root_radius) * (1 + 1e-12)
    lo_mate = max(mate.base_radius, mate.root_radius) * (1 + 1e-12)
    shape = np.shape(alpha)
    lo = np.full(shape, lo_own)
    hi = np.full(shape, own.tip_radius)

    def mate_radius(r):
        return point_gap(alpha, r)[1]

    # the mate's radius falls as the point climbs this flank: keep the points whose foot is on the
    # mate's flank, between its lowest flank radius and its tip
    lo = np.where(mate_radius(lo) > mate.tip_radius, _bisect_radius(mate_radius, lo, hi, mate.tip_radius), lo)
    hi = np.where(mate_radius(hi) < lo_mate, _bisect_radius(mate_radius, lo, hi, lo_mate), hi)
    empty = lo >= hi

    def total(r):
        d, r_mate = point_gap(alpha, r)
        return (d + relief_at(relief_own, roll_length(own.base_radius, r))
                + relief_at(relief_mate, roll_length(mate.base_radius, r_mate)))

    out = _golden_minimum(total, lo, np.maximum(hi, lo))
    return np.where(empty, np.inf, out)


def modified_gap(mesh: MeshGeometry, relief_pinion: Relief, relief_gear: Relief, action):
    """Unloaded gap [m] of the tooth pair whose pinion tooth has action angle ``action``, with both
    bodies' reliefs, where the modified flanks really touch (module docstring). Not negative."""
    a = np.asarray(action, dtype=float)
    gp, gg = mesh.pinion, mesh.gear
    pinion_side = _side(lambda al, r: pinion_point_gap(mesh, al, r), gp, gg, relief_pinion, relief_gear, a)
    pitch = 2 * math.pi / gp.teeth
    gear_side = _side(lambda al, r: gear_point_gap(mesh, al + pitch, r), gg, gp, relief_gear, relief_pinion, a)
    return np.maximum(np.minimum(pinion_side, gear_side), 0.0)
