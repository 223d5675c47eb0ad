"""Checks that a gear pair is buildable and conjugate, and warnings for likely unit slips.

Separate from the dataclasses (:mod:`model.pair`) because the checks need the involute geometry
(:mod:`model.geometry`), which itself is built on the dataclasses.
"""

from __future__ import annotations

import math
import re
import warnings

from . import geometry
from .modification import RELIEF_SHAPES, active_start_diameters
from .pair import GearPair, PairError, PlausibilityWarning
from .stiffness import crack_root_half_thickness

__all__ = ["validate_pair", "PLAIN_NAME"]

# A pair's name names its FMU and cache files: a plain file name, no path.
PLAIN_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._+-]{0,79}")


def _warn_implausible(pair: GearPair) -> None:
    """Warn about values that pass the range checks but look like a unit slip (SI units are expected)."""
    if pair.youngs_modulus < 1e9:
        warnings.warn(
            PlausibilityWarning(
                f"youngs_modulus = {pair.youngs_modulus:g} Pa is below 1e9 Pa: in MPa or GPa? "
                "(SI units: steel is about 2.06e11 Pa)"
            ),
            stacklevel=3,
        )
    if pair.face_width > 1.0:
        warnings.warn(
            PlausibilityWarning(f"face_width = {pair.face_width:g} m is above 1 m: in mm? (SI units: metres)"),
            stacklevel=3,
        )
    if pair.module > 0.1:
        warnings.warn(
            PlausibilityWarning(f"module = {pair.module:g} m is above 0.1 m: in mm? (SI units: metres)"), stacklevel=3
        )


def _positive(name: str, value: float) -> None:
    if not value > 0.0:
        raise PairError(f"{name} must be > 0 (got {value})")


