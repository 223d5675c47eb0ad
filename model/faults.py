r"""The faults of single teeth and bodies, as the gap or compliance each adds to a tooth pair.

What :mod:`model.hunting` solves over the hunting period: per mesh cycle m and tooth pair offset j
(the pinion tooth (m + j) mod z_p meets the gear tooth (m + j) mod z_g), each function gives what one
kind of fault adds to that pair, for :meth:`model.loadshare.PairModel.share`'s ``extra_gap`` and
``extra_compliance``.

**Run-out.** A body whose teeth are centred e = F_r / 2 off its axis (``GearBody.runout`` F_r, the
ISO 1328-2 radial runout of that eccentricity, and ``runout_phase`` phi, the angle from tooth 0's
centre line to the offset, counted in the direction of rotation) carries all its flanks by the
vector d = e (cos psi, sin psi) in the fixed frame of :mod:`model.separation`. To first order in
e, a rigid translation d moves a flank along its normal at the contact by d . t, with
t = (sin alpha_n, cos alpha_n) the line of action (the pinion flank's outward normal; the gear's is
-t). Every pair's gap therefore grows by the same

    g_e = (d_g - d_p) . t.

Tooth 0's centre line has the angle Theta - theta_b of its flank's base point (Theta as in
:mod:`model.separation`): for the pinion, psi_p = alpha + m 2 pi / z_p - alpha_n + phi_p at mesh
position alpha of cycle m, so d_p . t = e_p sin(theta_p + phi_p) with theta_p = alpha + m 2 pi / z_p
the pinion's rotation; for the gear, turning clockwise, psi_g = Theta_g - theta_bg - phi_g. Both
components of d count: the radial one changes the centre distance (its share of t is sin alpha_n),
the tangential one shifts the flanks along the pitch circle (cos alpha_n), so the STE of one
eccentric body swings by e = F_r / 2 once per revolution, not by F_r sin alpha_n, the radial part
alone. Neglected: the second order, e^2 over the radii of curvature (1e-9 m for 20 um on B-1.37),
which also holds the line of action and the contact ratio where they were.

**A spall.** A pit on one tooth's drive flank (``GearBody.spall_tooth``, between the diameters
``spall_diameters``) carries no load: while that tooth's contact lies in it, its pair's gap is
infinite. The contact is where the unloaded pair touches (:meth:`PairModel.contact_rolls`): where
the unmodified flanks meet (the conjugate point on the theoretical path, in the extended zones the
mating tip corner on the flank or the body's own tip corner), or on a relieved pair the closest
points of the modified profiles. A spall over the whole flank is the tooth missing.

**Profile slope and form deviations.** ``GearBody.profile_slope_deviation`` f_Ha and
``profile_form_deviation`` f_fa (ISO 1328-1), one value for all teeth or one per tooth, remove
material along the active profile, from its start s_N (the start of the active profile) to the
tip s_a, L = s_a - s_N, u = (s - s_N) / L - 1/2 in [-1/2, 1/2]:

    D(s) = f_Ha u + f_fa (4 u^2 - 1/3),

a line of end-to-end rise f_Ha and a parabola of range f_fa, both of zero mean over u (a mean
would be a pitch deviation, which ``flank_deviations`` carries) and orthogonal to each other. s is
the roll length of the measured point, as a profile trace and a relief (:mod:`model.modification`)
count it, and D continues beyond the ends.

Their gap is taken to second order in the deviation's slope, where the involutes touch (on the
theoretical path; for steep reliefs the conjugate point alone is microns off, see
:mod:`model.flank_contact`). Near the conjugate point (rolls s_p, s_g) let sigma be the distance
along the common tangent, towards the pinion's tip. The unmodified flanks part as
kappa sigma^2 / 2 with the relative curvature kappa = 1/s_p + 1/s_g (an involute's radius of
curvature is its roll length). Along a flank, the arc length is s^2 / (2 R_b), so
ds/dsigma = q = R_b / s (the gear's roll falls as sigma grows) and d^2 s / dsigma^2 = -q^2 / s.
Removing D(s) along the normal moves a point of roll s to roll s - D, so the material removed at
the unmodified parameter s is d = D - D' D to second order. The gap along the tangent is then

    g(sigma) = d_0 + D_1 sigma + (kappa + D_2) sigma^2 / 2,
    d_0 = d_p + d_g,
    D_1 = D_p' q_p - D_g' q_g,
    D_2 = D_p'' q_p^2 - D_p' q_p^2 / s_p + D_g'' q_g^2 - D_g' q_g^2 / s_g,

and the pair closes at its minimum, sigma* = -D_1 / (kappa + D_2), held on the flanks (the
touching point cannot pass a tip): g = d_0 - D_1^2 / (2 (kappa + D_2)). The first-order gap d_0
alone overstates 10 um of slope on B-1.37 by up to 48 nm near the start of the active profile,
where q_p is largest, and 10 um of form by 0.75 um; the second-order gap agrees with the exact
contact of the same flank written as a relief (:mod:`model.flank_contact`) to 0.1 nm and 12 nm
(0.12 %) respectively (tests/test_hunting.py). :mod:`model.validation` keeps kappa + D_2 above
kappa / 2. Elsewhere the gap is d_0 at the two points where the unloaded pair touches
(:meth:`PairModel.contact_rolls`): in the extended zones a tip corner, which has no tangent to
tilt; on a relieved stretch the closest points of the modified profiles, which a steep relief
moves by up to a millimetre from the conjugate point (taking D there instead was 0.39 um off for
10 um of slope under 20 um of tip relief), and whose relief slope, tens of times the deviation's,
leaves the deviation's own shift of the contact a higher order.

**A root crack.** A cracked tooth (``GearBody.crack_tooth``, ``crack_depth`` q, ``crack_angle``
nu) has the beam compliance of :func:`model.stiffness.cracked_tooth_compliance` (Chen and Shao
2011) instead of the whole tooth's: each pair it belongs to gains the difference on its own
compliance C_jj, at that pair's load point; the fillet foundation and its coupling stay. Where the
cracked tooth meshes alone, the stiffness obeys 1/K_m = 1/K_m,whole + Delta C exactly.
"""

