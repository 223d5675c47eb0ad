"""Shifted gears at their working centre distance against ISO 21771's closed forms, the paper's own
formulas (bit for bit where x = 0), an independent rack-cutting simulation, and the exact
separation's positioning of the rigid teeth."""

import math
import warnings

import numpy as np
import pytest
from fillet_bruteforce import cut_radius

from model import load_pair, mesh_geometry, mesh_stiffness
from model import geometry as geo
from model.fillet import fillet_curve, least_shift
from model.pair import GeometryWarning, PairError
from model.pairfile import builtin_pairs, pair_from_dict
from model.separation import approach_gap, recess_gap
from model.shift import inv, inv_inverse

FZG = {  # FZG type C exactly as the issue gives it (no backlash: see the built-in file)
    "module": 0.0045,
    "pressure_angle": 20.0,
    "face_width": 0.014,
    "youngs_modulus": 206e9,
    "poisson_ratio": 0.3,
    "density": 7850.0,
    "pinion": {"teeth": 16, "profile_shift": 0.1817, "tip_diameter": 0.08246, "bore_radius": 0.015},
    "gear": {"teeth": 24, "profile_shift": 0.1715, "tip_diameter": 0.11836, "bore_radius": 0.025},
}


def _fzg(**top):
    data = {k: (dict(v) if isinstance(v, dict) else v) for k, v in FZG.items()}
    data.update(top)
    return pair_from_dict(data)


def _epsilon_alpha(pair, a):
    """ISO 21771: eps_a = (sqrt(ra1^2 - rb1^2) + sqrt(ra2^2 - rb2^2) - a sin(alpha_w)) / (pi m cos alpha)."""
    m, alpha = pair.module, pair.pressure_angle
    rb = [m * b.teeth / 2 * math.cos(alpha) for b in (pair.pinion, pair.gear)]
    ra = [b.tip_diameter / 2 for b in (pair.pinion, pair.gear)]
    a0 = m * (pair.pinion.teeth + pair.gear.teeth) / 2
    alpha_w = math.acos(a0 * math.cos(alpha) / a)
    path = math.sqrt(ra[0] ** 2 - rb[0] ** 2) + math.sqrt(ra[1] ** 2 - rb[1] ** 2) - a * math.sin(alpha_w)
    return path / (math.pi * m * math.cos(alpha))


def test_fzg_c_enters_as_written_at_91_5_mm():
    pair = load_pair("fzg-c")
    g = mesh_geometry(pair)
    assert g.centre_distance == 0.0915
    assert g.contact_ratio == pytest.approx(_epsilon_alpha(pair, 0.0915), abs=1e-12)
    assert abs(g.contact_ratio - 1.44) < 0.005  # the FZG C's published 1.44
    # without centre_distance: zero backlash, and inv(alpha_w) = inv(alpha) + 2 tan(alpha) (x1 + x2) / (z1 + z2)
    free = _fzg()
    gw = mesh_geometry(free)
    alpha = math.radians(20.0)
    target = math.tan(alpha) - alpha + 2 * math.tan(alpha) * (0.1817 + 0.1715) / 40
    assert float(inv(gw.pressure_angle)) == pytest.approx(target, abs=1e-15)
    assert abs(gw.pressure_angle - inv_inverse(target)) < 1e-9
    assert gw.contact_ratio == pytest.approx(_epsilon_alpha(free, gw.centre_distance), abs=1e-12)
    assert geo.normal_backlash(free) == pytest.approx(0.0, abs=1e-15)


def test_the_data_as_written_say_why_they_need_a_backlash():
    """a = 91.5 mm is 0.08 um below the zero-backlash distance of the rounded shifts: the error says so."""
    with pytest.raises(PairError, match=r"centre_distance a = 0.0915 m leaves a backlash j_n = -6e-08 m.*thickness_allowance"):
        _fzg(centre_distance=0.0915)
    pair = pair_from_dict({**FZG, "centre_distance": 0.0915, "pinion": {**FZG["pinion"], "thickness_allowance": -20e-6}})
    assert geo.half_backlash(pair) == pytest.approx((20e-6 * math.cos(math.radians(20)) - 6.0e-8) / 2, rel=1e-3)


def _unshifted(name: str) -> bool:
    pair = load_pair(name)
    return not (pair.pinion.profile_shift or pair.gear.profile_shift or pair.centre_distance is not None)