def validate_pair(pair: GearPair) -> None:
    """Check that a pair is a buildable, conjugate spur pair; raise :class:`PairError` if not.

    Checks: positive sizes; 0 < nu < 0.5; h = Rf/R_int > 1; no pointed tip; no undercut by the
    generating rack; the mating tip stays above the base circle (no involute interference); and an
    involute contact ratio of at least 1.
    """
    _warn_implausible(pair)
    if not PLAIN_NAME.fullmatch(pair.name):
        raise PairError(
            f"name must be a plain file name of letters, digits and . _ + - (got {pair.name!r}); "
            "it names the pair's FMU and cache files"
        )
    _positive("module", pair.module)
    _positive("face_width", pair.face_width)
    _positive("youngs_modulus", pair.youngs_modulus)
    _positive("density", pair.density)
    if not 0.0 < pair.poisson_ratio < 0.5:
        raise PairError(f"poisson_ratio must be in (0, 0.5) (got {pair.poisson_ratio})")
    if not 0.0 <= pair.tip_clearance <= 0.6:
        raise PairError(f"tip_clearance c* must be in [0, 0.6] (got {pair.tip_clearance})")
    if not 0.0 <= pair.rack_tip_radius <= 0.6:
        raise PairError(f"rack_tip_radius rho* must be in [0, 0.6] (got {pair.rack_tip_radius})")
    if pair.half_backlash < 0.0:
        raise PairError(f"half_backlash b must be >= 0 m (got {pair.half_backlash})")
    if pair.half_backlash > 0.1 * pair.module:
        raise PairError(f"half_backlash b must be <= 0.1 module = {0.1 * pair.module:g} m (got {pair.half_backlash})")
    if not 0.0 <= pair.damping_ratio < 1.0:
        raise PairError(f"damping_ratio zeta must be in [0, 1) (got {pair.damping_ratio})")
    if pair.plane not in ("auto", "strain", "stress"):
        raise PairError(f"plane must be 'auto', 'strain' or 'stress' (got {pair.plane!r})")
    for label, body in (("pinion", pair.pinion), ("gear", pair.gear)):
        if body.teeth < 6 or body.teeth > 1000:
            raise PairError(f"{label}.teeth must be in [6, 1000] (got {body.teeth})")
        if not 0.3 <= body.addendum <= 1.5:
            raise PairError(f"{label}.addendum ha* must be in [0.3, 1.5] (got {body.addendum})")
        _positive(f"{label}.bore_radius", body.bore_radius)
        g = geometry.body_geometry(pair, body)
        h = g.root_radius / body.bore_radius
        if not h > 1.0:
            raise PairError(
                f"{label}.bore_radius must be smaller than the root radius Rf = {g.root_radius:g} m "
                f"(h = Rf/R_int must be > 1, got {h:.4g})"
            )
        if h > 50.0:
            raise PairError(f"{label}.bore_radius too small: h = Rf/R_int must be <= 50 (got {h:.4g})")
        if g.tip_half_angle <= 0.0:
            raise PairError(
                f"{label}: pointed tooth, the tip thickness is {2 * g.tip_half_angle * g.tip_radius:.3g} m; "
                f"reduce {label}.addendum (now {body.addendum}) or increase teeth"
            )
        limit = geometry.undercut_limit(pair)
        if g.pitch_radius * math.sin(pair.pressure_angle) ** 2 < limit - 1e-12:
            zmin = 2 * limit / (pair.module * math.sin(pair.pressure_angle) ** 2)
            raise PairError(
                f"{label}.teeth = {body.teeth} is undercut by the generating rack; "
                f"need at least {math.ceil(zmin - 1e-9)} teeth at this pressure angle"
            )
        if body.fillet_half_angle is not None and not 0.0 < body.fillet_half_angle < math.pi / body.teeth:
            raise PairError(
                f"{label}.fillet_half_angle must be in (0, pi/z = {math.pi / body.teeth:.4g}) rad "
                f"(got {body.fillet_half_angle})"
            )
    mesh = geometry.mesh_geometry(pair)
    if mesh.start_roll_pinion <= 0.0 or mesh.start_roll_gear_end <= 0.0:
        raise PairError(
            "the mating tip reaches below a base circle (involute interference); "
            "reduce the addenda or increase the tooth numbers"
        )
    if mesh.contact_ratio < 1.0:
        raise PairError(
            f"involute contact ratio must be >= 1 for continuous drive (got {mesh.contact_ratio:.4f}); "
            "increase the addenda or the tooth numbers"
        )
    for label, mate in (("pinion", pair.gear), ("gear", pair.pinion)):
        if mate.addendum >= 1.0 + pair.tip_clearance:
            raise PairError(
                f"{'gear' if label == 'pinion' else 'pinion'}.addendum ha* = {mate.addendum} must be below "
                f"1 + tip_clearance = {1.0 + pair.tip_clearance:g}: the mating tip would reach the {label}'s root circle"
            )
    sap = dict(zip(("pinion", "gear"), active_start_diameters(mesh)))
    for label, body, g in (("pinion", pair.pinion, mesh.pinion), ("gear", pair.gear, mesh.gear)):
        _validate_relief(pair, label, body, g, sap[label])
        _validate_deviations(pair, label, body)
        _validate_spall(label, body, g)
        _validate_crack(label, body, g)
    _validate_profile_deviations(pair, mesh)


def profile_lengths(mesh) -> tuple[tuple[float, float], tuple[float, float], float]:
    """((L_p, s_N,p), (L_g, s_N,g), T) [m]: each body's active profile (its roll length, from the
    start of the active profile s_N to the tip) and the line of action T between the base circles."""
    gp, gg = mesh.pinion, mesh.gear
    start = (gp.base_radius * mesh.start_roll_pinion, gg.base_radius * mesh.start_roll_gear_end)
    tips = [math.sqrt(b.tip_radius**2 - b.base_radius**2) for b in (gp, gg)]
    return (
        (tips[0] - start[0], start[0]),
        (tips[1] - start[1], start[1]),
        (gp.base_radius + gg.base_radius) * math.tan(mesh.pressure_angle),
    )


