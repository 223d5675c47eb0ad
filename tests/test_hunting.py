"""Tooth-by-tooth flank deviations over the hunting period (model.hunting).

* Without deviations, the hunting period is the one-cycle solution in every cycle (that path
  precomputes the contact interval; this one leaves every tooth free: independent routes).
* The same deviation on every tooth shifts the STE by exactly that value and changes no stiffness.
* A deviation on one pinion tooth: where that tooth carries the load alone the STE rises by
  exactly the deviation (its spring carries the same load), elsewhere in the revolution nothing
  changes but where the tooth shares the load; the spectrum shows every shaft order and the
  sidebands around the mesh order.
* Run-out: the first-order gap it adds is what translating the sampled profiles of
  tests/flank_bruteforce.py by the eccentricity gives (to its second order, 1e-9 m); the STE of
  one eccentric body swings by F_r / 2 once per revolution and no stiffness changes.
* A spall over the whole flank is that tooth missing (a 0.75 mm deviation: another route); a spall
  over part of it is, position by position, the missing tooth or the ideal one, for as many
  positions as its roll length spans.
* A root crack (Chen and Shao 2011): where its tooth meshes alone, 1/K_m grows by exactly the
  compliance difference of an independent Cartesian integration of the cited model.
* Profile slope and form deviations: their second-order gap against the exact contact of
  model.flank_contact for the same flanks written as reliefs, on either body.
* The pair file takes the deviations, checked on loading; the FMU refuses them for now.
"""

import math

import numpy as np
import pytest
from beam_reference import cartesian_compliance
from flank_bruteforce import brute_force_gap

from gear_fmu.export.build import fmu_tables
from model import ModelOptions, PairError, build_model, load_pair, mesh_stiffness
from model.hunting import hunting_cycles, hunting_period, profile_gap, runout_gap
from model.separation import _flank_base_angles, contact_radii
from model.stiffness import crack_root_half_thickness

Z = 50  # B-1.37: 50/50, a hunting period of 50 mesh cycles (one revolution)


@pytest.fixture(scope="module")
def nominal():
    return hunting_period(load_pair("B-1.37"), 170.0)


def test_hunting_cycles():
    assert hunting_cycles(50, 50) == 50 and hunting_cycles(25, 50) == 50 and hunting_cycles(40, 60) == 120
    assert hunting_cycles(17, 23) == 17 * 23


def test_without_deviations_every_cycle_is_the_one_cycle_solution(nominal):
    one = mesh_stiffness(load_pair("B-1.37"), 170.0)
    assert nominal.cycles == Z and nominal.static_transmission_error.shape == (Z, 100)
    assert np.max(np.abs(nominal.static_transmission_error - one.approach)) < 1e-18
    assert np.max(np.abs(nominal.mesh_stiffness / one.mesh_stiffness - 1)) < 1e-12
    assert np.max(np.abs(nominal.unloaded_transmission_error - one.unloaded_transmission_error)) < 1e-18


def test_the_same_deviation_on_every_tooth_shifts_the_ste_and_changes_no_stiffness(nominal):
    shifted = hunting_period(load_pair("B-1.37", {"pinion.flank_deviations": [3e-6] * Z}), 170.0)
    assert np.max(np.abs(shifted.static_transmission_error - nominal.static_transmission_error - 3e-6)) < 1e-17
    assert np.max(np.abs(shifted.mesh_stiffness / nominal.mesh_stiffness - 1)) < 1e-12