UNSHIFTED = sorted(name for name in builtin_pairs() if _unshifted(name))


def test_the_built_in_pairs_are_unshifted_but_fzg_c():
    assert sorted(builtin_pairs()) == sorted([*UNSHIFTED, "fzg-c"])


@pytest.mark.parametrize("name", UNSHIFTED)
def test_unshifted_pairs_keep_the_paper_geometry_bit_for_bit(name):
    """x = 0 on the standard centre distance: Appendix C's formulas, evaluated here, to the last bit."""
    pair = load_pair(name)
    g = mesh_geometry(pair)
    a, zp = pair.pressure_angle, pair.pinion.teeth
    assert g.pressure_angle == a
    assert g.centre_distance == pair.module * zp / 2.0 + pair.module * pair.gear.teeth / 2.0
    assert g.beta1 == a - math.pi / (2 * zp)
    assert g.beta4 == a + 3 * math.pi / (2 * zp)
    alpha_ap = math.acos(g.pinion.base_radius / (pair.module * zp / 2.0 + pair.pinion.addendum * pair.module))
    assert g.beta3 == alpha_ap - math.pi / (2 * zp) + (math.tan(alpha_ap) - alpha_ap) - (math.tan(a) - a)
    for body, gb in ((pair.pinion, g.pinion), (pair.gear, g.gear)):
        rp = pair.module * body.teeth / 2.0
        assert gb.base_half_angle == math.pi / (2 * body.teeth) + (math.tan(a) - a)
        assert gb.root_radius == rp - (1.0 + pair.tip_clearance) * pair.module
        assert gb.tip_radius == rp + body.addendum * pair.module
    assert geo.half_backlash(pair) == pair.half_backlash


def test_thickness_and_root_of_a_shifted_gear_match_iso_21771():
    pair = load_pair("fzg-c")
    g = mesh_geometry(pair)
    m, alpha = pair.module, pair.pressure_angle
    for body, gb in ((pair.pinion, g.pinion), (pair.gear, g.gear)):
        r = m * body.teeth / 2
        s = 2 * r * (gb.base_half_angle - float(inv(alpha)))  # thickness on the reference circle
        assert s == pytest.approx(m * (math.pi / 2 + 2 * body.profile_shift * math.tan(alpha)), rel=1e-13)
        assert 2 * gb.root_radius == pytest.approx(2 * r - 2 * (1.25 - body.profile_shift) * m, rel=1e-14)
    # on the working pitch circles the two thicknesses fill one working pitch (zero backlash)
    free = _fzg()
    gw = mesh_geometry(free)
    rw = [b.base_radius / math.cos(gw.pressure_angle) for b in (gw.pinion, gw.gear)]
    sw = [2 * r * (b.base_half_angle - float(inv(gw.pressure_angle))) for r, b in zip(rw, (gw.pinion, gw.gear))]
    assert sum(sw) == pytest.approx(2 * math.pi * rw[0] / 16, rel=1e-12)


@pytest.mark.parametrize("delta", [1e-6, 1e-5, 1e-4, 1e-3])
def test_a_larger_centre_distance_opens_2_delta_a_sin_alpha_w(delta):
    """j_n = 2 Delta a sin(alpha_w) to first order; exactly, the integral of 2 sin(alpha_w(a)) da with
    cos(alpha_w(a)) = a_0 cos(alpha) / a (Gauss-Legendre here, independent of model.shift)."""
    free = _fzg()
    a_w = geo.zero_backlash_centre_distance(free)
    alpha_w0 = mesh_geometry(free).pressure_angle
    pair = _fzg(centre_distance=a_w + delta)
    j = geo.normal_backlash(pair)
    assert j == pytest.approx(2 * delta * math.sin(alpha_w0), rel=max(3 * delta / 0.09, 1e-6))
    nodes, weights = np.polynomial.legendre.leggauss(20)
    a = a_w + 0.5 * delta * (nodes + 1)
    exact = np.sum(0.5 * delta * weights * 2 * np.sin(np.arccos(0.09 * math.cos(math.radians(20)) / a)))
    assert j == pytest.approx(exact, rel=1e-9)
    assert geo.half_backlash(pair) == j / 2


