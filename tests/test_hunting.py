"""Tooth-by-tooth flank deviations over the hunting period (model.hunting).

* Without deviations, the hunting period is the one-cycle solution in every cycle (that path
  precomputes the contact interval; this one leaves every tooth free: independent routes).
* The same deviation on every tooth shifts the STE by exactly that value and changes no stiffness.
* A deviation on one pinion tooth: where that tooth carries the load alone the STE rises by
  exactly the deviation (its spring carries the same load), elsewhere in the revolution nothing
  changes but where the tooth shares the load; the spectrum shows every shaft order and the
  sidebands around the mesh order.
* The pair file takes the deviations, checked on loading; the FMU refuses them for now.
"""


import numpy as np
import pytest

from gear_fmu.build import fmu_tables
from model import PairError, load_pair, mesh_stiffness
from model.hunting import hunting_cycles, hunting_period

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


def test_the_pair_file_checks_the_deviations_and_the_fmu_refuses_them():
    with pytest.raises(PairError, match="pinion.flank_deviations needs one value per tooth: 50"):
        load_pair("B-1.37", {"pinion.flank_deviations": [1e-6, 2e-6]})
    with pytest.raises(PairError, match=r"gear.flank_deviations\[3\] must be in \[-0.25 module"):
        load_pair("B-1.37", {"gear.flank_deviations": [0.0, 0.0, 0.0, 1.0] + [0.0] * 46})
    with pytest.raises(PairError, match=r"flank_deviations\[0\] must be a number"):
        load_pair("B-1.37", {"pinion.flank_deviations": ["x"] + [0.0] * 49})
    with pytest.raises(ValueError, match="per-tooth flank deviations are not in the FMU yet"):
        fmu_tables(load_pair("B-1.37", {"pinion.flank_deviations": [1e-6] + [0.0] * 49}))