def test_a_deviation_on_one_tooth(nominal):
    deviation = 5e-6
    e = [0.0] * Z
    e[7] = deviation
    res = hunting_period(load_pair("B-1.37", {"pinion.flank_deviations": e}), 170.0)
    shift = res.static_transmission_error - nominal.static_transmission_error
    touched = np.nonzero(np.abs(shift).max(axis=1) > 1e-15)[0]
    assert set(touched) == {6, 7}  # the cycles in which pinion tooth 7 meshes (offsets 1 and 0)
    # where tooth 7 carries the load alone (cycle 7, offset 0: the paper's pair 1 alone), its approach
    # rises by the deviation exactly
    pair1_alone = mesh_stiffness(load_pair("B-1.37"), 170.0).share_of(0) == 1.0
    alone = pair1_alone & (res.pairs_in_contact[7] == 1)
    assert alone.sum() > 10
    assert np.allclose(shift[7][alone], deviation, rtol=1e-12, atol=0)
    assert np.all(shift[7] >= -1e-18) and np.all(shift[7] <= deviation * (1 + 1e-12))  # never beyond it
    orders, amplitude = res.spectrum()
    mesh = amplitude[Z]
    assert np.all(amplitude[1:6] > 0.05 * mesh / Z)  # every shaft order is excited (an impulse per revolution)
    assert amplitude[Z - 1] > 1e-4 * mesh and amplitude[Z + 1] > 1e-4 * mesh  # sidebands of the mesh order
    _, plain = nominal.spectrum()
    assert np.all(plain[1:Z] < 1e-12 * plain[Z])  # ideal teeth: the mesh order and its multiples alone


def test_the_pair_file_checks_the_deviations():
    with pytest.raises(PairError, match="pinion.flank_deviations needs one value per tooth: 50"):
        load_pair("B-1.37", {"pinion.flank_deviations": [1e-6, 2e-6]})
    with pytest.raises(PairError, match=r"gear.flank_deviations\[3\] must be in \[-0.25 module"):
        load_pair("B-1.37", {"gear.flank_deviations": [0.0, 0.0, 0.0, 1.0] + [0.0] * 46})
    with pytest.raises(PairError, match=r"flank_deviations\[0\] must be a number"):
        load_pair("B-1.37", {"pinion.flank_deviations": ["x"] + [0.0] * 49})


@pytest.mark.parametrize("body, phase", [("pinion", 3.8), ("gear", 1.8)])
@pytest.mark.parametrize("relief", [{}, {"tip_relief": 12e-6, "tip_relief_start_diameter": 0.1525}], ids=["ideal", "relieved"])
def test_runout_moves_the_flanks_as_the_translated_profiles(body, phase, relief):
    """The teeth of an eccentric body stand e = F_r / 2 off its axis, in the direction ``phase`` from
    tooth 0's centre line (counted in the direction of rotation). Translating both sampled profiles
    by that vector opens the pair's gap by the model's g_e: to 1e-9 m where the involutes touch (the
    second order, e^2 / rho), to 1 % where a relief makes the contact normal tilt from the line of
    action (the first order only takes the line of action). The phases open the gap, so the brute
    force never sees the profiles overlap."""
    runout = 20e-6
    pair = load_pair("B-1.37", {**relief, f"{body}.runout": runout, f"{body}.runout_phase": phase})
    model = build_model(pair)
    mg = model.mesh
    a = np.linspace(mg.beta2, mg.beta3, 6)
    g_e = runout_gap(model, a, 1)[0]
    for x, expected in zip(a, g_e):
        theta_p, theta_g = _flank_base_angles(mg, x + mg.pinion.base_half_angle)
        centre_line = theta_p - mg.pinion.base_half_angle if body == "pinion" else theta_g - mg.gear.base_half_angle
        psi = centre_line + phase if body == "pinion" else centre_line - phase  # the pinion turns +, the gear -
        shift = (0.5 * runout * math.cos(psi), 0.5 * runout * math.sin(psi))
        moved = {"shift_pinion": shift} if body == "pinion" else {"shift_gear": shift}
        before = brute_force_gap(mg, model.relief_pinion, model.relief_gear, x)
        after = brute_force_gap(mg, model.relief_pinion, model.relief_gear, x, **moved)
        assert expected > 0.4 * runout
        tolerance = 1e-9 if before < 1e-9 else 0.01 * expected
        assert abs((after - before) - expected) < tolerance


