"""Where relieved flanks really touch (model.flank_contact, ModelOptions(relief_contact="exact")).

* Without relief the minimum over both flanks is the rigid gap: zero on the theoretical path and
  the exact corner separations of model.separation (independent code) in the extended zones.
* It is never above the conjugate-point rule, which is one of its candidates.
* On a linear tip relief of slope beta (in roll length) the gap is the closed form of two touching
  circles of curvature radii s_p and s_g (the involutes' roll lengths), C(s0) - rho (beta R_b / s0)^2 / 2
  with 1/rho = 1/s_p + 1/s_g, to within the third-order term; on a parabolic one its own closed form.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from model import ModelOptions, build_model, load_pair, mesh_stiffness
from model.flank_contact import modified_gap
from model.geometry import rolls_at
from model.modification import relief_at


def _models(overrides):
    pair = load_pair("B-1.37", overrides)
    return build_model(pair), build_model(pair, ModelOptions(relief_contact="exact"))


def test_without_relief_it_is_the_rigid_gap_of_the_corners():
    conjugate, exact = _models({"tip_relief": 1e-15, "tip_relief_start_diameter": 0.1530})
    lo, hi = conjugate.search_window()
    a = np.linspace(lo, hi, 801)
    rigid = conjugate.tooth_gap(a)  # 1e-15 m of relief: the rigid separation to 1e-15
    flank = modified_gap(exact.mesh, exact.relief_pinion, exact.relief_gear, a)
    near = np.isfinite(rigid) & (rigid < 2e-4)
    assert near.sum() > 300 and np.any(rigid[near] > 1e-6)  # the extended zones are in the check
    assert np.max(np.abs(flank[near] - rigid[near])) < 1e-14


@pytest.mark.parametrize("overrides", [{"tip_relief": 20e-6, "tip_relief_start_diameter": 0.1530},
                                       {"pinion.root_relief": 15e-6, "pinion.root_relief_start_diameter": 0.1475,
                                        "gear.tip_relief": 10e-6, "gear.tip_relief_start_diameter": 0.1535}])
def test_never_above_the_conjugate_rule(overrides):
    conjugate, exact = _models(overrides)
    lo, hi = conjugate.search_window()
    a = np.linspace(lo, hi, 801)
    g0, g1 = conjugate.tooth_gap(a), exact.tooth_gap(a)
    finite = np.isfinite(g0)
    assert np.all(g1[finite] <= g0[finite] + 1e-15)
    assert np.max(g0[finite & (g0 < 1e-4)] - g1[finite & (g0 < 1e-4)]) > 0.5e-6  # and it matters


@pytest.mark.parametrize("shape", ["linear", "parabolic"])
def test_a_tip_relief_against_the_closed_form_of_touching_circles(shape):
    amount, start = 20e-6, 0.1535
    conjugate, exact = _models({"pinion.tip_relief": amount, "pinion.tip_relief_start_diameter": start,
                                "pinion.tip_relief_shape": shape})
    mg = exact.mesh
    rbp, rbg = mg.pinion.base_radius, mg.gear.base_radius
    relief = exact.relief_pinion
    length = relief.tip_end - relief.tip_start
    # positions whose conjugate point lies in the relieved zone, on the theoretical path
    a = np.linspace(mg.beta3 - 0.012, mg.beta3, 25)
    roll_p, roll_g = rolls_at(mg, a)
    s_p, s_g = rbp * roll_p, rbg * roll_g
    inside = s_p > relief.tip_start + 0.6 * length
    a, s_p, s_g = a[inside], s_p[inside], s_g[inside]
    rho = s_p * s_g / (s_p + s_g)
    k = rbp / s_p  # roll length of the pinion per unit length along the common tangent
    u0 = (s_p - relief.tip_start) / length
    if shape == "linear":
        beta = amount / length
        expected = relief_at(relief, s_p) - 0.5 * rho * (beta * k) ** 2
        correction = 0.5 * rho * (beta * k) ** 2
    else:  # min over t of t^2/(2 rho) + C (u0 + k t / l)^2
        c2 = amount / length ** 2
        t = -2 * c2 * k * u0 * length / (1 / rho + 2 * c2 * k * k)
        expected = t * t / (2 * rho) + amount * (u0 + k * t / length) ** 2
        correction = relief_at(relief, s_p) - expected
    got = exact.tooth_gap(a)
    assert np.all(correction > 1e-6)  # a real shift of the contact point
    assert np.max(np.abs(got - expected) / correction) < 0.05  # third-order geometry: a few per cent


def test_the_loaded_solution_with_the_exact_contact():
    """The issue's relief, 20 um on both tips from d = 153.0 mm, at 170 N.m: the relieved flanks touch
    earlier than the conjugate rule says, so the contact lasts longer."""
    conjugate, exact = _models({"tip_relief": 20e-6, "tip_relief_start_diameter": 0.1530})
    a, b = mesh_stiffness(conjugate, 170.0), mesh_stiffness(exact, 170.0)
    assert b.extended_contact_ratio > a.extended_contact_ratio
    assert math.isfinite(b.ste_peak_to_peak) and np.all(b.unloaded_transmission_error >= -1e-15)