from __future__ import annotations

import math

import numpy as np

from .loadshare import PairModel
from .modification import relief_breaks, roll_length
from .separation import _flank_base_angles
from .stiffness import cracked_tooth_compliance, tooth_compliance

__all__ = ["runout_gap", "spalled", "profile_gap", "crack_compliance"]


def runout_gap(model: PairModel, alpha, cycles: int) -> np.ndarray:
    """g_e [m] of the module docstring: the gap every tooth pair gains from both bodies' run-out,
    at mesh positions ``alpha`` [rad] of mesh cycles 0 .. cycles - 1, shape (cycles, len(alpha))."""
    mesh, pair = model.mesh, model.pair
    gp = mesh.pinion
    action = np.asarray(alpha, dtype=float)[None, :] + np.arange(cycles)[:, None] * 2 * math.pi / gp.teeth
    theta_p, theta_g = _flank_base_angles(mesh, action + gp.base_half_angle)  # of pinion and gear tooth 0
    an = mesh.pressure_angle
    t = (math.sin(an), math.cos(an))

    def along_t(body, centre_line, turning):
        """d . t of one body; ``turning`` +1 counter-clockwise (the pinion), -1 clockwise (the gear)."""
        psi = centre_line + turning * body.runout_phase
        return 0.5 * body.runout * (np.cos(psi) * t[0] + np.sin(psi) * t[1])

    return along_t(pair.gear, theta_g - mesh.gear.base_half_angle, -1.0) - along_t(
        pair.pinion, theta_p - gp.base_half_angle, 1.0
    )


def spalled(model: PairModel, alpha, cycles: int, offsets) -> np.ndarray:
    """(cycles, len(alpha), len(offsets)): True where the pair of that offset touches a spall."""
    pair = model.pair
    alpha = np.asarray(alpha, dtype=float)
    off = np.asarray(offsets)
    m = np.arange(cycles)[:, None, None]
    rolls = model.contact_rolls(alpha[:, None] - off * model.pitch)  # (points, n) each
    out = np.zeros((cycles, alpha.size, off.size), dtype=bool)
    for body, geometry, roll in zip((pair.pinion, pair.gear), (model.mesh.pinion, model.mesh.gear), rolls):
        if body.spall_tooth is not None:
            tooth = (m + off) % body.teeth == body.spall_tooth
            s_from, s_to = (roll_length(geometry.base_radius, d / 2) for d in body.spall_diameters)
            out |= tooth & (roll >= s_from) & (roll <= s_to)
    return out


