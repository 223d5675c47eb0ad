"""Brute-force unloaded gap of a modified tooth pair: the minimum distance between sampled profiles.

An independent check of :mod:`model.flank_contact`, sharing with it only the placement of the
rigid bodies (``model.separation._flank_base_angles``, checked against the theoretical path and
the extended-contact separations elsewhere) and the relief polynomial (``model.modification``).

Each tooth's transverse profile is built point by point in Cartesian coordinates about its own
centre: the involute of base radius R_b, unwound clockwise from the base point at angle Theta, is
at the roll length s the point T + s t of the base tangent that touches at angle
omega = Theta - s / R_b (T = R_b (cos omega, sin omega), t = (-sin omega, cos omega)). A relief
C(d) of ISO 21771 is material removed normal to the involute at the diameter d: the modified point
at radius r lies on the involute turned back by C / R_b (all involutes of one base circle are
parallel curves), so omega = Theta - (s + C(s)) / R_b, with s = sqrt(r^2 - R_b^2).

A flank runs from max(R_b, R_f) to the tip circle, sampled at ``FLANK_POINTS`` roll lengths plus
the relief's break points (the start of a linear relief is a corner of the profile); the tip land
runs on the tip circle from the modified flank's corner to the tooth's centre line. The gap is the
smallest distance from the vertices of either profile to the polyline of the other (the nearest
vertex by a k-d tree, then its two segments). With 10^4 points on a ~10 mm flank the vertex
spacing h is ~1 um, and the discretisation error of either minimum is of order h^2 / (8 rho)
with rho >= 5 mm: below 1e-10 m.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree

from model.modification import relief_at
from model.separation import _flank_base_angles

FLANK_POINTS = 10_000
LAND_POINTS = 400


def profile(body, relief, base_angle: float, centre: tuple[float, float]) -> np.ndarray:
    """(n, 2) vertices [m]: one modified drive flank from its lowest radius to the tip corner, then the tip land."""
    rb = body.base_radius
    s_lo = math.sqrt(max(max(rb, body.root_radius) ** 2 - rb * rb, 0.0))
    s_hi = math.sqrt(body.tip_radius ** 2 - rb * rb)
    s = np.linspace(s_lo, s_hi, FLANK_POINTS)
    breaks = [b for b in (relief.tip_start, relief.root_start) if s_lo < b < s_hi]
    s = np.unique(np.concatenate([s, breaks]))
    omega = base_angle - (s + relief_at(relief, s)) / rb
    flank = np.stack([rb * np.cos(omega) - s * np.sin(omega), rb * np.sin(omega) + s * np.cos(omega)], axis=-1)
    corner_angle = math.atan2(flank[-1, 1], flank[-1, 0])
    centre_line = base_angle - body.base_half_angle
    sweep = (corner_angle - centre_line + math.pi) % (2 * math.pi) - math.pi
    land_angles = corner_angle - np.linspace(0.0, sweep, LAND_POINTS)[1:]
    land = body.tip_radius * np.stack([np.cos(land_angles), np.sin(land_angles)], axis=-1)
    return np.concatenate([flank, land]) + np.asarray(centre)


def _to_polyline(points: np.ndarray, line: np.ndarray) -> float:
    """Smallest distance [m] from the vertices ``points`` to the polyline ``line``.

    Only the vertices that can hold the minimum are searched. A coarse pass over every 50th vertex
    of both gives an upper bound U of it (a distance between two vertices is never below the
    first's distance to the polyline). A vertex whose nearest vertex of ``line`` lies farther than
    U + L (L the longest segment) is farther than U from every segment, since a segment's points lie
    within L / 2 of one of its ends: it is left out, which is what makes the search fast (the k-d
    tree stops early for it), and the minimum is the one over all vertices.
    """
    tree = cKDTree(line)
    upper = float(np.min(cKDTree(line[::50]).query(points[::50])[0]))
    longest = float(np.max(np.hypot(*np.diff(line, axis=0).T)))
    near, idx = tree.query(points, distance_upper_bound=upper + longest)
    keep = np.isfinite(near)
    points, idx = points[keep], idx[keep]
    best = np.full(len(points), np.inf)
    for a_idx in (idx - 1, idx):
        a_idx = np.clip(a_idx, 0, len(line) - 2)
        a, b = line[a_idx], line[a_idx + 1]
        ab = b - a
        t = np.clip(np.einsum("ij,ij->i", points - a, ab) / np.einsum("ij,ij->i", ab, ab), 0.0, 1.0)
        foot = a + t[:, None] * ab
        best = np.minimum(best, np.hypot(*(points - foot).T))
    return float(best.min())


def brute_force_gap(mesh, relief_pinion, relief_gear, action: float, shift_pinion=(0.0, 0.0),
                    shift_gear=(0.0, 0.0)) -> float:
    """Unloaded gap [m] of the tooth pair whose pinion tooth has action angle ``action``, each body
    optionally translated by ``shift_*`` [m] (an eccentric body at that instant)."""
    theta_p, theta_g = _flank_base_angles(mesh, float(action) + mesh.pinion.base_half_angle)
    pinion = profile(mesh.pinion, relief_pinion, theta_p, tuple(np.add((0.0, 0.0), shift_pinion)))
    gear = profile(mesh.gear, relief_gear, theta_g, tuple(np.add((mesh.centre_distance, 0.0), shift_gear)))
    return min(_to_polyline(pinion, gear), _to_polyline(gear, pinion))