def test_half_backlash_given_wins_over_the_geometry():
    a_w = geo.zero_backlash_centre_distance(_fzg())
    pair = _fzg(centre_distance=a_w + 1e-4, half_backlash=3e-6)
    assert geo.half_backlash(pair) == 3e-6
    assert geo.normal_backlash(pair) > 5e-5
    # a file that states none of the three keeps the default 10 um
    assert geo.half_backlash(_fzg()) == 1e-5
    with pytest.raises(PairError, match="too close for the shifts"):
        _fzg(centre_distance=a_w - 1e-3, half_backlash=1e-5)


@pytest.mark.parametrize("name", ["fzg-c", "shifted-B"])
def test_the_rigid_teeth_meet_at_the_working_bounds(name):
    """The exact separation positions both rigid gears from the polar involutes about their own
    centres at the working centre distance: the gear tip touches the pinion flank exactly at beta2
    and the pinion tip leaves the gear flank at beta3, and the gap grows from there."""
    pair = load_pair("fzg-c") if name == "fzg-c" else load_pair(
        "B-1.75", {"pinion.profile_shift": 0.4, "gear.profile_shift": -0.2, "pinion.addendum": 0.9}
    )
    g = mesh_geometry(pair)
    eps = 1e-7
    assert approach_gap(g, g.beta2 - eps) < 1e-12 and approach_gap(g, g.beta2 - 1e-2) > 1e-7
    assert recess_gap(g, g.beta3 + eps) < 1e-12 and recess_gap(g, g.beta3 + 1e-2) > 1e-7
    # the raw gap just before beta2 is second order in the distance: its limit is 0, not a step
    d = np.array([1e-3, 2e-3])
    ratio = approach_gap(g, g.beta2 - d) / d**2
    assert abs(ratio[1] / ratio[0] - 1) < 0.05


@pytest.mark.slow
@pytest.mark.parametrize("teeth, shift", [(16, 0.1817), (24, 0.1715), (12, 0.5), (40, -0.3)])
def test_shifted_fillet_matches_a_rack_cutting_simulation(teeth, shift):
    """The trochoid of model.fillet against the envelope of a sampled rack polygon: within 1 um."""
    m, alpha, h, rho = 0.0045, math.radians(20.0), 1.25, 0.38
    r = m * teeth / 2
    radius, half = fillet_curve(r, teeth, m, alpha, h, rho, shift, points=9)
    worst = 0.0
    for rad, ang in zip(radius[1:-1], half[1:-1]):
        brute = cut_radius(m, teeth, alpha, h, rho, shift, math.pi / teeth - ang)
        worst = max(worst, abs(brute - rad))
    assert worst < 1e-6
    # the fillet ends on the root circle at theta_f and joins the involute on the form circle
    assert radius[0] == pytest.approx(r - (h - shift) * m, rel=1e-12)
    base = r * math.cos(alpha)
    theta_b = math.pi / (2 * teeth) + float(inv(alpha)) + 2 * shift * math.tan(alpha) / teeth
    involute_half = theta_b - float(inv(math.acos(base / radius[-1])))
    assert half[-1] == pytest.approx(involute_half, abs=1e-12)


@pytest.mark.slow
@pytest.mark.parametrize("teeth", [10, 14, 17])
def test_undercut_limit_against_the_closed_form_and_the_cutting(teeth):
    """x_min = h_a0* - z sin^2(alpha) / 2 without tip rounding (ISO 21771, MODEL.md), and the
    simulation: above x_min the rack leaves the involute just above the base circle, below it cuts it."""
    m, alpha, h = 0.003, math.radians(20.0), 1.25
    x_min = least_shift(teeth, alpha, h, 0.0)
    assert x_min == pytest.approx(h - teeth * math.sin(alpha) ** 2 / 2, abs=1e-15)
    base = m * teeth / 2 * math.cos(alpha)
    for x, undercut in ((x_min + 0.03, False), (x_min - 0.03, True)):
        theta_b = math.pi / (2 * teeth) + float(inv(alpha)) + 2 * x * math.tan(alpha) / teeth
        cut = []
        for r_probe in base * np.array([1.0002, 1.001, 1.003]):  # involute points just above the base circle
            ang = theta_b - float(inv(math.acos(base / r_probe)))
            cut.append(r_probe - cut_radius(m, teeth, alpha, h, 0.0, x, math.pi / teeth - ang))
        assert (max(cut) > 1e-7) == undercut, cut


