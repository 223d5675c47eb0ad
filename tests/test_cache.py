"""The FMU cache serves an FMU only while what it is made of is unchanged."""

import pytest

from gear_fmu.export import cache
from gear_fmu.export.cache import cached_fmu
from gear_fmu.fmu_info import tables_from_fmu
from model import load_pair

RANGE, TORQUES = (50.0, 150.0), 3


def test_reused_while_unchanged_rebuilt_when_the_physics_or_the_runtime_changes(tmp_path, monkeypatch):
    monkeypatch.setenv("GEAR_FMU_CACHE", str(tmp_path))
    pair = load_pair("B-1.37")
    first = cached_fmu(pair, RANGE, TORQUES)
    stamp = first.stat().st_mtime_ns
    assert cached_fmu(pair, RANGE, TORQUES) == first and first.stat().st_mtime_ns == stamp  # reused, not rebuilt

    # a change in model/ that changes the tables (here 0.1 % on K0) must not serve the old FMU
    real = cache.fmu_tables

    def stiffer(*args, **kwargs):
        tables = real(*args, **kwargs)
        tables["etc"]["mean"] = [k * 1.001 for k in tables["etc"]["mean"]]
        return tables

    monkeypatch.setattr(cache, "fmu_tables", stiffer)
    second = cached_fmu(pair, RANGE, TORQUES)
    assert second != first
    assert tables_from_fmu(second)["etc"]["mean"][0] == pytest.approx(1.001 * tables_from_fmu(first)["etc"]["mean"][0])
    monkeypatch.setattr(cache, "fmu_tables", real)

    # a change in the runtime's sources: a new FMU too
    monkeypatch.setattr(cache, "runtime_sources_digest", lambda runtime, ports="torque": "edited")
    third = cached_fmu(pair, RANGE, TORQUES)
    assert third not in (first, second)
    # and another pair field (a different bore) is another FMU
    monkeypatch.undo()
    monkeypatch.setenv("GEAR_FMU_CACHE", str(tmp_path))
    other = cached_fmu(load_pair("B-1.37", {"bore_radius": 0.03}), RANGE, TORQUES)
    assert other not in (first, second, third)
    assert len(list(tmp_path.glob("*.fmu"))) == 4 and not list(tmp_path.glob("*.tmp"))


def test_the_tests_build_into_a_cache_of_their_own(_own_fmu_cache):
    """The suite never writes FMUs into the user's cache (tests/conftest.py)."""
    from gear_fmu.export.paths import cache_dir

    here = cache_dir().resolve()
    assert here != _own_fmu_cache.resolve() and _own_fmu_cache.resolve() not in here.parents


def test_a_pair_with_tooth_faults_is_cached_by_its_knots_too(tmp_path, monkeypatch):
    """A hunting-period FMU's tables hold their knots as arrays, which JSON cannot hold: the key
    digests their bytes (this was an internal error of every command on a faulty pair). A change of
    the knots alone (a larger run-out) is another FMU."""
    monkeypatch.setenv("GEAR_FMU_CACHE", str(tmp_path))
    faulty = load_pair("B-1.37", {"pinion.runout": 5e-6})
    first = cached_fmu(faulty, (150.0, 190.0), 2, runtime="native")
    stamp = first.stat().st_mtime_ns
    assert cached_fmu(faulty, (150.0, 190.0), 2, runtime="native") == first
    assert first.stat().st_mtime_ns == stamp
    assert tables_from_fmu(first)["hunting"]["cycles"] == 50
    other = cached_fmu(load_pair("B-1.37", {"pinion.runout": 6e-6}), (150.0, 190.0), 2, runtime="native")
    assert other != first