def test_runout_swings_the_ste_by_half_the_runout_once_per_revolution(nominal):
    runout, phase = 20e-6, 0.6
    res = hunting_period(load_pair("B-1.37", {"pinion.runout": runout, "pinion.runout_phase": phase}), 170.0)
    shift = res.static_transmission_error - nominal.static_transmission_error
    theta_p = res.gear_angle - 2 * math.pi / Z / res.mesh_position.size + res.mesh_position[0]  # z_p = z_g
    assert np.allclose(shift, -0.5 * runout * np.sin(theta_p + phase), rtol=0, atol=1e-12)
    assert np.allclose(res.mesh_stiffness, nominal.mesh_stiffness, rtol=1e-9)
    orders, amplitude = res.spectrum()
    assert amplitude[1] == pytest.approx(0.5 * runout, rel=1e-6)  # F_r / 2, not F_r sin(alpha)


def test_the_pair_file_checks_the_runout():
    with pytest.raises(PairError, match=r"pinion.runout F_r must be in \[0, 0.25 module = 0.00075\] m"):
        load_pair("B-1.37", {"pinion.runout": -1e-6})
    with pytest.raises(PairError, match="gear.runout_phase must be finite"):
        load_pair("B-1.37", {"gear.runout": 1e-5, "gear.runout_phase": float("inf")})
    assert fmu_tables(load_pair("B-1.37", {"gear.runout": 1e-5}), torques=2)["hunting"]["cycles"] == 50  # the FMU over the hunting period


def test_a_spall_over_the_whole_flank_is_the_tooth_missing(nominal):
    g = build_model(load_pair("B-1.37")).mesh.pinion
    whole = [2 * max(g.base_radius, g.root_radius), 2 * g.tip_radius]
    spall = hunting_period(load_pair("B-1.37", {"pinion.spall_tooth": 7, "pinion.spall_diameters": whole}), 170.0)
    missing = hunting_period(load_pair("B-1.37", {"pinion.flank_deviations": [0.0] * 7 + [0.75e-3] + [0.0] * 42}), 170.0)
    assert np.allclose(spall.static_transmission_error, missing.static_transmission_error, rtol=1e-12, atol=0)
    assert np.allclose(spall.mesh_stiffness, missing.mesh_stiffness, rtol=1e-12)
    assert spall.ste_peak_to_peak > 10 * nominal.ste_peak_to_peak  # the mesh loses a tooth


def test_a_partial_spall_unloads_its_tooth_over_the_roll_length_it_spans(nominal):
    d_from, d_to = 0.1495, 0.1510
    spall = hunting_period(load_pair("B-1.37", {"pinion.spall_tooth": 7, "pinion.spall_diameters": [d_from, d_to]}), 170.0)
    missing = hunting_period(load_pair("B-1.37", {"pinion.flank_deviations": [0.0] * 7 + [0.75e-3] + [0.0] * 42}), 170.0)
    as_nominal = np.isclose(spall.static_transmission_error, nominal.static_transmission_error, rtol=1e-12, atol=0)
    as_missing = np.isclose(spall.static_transmission_error, missing.static_transmission_error, rtol=1e-12, atol=0)
    assert np.all(as_nominal | as_missing)
    rb = build_model(load_pair("B-1.37")).mesh.pinion.base_radius
    span = (math.sqrt((d_to / 2) ** 2 - rb ** 2) - math.sqrt((d_from / 2) ** 2 - rb ** 2)) / rb  # action angle [rad]
    spacing = 2 * math.pi / Z / spall.mesh_position.size
    assert abs(np.sum(as_missing & ~as_nominal) - span / spacing) <= 1.0
    _, amplitude = spall.spectrum()
    assert np.all(amplitude[1:5] > 1e-8) and amplitude[49] > 1e-4 * amplitude[50]  # shaft orders and sidebands