def _validate_profile_deviations(pair: GearPair, mesh) -> None:
    """Profile slope and form deviations: one value or one per tooth, within the second-order contact
    of model.hunting.

    There the deviations bend the gap along the common tangent by D_2 = D'' q^2 - D' q^2 / s per body
    (q = R_b / s), against the flanks' relative curvature kappa = 1/s_p + 1/s_g >= 4 / T. Each body's
    |D_2| is held below 1/T = kappa_min / 4 at the start of the active profile, where q is largest:
    q_N^2 (8 |f_fa| / L^2 + (|f_Ha| + 4 |f_fa|) / (L s_N)) <= 1 / T. At that limit the gap is within
    0.5 % of the exact contact (10 um of form: 0.12 %; measured in tests/test_hunting.py).
    """
    (length_p, start_p), (length_g, start_g), line = profile_lengths(mesh)
    limit = 0.25 * pair.module
    for label, body, g, length, start in (
        ("pinion", pair.pinion, mesh.pinion, length_p, start_p),
        ("gear", pair.gear, mesh.gear, length_g, start_g),
    ):
        for kind in ("slope", "form"):
            value = getattr(body, f"profile_{kind}_deviation")
            if isinstance(value, tuple) and len(value) != body.teeth:
                raise PairError(
                    f"{label}.profile_{kind}_deviation needs one value for every tooth or one per tooth: "
                    f"{body.teeth} (got {len(value)})"
                )
            for i, v in enumerate(body.profile_deviations(kind)):
                if not abs(v) <= limit:
                    raise PairError(
                        f"{label}.profile_{kind}_deviation must be in [-0.25 module, 0.25 module] = "
                        f"[{-limit:g}, {limit:g}] m (got {v} on tooth {i})"
                    )
        q2 = (g.base_radius / start) ** 2
        for i, (slope, form) in enumerate(zip(body.profile_deviations("slope"), body.profile_deviations("form"))):
            if q2 * (8 * abs(form) / length**2 + (abs(slope) + 4 * abs(form)) / (length * start)) > 1.0 / line:
                slope_alone = length * start / (q2 * line)
                form_alone = 1.0 / (q2 * line * (8 / length**2 + 4 / (length * start)))
                raise PairError(
                    f"{label}.profile_slope_deviation and {label}.profile_form_deviation of tooth {i} (f_Ha = {slope:g} m, "
                    f"f_fa = {form:g} m) bend the flank more "
                    f"than the contact model allows (their curvature must stay below a quarter of the flanks' relative "
                    f"curvature): alone, |f_Ha| <= {slope_alone:.3g} m or |f_fa| <= {form_alone:.3g} m"
                )


def _check_tooth_index(name: str, value, teeth: int) -> None:
    """A tooth index: a whole number (not a bool) in [0, z - 1]."""
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < teeth:
        raise PairError(f"{name} must be a tooth index in [0, {teeth - 1}] (got {value!r})")


def _validate_crack(label: str, body, g) -> None:
    """A root crack: a tooth index, a depth whose tip stays short of the centre line, an angle."""
    if body.crack_tooth is None:
        if body.crack_depth != 0.0:
            raise PairError(f"{label}.crack_depth needs {label}.crack_tooth (the tooth with the crack)")
        return
    _check_tooth_index(f"{label}.crack_tooth", body.crack_tooth, body.teeth)
    if not 0.0 < body.crack_angle <= math.pi / 2:
        raise PairError(
            f"{label}.crack_angle nu must be in (0, pi/2] rad, from the tooth's centre line (got {body.crack_angle})"
        )
    limit = crack_root_half_thickness(g) / math.sin(body.crack_angle)
    if not 0.0 < body.crack_depth < limit:
        raise PairError(
            f"{label}.crack_depth q must be in (0, h_c / sin(nu) = {limit:.6g}) m: the crack tip stays "
            f"short of the tooth's centre line (got {body.crack_depth})"
        )


