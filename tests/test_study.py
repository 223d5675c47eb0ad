"""Parameter studies through a local process pool and a local Dask cluster give the serial results."""

from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

from gear_fmu.plots import plot_contour
from gear_fmu.analysis.study import StudyCase, run_study, study_rows
from gear_fmu.fmu_info import tables_from_fmu
from gear_fmu.analysis.sweep import SweepSettings, run_sweep, write_csv

pytestmark = pytest.mark.slow  # pytest -m 'not slow' leaves it out (README)

SETTINGS = SweepSettings(fmin=1200.0, fmax=1700.0, steps=6, direction="up", transient_cycles=10, recorded_cycles=4)
CASES = [StudyCase("B-1.37", 100.0, True), StudyCase("B-1.37", 170.0, True), StudyCase("B-1.37", 100.0, False), StudyCase("B-1.37", 170.0, False)]


@pytest.fixture(scope="module")
def cache(module_cache):
    return module_cache


def _serial(results):
    return [r.up.arms for r in results]


def test_process_pool_study_matches_serial_sweeps(cache, tmp_path):
    with ProcessPoolExecutor(max_workers=2) as pool:
        results = run_study(CASES, SETTINGS, executor=pool)
    assert [(r.torque, r.etc) for r in results] == [(c.torque, c.etc) for c in CASES]
    from gear_fmu.export.cache import cached_fmu
    from model import load_pair

    tables = tables_from_fmu(cached_fmu(load_pair("B-1.37"), (10.0, 200.0)))
    serial = run_sweep(tables, 170.0, SETTINGS, via="direct", etc=False)
    assert np.array_equal(results[3].up.arms, serial.up.arms)
    rows = study_rows(results)
    assert len(rows) == 4 * 6 and {"pair", "torque", "etc", "direction", "mesh_frequency", "arms"} <= set(rows[0])
    assert write_csv(rows, tmp_path / "study.csv").read_text().count("\n") == 25
    assert plot_contour(results, tmp_path / "contour.png").stat().st_size > 10_000


def test_dask_cluster_study_matches_process_pool(cache):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            results = run_study(CASES, SETTINGS, executor=client.get_executor())
    with ProcessPoolExecutor(max_workers=2) as pool:
        reference = run_study(CASES, SETTINGS, executor=pool)
    for a, b in zip(results, reference):
        assert np.array_equal(a.up.arms, b.up.arms)


def test_default_executor_and_errors(cache):
    results = run_study(CASES[:1], SETTINGS)
    assert results[0].up.arms.shape == (6,)
    assert results.wall_seconds > 0 and results.serial_seconds == results[0].elapsed_seconds > 0
    assert 0.0 < results.speedup <= 1.0 and results.workers == 1  # one worker cannot beat its own sweep
    with pytest.raises(ValueError, match="at least two torques"):
        plot_contour(results, "unused.png")
    with pytest.raises(ValueError, match="at least one case"):
        run_study([], SETTINGS)


def test_a_study_takes_a_gear_pair_as_it_takes_a_name():
    """A GearPair, and the built-in name with the same field overridden, give the same sweep bit for
    bit; overrides on a GearPair are refused, saying what to do instead."""
    from model import load_pair

    pair = load_pair("B-1.37", {"damping_ratio": 0.05})
    cases = [StudyCase(pair, 170.0), StudyCase("B-1.37", 170.0, overrides=(("damping_ratio", 0.05),))]
    results = run_study(cases, SETTINGS, via="direct")
    assert results[0].pair == "B-1.37" and np.array_equal(results[0].up.arms, results[1].up.arms)
    with pytest.raises(ValueError, match="taken as it is"):
        run_study([StudyCase(pair, 170.0, overrides=(("damping_ratio", 0.1),))], SETTINGS)
