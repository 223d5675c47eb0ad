"""ISO 1328-1:2013 tolerance classes and the pitch deviations drawn within one (model.tolerances).

* f_pT against the standard's Formula (5) and rounding worked by hand for B-1.37's pinion
  (d = 150 mm, m_n = 3 mm: 0.001 d + 0.4 m_n + 5 = 6.35 um in class 5).
* The draw stays within the class, closes around the revolution, repeats with its seed, and its
  flank deviations are the cumulative pitch on the base circle.
* A pair file takes tolerance_class and deviation_seed, checked; the hunting period sees them.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from gear_fmu.export.build import fmu_tables
from model import PairError, load_pair
from model.hunting import hunting_period
from model.tolerances import body_flank_deviations, flank_deviations_from_pitch, pitch_deviations, single_pitch_tolerance


@pytest.mark.parametrize("tolerance_class, expected_um", [
    (1, 1.6),   # 6.35 / 4 = 1.5875 -> 0.1 um steps below 5 um
    (5, 6.5),   # 6.35 -> 0.5 um steps from 5 to 10 um
    (6, 9.0),   # 6.35 sqrt 2 = 8.98
    (8, 18.0),  # 6.35 * 2 sqrt 2 = 17.96 -> whole um above 10 um
    (11, 51.0),  # 6.35 * 8 = 50.8
])
def test_single_pitch_tolerance(tolerance_class, expected_um):
    assert single_pitch_tolerance(0.150, 0.003, tolerance_class) == pytest.approx(expected_um * 1e-6, abs=1e-15)


def test_single_pitch_tolerance_refuses_a_class_outside_the_standard():
    with pytest.raises(ValueError, match=r"tolerance_class must be an integer in \[1, 11\]"):
        single_pitch_tolerance(0.150, 0.003, 12)


def test_the_draw_stays_in_the_class_and_closes_around_the_revolution():
    f_pt = 9e-6
    draws = np.array([pitch_deviations(50, f_pt, seed) for seed in range(200)])
    assert np.max(np.abs(draws)) <= f_pt * (1 + 1e-15)
    assert np.max(np.abs(draws.sum(axis=1))) < 1e-18  # the pitches add up to the circumference
    assert np.array_equal(pitch_deviations(50, f_pt, 7), pitch_deviations(50, f_pt, 7))
    assert not np.array_equal(pitch_deviations(50, f_pt, 7), pitch_deviations(50, f_pt, 8))
    # uniform on [-f_pT, f_pT] (centred): standard deviation f_pT / sqrt 3, to the sampling error
    assert np.std(draws) == pytest.approx(f_pt / math.sqrt(3), rel=0.03)


def test_flank_deviations_are_the_cumulative_pitch_on_the_base_circle():
    pitch = pitch_deviations(50, 9e-6, 1)
    e = flank_deviations_from_pitch(pitch, math.radians(20.0))
    assert e[0] == 0.0
    assert np.allclose(np.diff(e), pitch[1:] * math.cos(math.radians(20.0)), rtol=0, atol=1e-20)
    pair = load_pair("B-1.37", {"gear.tolerance_class": 6, "gear.deviation_seed": 1})
    assert np.array_equal(body_flank_deviations(pair, pair.gear), e)  # d = 150 mm, f_pT = 9 um
    assert not body_flank_deviations(pair, pair.pinion).any()


def test_a_tolerance_class_excites_the_shaft_orders():
    res = hunting_period(load_pair("B-1.37", {"pinion.tolerance_class": 6, "pinion.deviation_seed": 3}), 170.0)
    _, amplitude = res.spectrum()
    assert np.all(amplitude[1:5] > 0.3e-6)  # um-scale shaft orders from a 9 um class
    assert amplitude[49] > 1e-3 * amplitude[50] and amplitude[51] > 1e-3 * amplitude[50]  # sidebands


def test_the_pair_file_checks_the_class():
    with pytest.raises(PairError, match=r"pinion.tolerance_class must be an ISO 1328-1 flank tolerance class in \[1, 11\]"):
        load_pair("B-1.37", {"pinion.tolerance_class": 0})
    with pytest.raises(PairError, match="gear: give flank_deviations or tolerance_class, not both"):
        load_pair("B-1.37", {"gear.tolerance_class": 5, "gear.flank_deviations": [0.0] * 50})
    with pytest.raises(PairError, match=r"deviation_seed must be a whole number"):
        load_pair("B-1.37", {"gear.tolerance_class": 5, "gear.deviation_seed": 1.5})
    with pytest.raises(PairError, match=r"pinion.deviation_seed must be a whole number >= 0"):
        load_pair("B-1.37", {"pinion.tolerance_class": 5, "pinion.deviation_seed": -1})
    assert fmu_tables(load_pair("B-1.37", {"pinion.tolerance_class": 5}), torques=2)["hunting"]["cycles"] == 50  # the FMU over the hunting period