def test_the_pair_file_checks_the_spall():
    with pytest.raises(PairError, match=r"pinion.spall_tooth must be a tooth index in \[0, 49\]"):
        load_pair("B-1.37", {"pinion.spall_tooth": 50, "pinion.spall_diameters": [0.1495, 0.151]})
    with pytest.raises(PairError, match="gear.spall_diameters must be two diameters d_from < d_to"):
        load_pair("B-1.37", {"gear.spall_tooth": 3, "gear.spall_diameters": [0.151, 0.1495]})
    with pytest.raises(PairError, match="pinion.spall_diameters needs pinion.spall_tooth"):
        load_pair("B-1.37", {"pinion.spall_diameters": [0.1495, 0.151]})
    assert fmu_tables(load_pair("B-1.37", {"pinion.spall_tooth": 3, "pinion.spall_diameters": [0.1495, 0.151]}), torques=2)["hunting"]["cycles"] == 50  # the FMU over the hunting period


@pytest.mark.parametrize("fraction", [0.3, 0.8])
def test_a_root_crack_softens_its_tooth_in_single_contact_as_chen_and_shao_predict(fraction):
    """reducer-25-50 (the pinion's root lies below its base circle, so the beams of model.stiffness
    and of the Cartesian reference are clamped at the same place): where the cracked pinion tooth
    carries the load alone, 1/K_m grows by exactly the cracked minus the whole beam compliance of
    the reference (tests/beam_reference.py, the cited model integrated independently); cycles in
    which the tooth does not mesh do not change, and the crack adds shaft orders and mesh sidebands."""
    pair = load_pair("reducer-25-50")
    zp, zg = pair.pinion.teeth, pair.gear.teeth
    tooth, nu = 3, math.radians(45.0)
    g = build_model(pair).mesh.pinion
    h_c = crack_root_half_thickness(g)
    depth = fraction * h_c / math.sin(nu)
    torque = 50.0
    whole = hunting_period(pair, torque)
    cracked = hunting_period(load_pair("reducer-25-50", {"pinion.crack_tooth": tooth, "pinion.crack_depth": depth,
                                                         "pinion.crack_angle": nu}), torque)
    one = mesh_stiffness(pair, torque)
    args = (pair.youngs_modulus, pair.poisson_ratio, pair.face_width)
    for cycle in (tooth, tooth + zp):  # the cracked tooth has offset 0 in these cycles of the period
        alone = (one.share_of(0) > 1 - 1e-12) & (cracked.pairs_in_contact[cycle] == 1)
        assert alone.sum() >= 5
        reference = np.array([cartesian_compliance(g, a, *args, crack_tip=h_c - depth * math.sin(nu))
                              - cartesian_compliance(g, a, *args) for a in whole.mesh_position[alone]])
        gained = 1 / cracked.mesh_stiffness[cycle, alone] - 1 / whole.mesh_stiffness[cycle, alone]
        np.testing.assert_allclose(gained, reference, rtol=1e-6)
    meshing = {(tooth - j) % zp + k * zp for j in range(-3, 4) for k in range(zg // zp)}
    others = sorted(set(range(whole.cycles)) - meshing)
    np.testing.assert_array_equal(cracked.mesh_stiffness[others], whole.mesh_stiffness[others])
    _, amplitude = cracked.spectrum()
    _, plain = whole.spectrum()
    # once per pinion turn, twice per gear turn: the even gear orders only
    assert np.all(amplitude[[2, 4]] > 1e-9) and np.all(plain[[2, 4]] < 1e-18) and np.all(amplitude[[1, 3]] < 1e-18)
    assert amplitude[zg - 2] > 1e-4 * amplitude[zg] and amplitude[zg + 2] > 1e-4 * amplitude[zg]


def test_the_pair_file_checks_the_crack():
    with pytest.raises(PairError, match=r"pinion.crack_tooth must be a tooth index in \[0, 49\]"):
        load_pair("B-1.37", {"pinion.crack_tooth": 50, "pinion.crack_depth": 1e-3})
    with pytest.raises(PairError, match="pinion.crack_depth needs pinion.crack_tooth"):
        load_pair("B-1.37", {"pinion.crack_depth": 1e-3})
    with pytest.raises(PairError, match=r"gear.crack_depth q must be in \(0, h_c / sin\(nu\) = 0.0045572\) m"):
        load_pair("B-1.37", {"gear.crack_tooth": 1, "gear.crack_depth": 5e-3})
    with pytest.raises(PairError, match=r"gear.crack_angle nu must be in \(0, pi/2\] rad"):
        load_pair("B-1.37", {"gear.crack_tooth": 1, "gear.crack_depth": 1e-3, "gear.crack_angle": 2.0})
    assert fmu_tables(load_pair("B-1.37", {"pinion.crack_tooth": 3, "pinion.crack_depth": 1e-3}), torques=2)["hunting"]["cycles"] == 50  # the FMU over the hunting period


def _as_relief(body: str, kind: str, amount: float, mesh):
    """The same flank as a profile deviation of ``kind`` and as reliefs of model.flank_contact (exact
    contact): slope f = a linear tip relief f from the start of the active profile, less f/2; form f =
    parabolic tip and root reliefs f from the middle of the active profile, less f/3."""
    geometry = getattr(mesh, body)
    start = geometry.base_radius * (mesh.start_roll_pinion if body == "pinion" else mesh.start_roll_gear_end)
    tip = math.sqrt(geometry.tip_radius**2 - geometry.base_radius**2)
    diameter = lambda s: 2 * math.hypot(geometry.base_radius, s)  # noqa: E731
    if kind == "slope":
        return {f"{body}.tip_relief": amount, f"{body}.tip_relief_start_diameter": diameter(start) * (1 + 1e-9)}, amount / 2, (start, tip)
    middle = diameter(0.5 * (start + tip))
    return ({f"{body}.tip_relief": amount, f"{body}.tip_relief_start_diameter": middle, f"{body}.tip_relief_shape": "parabolic",
             f"{body}.root_relief": amount, f"{body}.root_relief_start_diameter": middle, f"{body}.root_relief_shape": "parabolic"},
            amount / 3, (start, tip))


@pytest.mark.parametrize("body, kind, tolerance", [("pinion", "slope", 2e-10), ("gear", "slope", 2e-10),
                                                   ("pinion", "form", 1.5e-8), ("gear", "form", 1.5e-8)])
def test_profile_deviations_close_as_the_exact_contact_of_the_same_flank(body, kind, tolerance):
    """On the theoretical path the second-order gap of model.hunting against the exact minimum
    distance of model.flank_contact for the same flank written as reliefs (10 um). The constant the
    relief adds is removed along the normal too, and so shifts the roll by it: it contributes
    K (1 - D'(s)) at the contact, K = f/2 or f/3. The first-order gap alone is 48 nm (slope) and
    0.75 um (form) off: both tolerances would fail it."""
    amount = 10e-6
    plain = build_model(load_pair("B-1.37"), ModelOptions(etc=False))
    mesh = plain.mesh
    relief, constant, (start, tip) = _as_relief(body, kind, amount, mesh)
    exact = build_model(load_pair("B-1.37", relief), ModelOptions(etc=False))
    deviated = build_model(load_pair("B-1.37", {f"{body}.profile_{kind}_deviation": amount}), ModelOptions(etc=False))
    a = np.linspace(*mesh.pinion_tooth_range, 41)
    radius = contact_radii(mesh, a)[0 if body == "pinion" else 1]
    u = (np.sqrt(radius**2 - getattr(mesh, body).base_radius ** 2) - start) / (tip - start) - 0.5
    slope = (amount if kind == "slope" else 8 * amount * u) / (tip - start)  # D'(s)
    ours = profile_gap(deviated, a, 1, (0,))[0, :, 0] + constant * (1 - slope)
    assert np.max(np.abs(ours - exact.tooth_gap(a))) < tolerance
    first_order = (amount * u if kind == "slope" else amount * (4 * u * u - 1 / 3)) + constant
    assert np.max(np.abs(first_order - exact.tooth_gap(a))) > 3 * tolerance


def test_a_profile_slope_deviation_on_one_tooth_touches_only_its_cycles(nominal):
    slope = [0.0] * Z
    slope[7] = 8e-6
    res = hunting_period(load_pair("B-1.37", {"pinion.profile_slope_deviation": slope}), 170.0)
    changed = np.nonzero(np.any(res.static_transmission_error != nominal.static_transmission_error, axis=1))[0]
    assert set(changed) <= {5, 6, 7, 8} and {6, 7} <= set(changed)
    assert np.max(np.abs(res.static_transmission_error - nominal.static_transmission_error)) > 1e-6
    _, amplitude = res.spectrum()
    assert np.all(amplitude[1:5] > 1e-9) and amplitude[49] > 1e-4 * amplitude[50]


def test_the_pair_file_checks_the_profile_deviations():
    with pytest.raises(PairError, match="pinion.profile_slope_deviation needs one value for every tooth or one per tooth: 50"):
        load_pair("B-1.37", {"pinion.profile_slope_deviation": [1e-6] * 3})
    with pytest.raises(PairError, match=r"pinion.profile_slope_deviation and pinion.profile_form_deviation of tooth 0 .* "
                                        r"alone, \|f_Ha\| <= 0.000358 m or \|f_fa\| <= 2.11e-05 m"):
        load_pair("B-1.37", {"pinion.profile_form_deviation": 30e-6})
    load_pair("B-1.37", {"pinion.profile_form_deviation": 20e-6, "gear.profile_slope_deviation": -3e-4})
    assert fmu_tables(load_pair("B-1.37", {"pinion.profile_form_deviation": 5e-6}), torques=2)["hunting"]["cycles"] == 50  # the FMU over the hunting period


@pytest.mark.slow
def test_a_profile_deviation_under_a_relief_is_taken_where_the_relieved_flanks_touch():
    """10 um of pinion slope under 20 um of linear pinion tip relief from d = 153.0 mm: the gap the
    deviation adds, against the brute force of tests/flank_bruteforce.py with both modifications in
    one sampled profile (the deviation plus f/2 there, so that nothing is added beyond the involute;
    turning a flank back by f/2 more shifts its roll by f/2, which moves D by D' f/2 = 4 nm). Where
    the relief acts, the conjugate point is up to a millimetre from where the flanks touch: taking D
    there was 0.39 um off; taken at the touching point it is within 1.5 % of the deviation."""
    import flank_bruteforce

    amount = 10e-6
    relief = {"pinion.tip_relief": 20e-6, "pinion.tip_relief_start_diameter": 0.1530}
    relieved = build_model(load_pair("B-1.37", relief), ModelOptions(etc=False))
    deviated = build_model(load_pair("B-1.37", {**relief, "pinion.profile_slope_deviation": amount}),
                           ModelOptions(etc=False))
    mesh = relieved.mesh
    g = mesh.pinion
    start = g.base_radius * mesh.start_roll_pinion
    length = math.sqrt(g.tip_radius**2 - g.base_radius**2) - start
    plain = flank_bruteforce.relief_at

    def with_deviation(r, s):
        extra = amount * ((np.asarray(s) - start) / length - 0.5) + amount / 2 if r is relieved.relief_pinion else 0.0
        return plain(r, s) + extra

    lo, hi = mesh.pinion_tooth_range
    a = np.concatenate([np.linspace(lo, hi, 7)[1:-1], np.linspace(0.376, hi, 5)])
    ours = profile_gap(deviated, a, 1, (0,))[0, :, 0]
    try:
        flank_bruteforce.relief_at = with_deviation
        both = np.array([flank_bruteforce.brute_force_gap(mesh, relieved.relief_pinion, relieved.relief_gear, x) for x in a])
    finally:
        flank_bruteforce.relief_at = plain
    truth = both - amount / 2 - relieved.tooth_gap(a)
    relieved_stretch = relieved.contact_rolls(a)[0] >= relieved.relief_pinion.tip_start
    assert relieved_stretch.sum() >= 3 and (~relieved_stretch).sum() >= 3
    assert np.max(np.abs(ours - truth)[~relieved_stretch]) < 5e-9  # the involutes touch: the 4 nm of f/2
    assert np.max(np.abs(ours - truth)[relieved_stretch]) < 0.015 * amount
