"""Involute geometry and the exact tooth separation against closed forms and the paper's values."""

import math

import numpy as np
import pytest

from model import load_pair, mesh_geometry
from model.separation import approach_gap, recess_gap


@pytest.mark.parametrize("name, icr", [("A", 1.71), ("B-1.37", 1.37), ("B-1.75", 1.75), ("B-1.77", 1.77)])
def test_involute_contact_ratio_matches_paper(name, icr):
    assert mesh_geometry(load_pair(name)).contact_ratio == pytest.approx(icr, abs=0.006)


@pytest.mark.parametrize("name", ["A", "B-1.37", "B-1.75"])
def test_contact_ratio_matches_textbook_formula(name):
    """eps = [sqrt(Rap^2 - Rbp^2) + sqrt(Rag^2 - Rbg^2) - a sin(alpha)] / (pi m cos(alpha))."""
    pair = load_pair(name)
    g = mesh_geometry(pair)
    p, q = g.pinion, g.gear
    path = math.sqrt(p.tip_radius**2 - p.base_radius**2) + math.sqrt(q.tip_radius**2 - q.base_radius**2)
    path -= g.centre_distance * math.sin(pair.pressure_angle)
    expected = path / (math.pi * pair.module * math.cos(pair.pressure_angle))
    assert g.contact_ratio == pytest.approx(expected, rel=1e-12)


def test_mesh_cycle_is_one_base_pitch():
    g = mesh_geometry(load_pair("A"))
    assert g.cycle == pytest.approx(2 * math.pi / 40, rel=1e-14)
    assert g.beta1 < g.beta2 < g.beta3 < g.beta4


def test_unequal_pair_geometry():
    """Different tooth counts, addenda and bores on pinion and gear."""
    pair = load_pair(
        "B-1.75",
        {"pinion.teeth": 23, "gear.teeth": 71, "pinion.addendum": 1.1, "gear.addendum": 0.9, "gear.bore_radius": 0.05},
    )
    g = mesh_geometry(pair)
    assert g.cycle == pytest.approx(2 * math.pi / 23)
    assert 1.0 < g.contact_ratio < 2.0
    assert g.gear.bore_radius == 0.05 and g.pinion.bore_radius == 0.0225


def test_separation_check_value_and_quadratic_growth():
    """MODEL.md: pair B (ICR 1.37) at 0.01 rad before beta2 has phi ~ 6e-5 rad, growing as the square."""
    g = mesh_geometry(load_pair("B-1.37"))
    rb = g.pinion.base_radius
    phi = approach_gap(g, g.beta2 - 0.01) / rb
    assert phi == pytest.approx(6e-5, rel=0.05)
    d = np.array([1e-3, 2e-3, 4e-3])
    ratio = approach_gap(g, g.beta2 - d) / d**2
    assert np.ptp(ratio) / ratio.mean() < 0.03  # no first-order term
    assert approach_gap(g, g.beta2) == 0.0 and recess_gap(g, g.beta3) == 0.0


def test_separation_symmetric_for_identical_gears():
    g = mesh_geometry(load_pair("B-1.75"))
    d = np.linspace(1e-3, 0.02, 7)
    assert np.allclose(approach_gap(g, g.beta2 - d) / g.pinion.base_radius, recess_gap(g, g.beta3 + d) / g.gear.base_radius, rtol=1e-9)
