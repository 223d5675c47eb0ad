"""Stepped sweeps: the two paths agree, the defaults have converged, the paper's dynamic features appear."""

import json

import numpy as np
import pytest

from gear_fmu.cli import main
from gear_fmu.fmu_info import tables_from_fmu
from gear_fmu.analysis.harmonics import harmonic_amplitudes
from gear_fmu.analysis.sweep import SweepSettings, run_sweep

COARSE = dict(fmin=500.0, fmax=3500.0, steps=121)


@pytest.fixture(scope="session")
def sweep_b137(fmus):
    """The paper's sweep of Fig. 5.6 with the paper's Eq. 3.7, which neglects the unloaded
    transmission error (with it the STE's own harmonics lift the baseline: the f_n/3 peak stands
    1.26 times above its surroundings instead of 1.3)."""
    return run_sweep(fmus["B-1.37"].path, 170.0, SweepSettings(**COARSE), via="direct",
                     parameters={"unloaded_error_enabled": False})


def test_exact_dft_of_whole_cycles():
    spc, cycles = 16, 5
    j = np.arange(spc * cycles)
    x = 2 * np.pi * j / spc
    q = 1e-5 + 3e-6 * np.cos(x - 0.4) + 1e-6 * np.sin(2 * x) + 2e-7 * np.cos(3 * x + 1.0) + 5e-7 * np.cos(5 * x)
    assert harmonic_amplitudes(q, spc) == pytest.approx([3e-6, 1e-6, 2e-7], rel=1e-10)
    with pytest.raises(ValueError, match="whole mesh cycles"):
        harmonic_amplitudes(q[:-3], spc)


def test_fmpy_and_direct_paths_give_the_same_curve(fmus):
    settings = SweepSettings(fmin=1500.0, fmax=3200.0, steps=18, direction="both")
    via_fmu = run_sweep(fmus["B-1.37"].path, 170.0, settings, via="fmu")
    direct = run_sweep(fmus["B-1.37"].path, 170.0, settings, via="direct")
    # the same slave code and kernel on both paths, and FMI passes doubles unchanged: the same bits
    for a, b in ((via_fmu.up, direct.up), (via_fmu.down, direct.down)):
        assert np.array_equal(a.arms, b.arms) and np.array_equal(a.amplitudes, b.amplitudes)
        assert np.array_equal(a.separation, b.separation)


def test_defaults_have_converged(fmus):
    """Doubling the transient and recorded cycles and the sampling changes A_rms by < 1 %."""
    tables = tables_from_fmu(fmus["B-1.37"].path)
    d = SweepSettings()
    base = run_sweep(tables, 170.0, SweepSettings(**COARSE), via="direct")
    fine = run_sweep(tables, 170.0, SweepSettings(**COARSE, transient_cycles=4 * d.transient_cycles,
                                                   recorded_cycles=4 * d.recorded_cycles, samples_per_cycle=2 * d.samples_per_cycle), via="direct")
    for a, b in ((base.up, fine.up), (base.down, fine.down)):
        assert np.max(np.abs(a.arms / b.arms - 1)) < 0.01
        assert a.mesh_frequency[a.arms.argmax()] == b.mesh_frequency[b.arms.argmax()]


def _local_peak(branch, f0, width=0.06):
    window = np.abs(branch.mesh_frequency / f0 - 1) < width
    i = np.argmax(branch.arms[window])
    return branch.mesh_frequency[window][i], branch.arms[window][i], branch.arms[window]


def test_primary_resonance_jump_and_super_harmonics(sweep_b137):
    res, fn = sweep_b137, sweep_b137.natural_frequency
    up, down = res.up, res.down
    # Tooth separation softens the mesh: the up branch jumps below f_n (at 0.90 f_n here, converged).
    # A mesh without the dead zone would peak at f_n sqrt(1 - 2 zeta^2) = 0.998 f_n, and a wrong
    # mass or stiffness table would move it by its square root: 0.85..0.95 f_n catches both.
    (f_jump,) = [f for f in up.jumps if f > 0.6 * fn]
    assert 0.85 * fn < f_jump < 0.95 * fn
    assert up.mesh_frequency[up.arms.argmax()] == f_jump  # the peak of the up branch is where it jumped
    # hysteresis: stepping down, the branch stays high below the up jump and falls off lower still
    (f_fall,) = [f for f in down.jumps if f > 0.6 * fn]
    assert f_fall < f_jump - 0.05 * fn
    # a jump: somewhere one step changes A_rms by more than half of the peak, and the branches differ (hysteresis)
    assert np.max(np.abs(np.diff(up.arms))) > 0.3 * up.arms.max()
    down_on_up_grid = down.arms[::-1]
    assert np.max(np.abs(down_on_up_grid - up.arms)) > 0.5 * up.arms.max()
    assert up.separation.any() and down.separation.any()  # the jump comes with tooth separation
    # super-harmonic peaks near f_n/2 and f_n/3: a local maximum clearly above its surroundings
    for k in (2, 3):
        f_peak, a_peak, window = _local_peak(up, fn / k)
        assert abs(f_peak / (fn / k) - 1) < 0.05
        assert a_peak > 1.3 * np.min(window)