def _validate_spall(label: str, body, g) -> None:
    """A spall: a tooth index and two diameters within the flank."""
    if body.spall_tooth is None:
        if body.spall_diameters:
            raise PairError(f"{label}.spall_diameters needs {label}.spall_tooth (the tooth with the spall)")
        return
    _check_tooth_index(f"{label}.spall_tooth", body.spall_tooth, body.teeth)
    low, tip = 2 * max(g.base_radius, g.root_radius), 2 * g.tip_radius
    d = body.spall_diameters
    if len(d) != 2 or not low <= d[0] < d[1] <= tip:
        raise PairError(
            f"{label}.spall_diameters must be two diameters d_from < d_to in [{low:.6g}, {tip:.6g}] m "
            f"(the flank, from max(base, root) to the tip; got {list(d)})"
        )


def _validate_deviations(pair: GearPair, label: str, body) -> None:
    """Per-tooth flank deviations (one per tooth, each within +-0.25 module) and the runout."""
    e = body.flank_deviations
    if e and len(e) != body.teeth:
        raise PairError(f"{label}.flank_deviations needs one value per tooth: {body.teeth} (got {len(e)})")
    limit = 0.25 * pair.module
    for i, v in enumerate(e):
        if not abs(v) <= limit:
            raise PairError(
                f"{label}.flank_deviations[{i}] must be in [-0.25 module, 0.25 module] = "
                f"[{-limit:g}, {limit:g}] m (got {v})"
            )
    if body.tolerance_class is not None:
        if body.tolerance_class not in range(1, 12):
            raise PairError(
                f"{label}.tolerance_class must be an ISO 1328-1 flank tolerance class in [1, 11] "
                f"(got {body.tolerance_class!r})"
            )
        if e:
            raise PairError(f"{label}: give flank_deviations or tolerance_class, not both")
    if isinstance(body.deviation_seed, bool) or not isinstance(body.deviation_seed, int) or body.deviation_seed < 0:
        raise PairError(f"{label}.deviation_seed must be a whole number >= 0 (got {body.deviation_seed!r})")
    if not 0.0 <= body.runout <= limit:
        raise PairError(f"{label}.runout F_r must be in [0, 0.25 module = {limit:g}] m (got {body.runout})")
    if not math.isfinite(body.runout_phase):
        raise PairError(f"{label}.runout_phase must be a finite angle in rad (got {body.runout_phase})")


def _validate_relief(pair: GearPair, label: str, body, g, sap_diameter: float) -> None:
    """Tip and root relief of one body: amounts, start diameters and shapes (ISO 21771 notation)."""
    limit = 0.25 * pair.module
    db, da = 2 * g.base_radius, 2 * g.tip_radius
    for kind, low, low_name in (("tip", db, "base diameter"), ("root", sap_diameter, "start of active profile")):
        amount = getattr(body, f"{kind}_relief")
        start = getattr(body, f"{kind}_relief_start_diameter")
        shape = getattr(body, f"{kind}_relief_shape")
        if not 0.0 <= amount <= limit:
            raise PairError(f"{label}.{kind}_relief must be in [0, 0.25 module = {limit:g}] m (got {amount})")
        if shape not in RELIEF_SHAPES:
            raise PairError(f"{label}.{kind}_relief_shape must be one of {sorted(RELIEF_SHAPES)} (got {shape!r})")
        if amount > 0.0 and start is None:
            raise PairError(f"{label}.{kind}_relief = {amount:g} m needs {label}.{kind}_relief_start_diameter [m]")
        if start is not None and not low < start < da:
            raise PairError(
                f"{label}.{kind}_relief_start_diameter must be in ({low_name} {low:.6g}, tip diameter {da:.6g}) m "
                f"(got {start:g})"
            )
    if (
        body.tip_relief > 0.0
        and body.root_relief > 0.0
        and body.root_relief_start_diameter > body.tip_relief_start_diameter
    ):
        raise PairError(
            f"{label}.root_relief_start_diameter ({body.root_relief_start_diameter:g} m) must not lie above "
            f"{label}.tip_relief_start_diameter ({body.tip_relief_start_diameter:g} m): the reliefs would overlap"
        )
