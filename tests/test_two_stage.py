"""The two-stage reducer: five FMUs under libcosim, modes against the lumped model, mesh frequencies."""

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.slow  # pytest -m 'not slow' leaves it out (README)

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "two_stage_gearbox.py"


@pytest.fixture(scope="module")
def gearbox(tmp_path_factory):
    spec = importlib.util.spec_from_file_location("two_stage_gearbox", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    mp = pytest.MonkeyPatch()
    mp.setenv("GEAR_FMU_CACHE", str(tmp_path_factory.mktemp("cache")))
    # the native FMUs: the same trajectories as the Python ones, bit for bit (tests/test_native.py,
    # and tests/test_companions.py for this very system), in a third of the time
    paths = module.build_fmus(tmp_path_factory.mktemp("fmus"), "native")
    mp.undo()
    return module, paths


@pytest.fixture(scope="module")
def results(gearbox):
    module, paths = gearbox
    return module.modes(paths, "libcosim"), module.operating(paths, "libcosim")


def test_modes_match_the_eigenvalues_of_the_lumped_model(results):
    """The shaft mode and both mesh modes of the ring-down within 2 % of the eigenvalues of the
    linearised 4-DOF model (K0 of each stage at its static torque). Holding gear 1 in the wrong FMU,
    or a mesh in the paper mass model, moves a mesh mode by 20 % or more."""
    modes, _ = results
    lumped, simulated = modes["lumped"], modes["simulated"]
    assert len(lumped) == 3 and 200 < lumped[0] < 300 and 3000 < lumped[1] < 3800 and 4800 < lumped[2] < 5600
    for f_sim, f_lumped in zip(simulated, lumped):
        assert f_sim == pytest.approx(f_lumped, rel=2e-2)


def test_mesh_frequencies_and_spectra(results, gearbox):
    """w_L = 100 rad/s from 3 T_stall (1 - 3 w_L / w_0) = c w_L + T_c, so f_m1 = 25 x 300 / 2 pi and
    f_m2 = 40 x 150 / 2 pi; each DTE peaks at its own mesh frequency and shows the other stage's,
    and the shaft torque carries both."""
    module, _ = gearbox
    _, run = results
    fm1, fm2 = run["mesh_frequencies"]
    assert run["load_speed"] == pytest.approx(100.0, rel=2e-3)
    assert fm1 == pytest.approx(25 * 300 / (2 * math.pi), rel=2e-3)
    assert fm2 == pytest.approx(40 * 150 / (2 * math.pi), rel=2e-3)
    spectra = run["spectra"]

    def level(name, f0):
        f, a = spectra[name]
        band = np.abs(f - f0) < 0.01 * f0
        return a[band].max() / a.max()

    assert level("mesh1.dte", fm1) > 0.2 and level("mesh1.dte", fm2) > 1e-3  # (3 f_m1 lies near a mode: the largest)
    assert level("mesh2.dte", fm2) > 0.2 and level("mesh2.dte", fm1) > 1e-3
    assert level("shaft.shaft_torque", fm1) > 0.05 and level("shaft.shaft_torque", fm2) > 0.05
    assert level("mesh1.dte", fm1 + fm2) > 1e-5  # a sideband, above the window's floor