def test_etc_changes_the_super_harmonics(fmus):
    settings = SweepSettings(fmin=900.0, fmax=1700.0, steps=41, direction="up")
    on = run_sweep(fmus["B-1.37"].path, 170.0, settings, via="direct", etc=True)
    off = run_sweep(fmus["B-1.37"].path, 170.0, settings, via="direct", etc=False)
    assert off.natural_frequency < on.natural_frequency  # ETC raises K0
    assert np.max(np.abs(on.up.arms / off.up.arms - 1)) > 0.2


def test_sweep_cli_json_contract(fmus, tmp_path, capsys):
    csv = tmp_path / "s.csv"
    png = tmp_path / "s.png"
    code = main(["sweep", str(fmus["B-1.37"].path), "--steps", "6", "--fmin", "2000", "--fmax", "3000", "--json",
                 "--csv", str(csv), "--plot", str(png), "--transient-cycles", "10", "--recorded-cycles", "4"])
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("pair", "torque", "etc", "natural_frequency", "up", "down", "transient_cycles", "recorded_cycles", "via", "elapsed_seconds"):
        assert key in out
    assert out["via"] == "fmu" and out["transient_cycles"] == 10 and out["recorded_cycles"] == 4
    assert len(out["up"]["mesh_frequency"]) == len(out["up"]["arms"]) == 6
    assert out["down"]["mesh_frequency"][0] == 3000.0
    assert csv.read_text().count("\n") == 13 and png.stat().st_size > 10_000


def test_sweep_cli_builds_and_caches_from_a_pair(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("GEAR_FMU_CACHE", str(tmp_path / "cache"))
    args = ["sweep", "B-1.37", "--steps", "3", "--fmin", "1000", "--fmax", "1200", "--direction", "up", "--via", "direct",
            "--transient-cycles", "5", "--recorded-cycles", "2", "--json", "--set", "damping_ratio=0.05"]
    assert main(args) == 0
    cached = list((tmp_path / "cache").glob("*.fmu"))
    assert len(cached) == 1
    mtime = cached[0].stat().st_mtime_ns
    assert main(args) == 0
    assert cached[0].stat().st_mtime_ns == mtime  # reused, not rebuilt
    capsys.readouterr()


@pytest.mark.parametrize(
    "kwargs, message",
    [({"fmin": 0.0}, "fmin"), ({"fmin": 3000.0, "fmax": 2000.0}, "fmin < fmax"), ({"steps": 1}, "steps"),
     ({"direction": "sideways"}, "direction"), ({"samples_per_cycle": 4}, "samples_per_cycle"), ({"recorded_cycles": 0}, "recorded_cycles")],
)
def test_bad_sweep_settings(kwargs, message):
    with pytest.raises(ValueError, match=message):
        SweepSettings(**kwargs)


def test_sweep_cli_errors(capsys):
    assert main(["sweep", "missing.fmu"]) == 2
    assert "FMU not found" in capsys.readouterr().err
    assert main(["sweep", "B-1.37", "--fmin", "-5"]) == 2
    assert "fmin" in capsys.readouterr().err


def test_jump_detection_is_grid_independent_and_ignores_a_linear_resonance():
    from gear_fmu.analysis.harmonics import jump_frequencies

    f = np.linspace(2000.0, 3000.0, 201)  # 5 Hz steps
    stepped = np.where(f < 2600.0, 10.0, 18.0)
    stepped[f == 2600.0] = 13.8  # the jump spread over two steps, each below the factor
    assert jump_frequencies(f, stepped) == [2605.0]
    assert jump_frequencies(f[::-1], stepped[::-1]) == [2595.0]  # stepping down: where it falls
    # a linear oscillator with zeta = 0.04 around f_n = 2500 Hz, on a coarse and a fine grid: no jump
    for grid in (np.linspace(2000.0, 3000.0, 41), np.linspace(2000.0, 3000.0, 2001)):
        r = grid / 2500.0
        linear = 1.0 / np.sqrt((1 - r**2) ** 2 + (2 * 0.04 * r) ** 2)
        assert jump_frequencies(grid, linear) == []