def profile_gap(model: PairModel, alpha, cycles: int, offsets) -> np.ndarray | None:
    """(cycles, len(alpha), len(offsets)) [m]: the gap the profile slope and form deviations add to
    each pair, to second order on the theoretical path (module docstring); ``None`` when no body has any."""
    pair, mesh = model.pair, model.mesh
    bodies = ((pair.pinion, mesh.pinion, mesh.start_roll_pinion), (pair.gear, mesh.gear, mesh.start_roll_gear_end))
    if not any(any(b.profile_deviations("slope")) or any(b.profile_deviations("form")) for b, _, _ in bodies):
        return None
    off = np.asarray(offsets)
    m = np.arange(cycles)[:, None, None]
    action = np.asarray(alpha, dtype=float)[:, None] - off * model.pitch
    rolls = model.contact_rolls(action)  # (points, n) each
    lo, hi = mesh.pinion_tooth_range
    # the tangent model of two smooth touching flanks: on the theoretical path, not on a relief's corner
    on_path = (action >= lo) & (action <= hi)
    for relief, roll in zip((model.relief_pinion, model.relief_gear), rolls):
        for corner in relief_breaks(relief):
            on_path &= roll != corner
    parts = []
    for (body, geometry, start_roll), roll in zip(bodies, rolls):
        s_start = geometry.base_radius * start_roll
        s_tip = roll_length(geometry.base_radius, geometry.tip_radius)
        length = s_tip - s_start
        u = (roll - s_start) / length - 0.5
        tooth = (m + off) % body.teeth
        slope = np.asarray(body.profile_deviations("slope"))[tooth]
        form = np.asarray(body.profile_deviations("form"))[tooth]
        value = slope * u + form * (4.0 * u * u - 1.0 / 3.0)  # D
        first = (slope + 8.0 * form * u) / length  # D' = dD/ds
        second = 8.0 * form / length**2  # D''
        # the tangent model holds where the involutes touch; elsewhere (a tip corner, maybe below the
        # base circle) any finite roll keeps its arithmetic quiet, and d0 is taken instead
        touch_roll = np.where(on_path & (roll > 0.0), roll, s_tip)
        parts.append((touch_roll, s_tip, geometry.base_radius / touch_roll, value - first * value, first, second))
    (s_p, tip_p, q_p, d_p, d1_p, d2_p), (s_g, tip_g, q_g, d_g, d1_g, d2_g) = parts
    d0 = d_p + d_g
    kappa = 1.0 / s_p + 1.0 / s_g
    slope_sum = d1_p * q_p - d1_g * q_g  # D_1
    bend = d2_p * q_p**2 - d1_p * q_p**2 / s_p + d2_g * q_g**2 - d1_g * q_g**2 / s_g  # D_2
    curvature = kappa + bend
    sigma = np.clip(-slope_sum / curvature, -(tip_g - s_g) / q_g, (tip_p - s_p) / q_p)
    touching = d0 + slope_sum * sigma + 0.5 * curvature * sigma**2
    return np.where(on_path, touching, d0)


def crack_compliance(model: PairModel, alpha, cycles: int, offsets) -> np.ndarray | None:
    """(cycles, len(alpha), len(offsets)) [m/N]: the compliance a cracked tooth adds to its pair
    (cracked minus whole beam, at the pair's load point), 0 elsewhere; ``None`` without a crack."""
    pair, mesh = model.pair, model.mesh
    if pair.pinion.crack_tooth is None and pair.gear.crack_tooth is None:
        return None
    off = np.asarray(offsets)
    m = np.arange(cycles)[:, None, None]
    action = np.asarray(alpha, dtype=float)[:, None] - off * model.pitch
    (a_p, _), (a_g, _) = model._points(action)
    out = np.zeros((cycles, action.shape[0], off.size))
    args = (pair.youngs_modulus, pair.poisson_ratio, pair.face_width)
    for body, geometry, load_point in ((pair.pinion, mesh.pinion, a_p), (pair.gear, mesh.gear, a_g)):
        if body.crack_tooth is not None:
            extra = cracked_tooth_compliance(
                geometry, load_point, *args, body.crack_depth, body.crack_angle
            ) - tooth_compliance(geometry, load_point, *args)
            out = out + np.where((m + off) % body.teeth == body.crack_tooth, extra, 0.0)
    return out