@pytest.mark.parametrize("teeth", [12, 14, 16])
def test_undercut_error_names_the_least_shift(teeth):
    least = least_shift(teeth, math.radians(20), 1.25, 0.38)
    with pytest.raises(PairError, match=rf"least shift that avoids it is x = {least:.4f}"):
        pair_from_dict({**FZG, "pinion": {"teeth": teeth, "bore_radius": 0.01}})
    pair_from_dict({**FZG, "pinion": {"teeth": teeth, "bore_radius": 0.01, "profile_shift": least + 1e-3}})


@pytest.mark.parametrize(
    "change, message",
    [
        ({"pinion": {"teeth": 16, "addendum": 1.0, "tip_diameter": 0.08, "bore_radius": 0.015}}, "give one"),
        ({"pinion": {"teeth": 16, "profile_shift": 0.1817, "tip_diameter": 0.08246}}, r"missing key pinion.bore_radius \(R_int in metres, where the body is held: the radius of the shaft seat"),
        ({"gear": {"teeth": 24, "profile_shift": 0.1715, "tip_diameter": 0.1215, "bore_radius": 0.025}}, "the gear's tip .* would reach the pinion's root circle"),
        ({"pinion": {"teeth": 16, "profile_shift": 0.9, "bore_radius": 0.015}}, r"profile_shift x must be below h_fP\* - rho\*"),
        ({"pinion": {"teeth": 16, "profile_shift": 0.1817, "tip_diameter": 0.08246, "bore_radius": 0.015, "thickness_allowance": 1e-5}}, "thickness_allowance A_s must be in"),
        ({"centre_distance": 0.2}, r"centre_distance a must be in \(r_b1 \+ r_b2"),
        ({"pinion": {"teeth": 16, "profile_shift": 0.1817, "tip_diameter": 0.08246, "bore_radius": 0.015, "root_diameter": 0.05}}, "root_diameter d_f must be in"),
    ],
)
def test_bad_shifted_geometry_is_one_clear_line(change, message):
    with pytest.raises(PairError, match=message):
        pair_from_dict({**FZG, **change})


def test_fillet_interference_is_refused():
    """A long gear tip against a pinion whose fillet reaches high (little shift): the tip would run
    into the fillet below the form circle."""
    with pytest.raises(PairError, match="below the pinion's form circle"):
        pair_from_dict({**FZG, "tip_clearance": 0.35, "pinion": {"teeth": 16, "profile_shift": 0.2, "bore_radius": 0.015},
                        "gear": {"teeth": 100, "addendum": 1.2, "bore_radius": 0.025}})
    pair_from_dict({**FZG, "tip_clearance": 0.35, "pinion": {"teeth": 16, "profile_shift": 0.2, "bore_radius": 0.015},
                    "gear": {"teeth": 100, "addendum": 1.1, "bore_radius": 0.025}})


def test_thin_tip_warns_and_pointed_tip_is_an_error():
    with pytest.warns(GeometryWarning, match="the tip is thin"):
        pair_from_dict({**FZG, "pinion": {"teeth": 16, "profile_shift": 0.8, "bore_radius": 0.015}})
    with pytest.raises(PairError, match="pointed tooth"):
        pair_from_dict({**FZG, "pinion": {"teeth": 16, "profile_shift": 0.8, "addendum": 1.3, "bore_radius": 0.015}})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_pair("fzg-c")


def test_positive_shift_stiffens_the_tooth_and_moves_the_pitch_point():
    """A positive shift thickens the pinion's root: its beam is stiffer (a monotone trend of the
    beam integrals over the thicker section), and alpha_w grows with x1 + x2."""
    base = {"pinion.teeth": 20, "gear.teeth": 40, "pinion.bore_radius": 0.02, "gear.bore_radius": 0.03}
    plain = load_pair("B-1.75", base)
    shifted = load_pair("B-1.75", {**base, "pinion.profile_shift": 0.3, "pinion.addendum": 0.85})
    assert mesh_geometry(shifted).pressure_angle > mesh_geometry(plain).pressure_angle
    from model.stiffness import tooth_compliance

    gp, gs = mesh_geometry(plain).pinion, mesh_geometry(shifted).pinion
    roll = np.linspace(0.25, 0.45, 5)  # the same load points (roll angles, so radii) on both teeth
    cp = tooth_compliance(gp, roll - gp.base_half_angle, 2e11, 0.3, 0.02)
    cs = tooth_compliance(gs, roll - gs.base_half_angle, 2e11, 0.3, 0.02)
    assert np.all(cs < cp)
    assert mesh_stiffness(shifted, 100.0, points=40).mean_stiffness > 0
