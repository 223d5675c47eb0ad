"""The FMU over the hunting period: per-tooth deviations, run-out, spalls and cracks in the dynamics.

A pair whose teeth differ repeats only after L = lcm(z_p, z_g) mesh cycles. Its FMU tabulates
K_m and epsilon over that period, band-limited to mesh order 8 (model.hunting.band_limited_knots),
and the kernel interpolates them by Hermite polynomials (kernel.py's ``_knot_interval``). The
checks here are against numbers computed another way:

* the knots against closed-form series and their derivatives;
* the FMU's quasi-static STE against the band-limited series of model.hunting.hunting_period
  summed term by term at the FMU's own phases (no FFT, no Hermite), and its peak-to-peak against
  the unfiltered STE's within the truncation;
* a deviation shared by every tooth against the one-cycle FMU (the Fourier path) plus that value;
* every runtime (the Python FMU with its C kernel library and with the numba kernel, the native
  FMU in FMI 2.0 and 3.0) against the others, bit for bit, in a dynamic run through resonance with
  a torque between the table's points and a reversal.
"""

from __future__ import annotations

import math
import shutil
import subprocess
import zipfile

import numpy as np
import pytest

from gear_fmu.export.build import build_fmu
from gear_fmu.systems.host import FMUInitializationError, MeshFMU
from gear_fmu.export.native_export import CFLAGS, SOURCES, find_compiler
from model import load_pair
from model.hunting import band_limited_knots, hunting_period, mesh_synchronous_content
from model.loadshare import build_model
from model.mesh import fourier_content, mesh_stiffness

FAULTS = {"pinion.crack_tooth": 25, "pinion.crack_depth": 2e-3, "pinion.flank_deviations": [0.0] * 10 + [5e-6] + [0.0] * 39}
TORQUE_RANGE = (150.0, 190.0)  # 3 torques: 170 N.m is a table point
OUTPUTS = ["dte", "dte_rate", "mesh_force", "mesh_stiffness", "unloaded_transmission_error", "static_transmission_error"]


def test_band_limited_knots_are_the_series_and_its_derivatives():
    """A signal over L = 5 cycles with a mesh harmonic, a term of 2 / L per cycle (a shaft order) and
    one above the band: the knots hold the kept terms and their exact derivatives h f', h^2 f''."""
    cycles, points, per_cycle = 5, 100, 32
    x = 2 * np.pi * np.arange(1, cycles * points + 1) / points  # Eq. 4.1's positions, s = 1..P
    f = 1.0 + 0.3 * np.cos(x) - 0.2 * np.sin(3 * x + 0.4) + 0.05 * np.cos(0.4 * x + 1.0) + 0.01 * np.cos(30 * x)
    knots = band_limited_knots(f, cycles, harmonics=8, knots_per_cycle=per_cycle)
    xj = np.arange(cycles * per_cycle) * 2 * np.pi / per_cycle
    h = 2 * np.pi / per_cycle
    value = 1.0 + 0.3 * np.cos(xj) - 0.2 * np.sin(3 * xj + 0.4) + 0.05 * np.cos(0.4 * xj + 1.0)
    slope = -0.3 * np.sin(xj) - 0.6 * np.cos(3 * xj + 0.4) - 0.02 * np.sin(0.4 * xj + 1.0)
    curvature = -0.3 * np.cos(xj) + 1.8 * np.sin(3 * xj + 0.4) - 0.008 * np.cos(0.4 * xj + 1.0)
    assert np.allclose(knots[:, 0], value, rtol=0, atol=1e-13)
    assert np.allclose(knots[:, 1], h * slope, rtol=0, atol=1e-13)
    assert np.allclose(knots[:, 2], h * h * curvature, rtol=0, atol=1e-13)
    with pytest.raises(ValueError, match="knots_per_cycle must exceed 2 N = 16"):
        band_limited_knots(f, cycles, harmonics=8, knots_per_cycle=16)


def test_the_mesh_synchronous_part_of_ideal_teeth_is_their_one_cycle_fourier_content():
    """Without deviations every cycle is the same: the hunting series holds only the mesh orders,
    with the one-cycle table's coefficients."""
    period = hunting_period(load_pair("B-1.37"), 170.0)
    one = mesh_stiffness(load_pair("B-1.37"), 170.0, harmonics=8)
    mean, cos, sin = mesh_synchronous_content(period.mesh_stiffness, period.cycles, 8)
    k0, amplitude, phase = fourier_content(one.mesh_stiffness, 8)
    assert mean == pytest.approx(k0, rel=1e-12)
    assert np.allclose(cos, amplitude * np.cos(phase), rtol=0, atol=1e-6 * k0)
    assert np.allclose(sin, amplitude * np.sin(phase), rtol=0, atol=1e-6 * k0)


def _band_limited(samples, cycles: int, points: int, x, harmonics: int = 8):
    """The band-limited hunting series of ``samples`` summed term by term at the phases x."""
    values = np.ravel(samples)
    xi = 2 * np.pi * np.arange(1, values.size + 1) / points
    k = np.arange(harmonics * cycles + 1)
    c = np.exp(-1j * np.outer(k, xi) / cycles) @ values / values.size
    weight = np.where(k == 0, 1.0, 2.0)[:, None]
    return (weight * c[:, None] * np.exp(1j * np.outer(k, x) / cycles)).real.sum(axis=0)


@pytest.fixture(scope="module")
def hunting_fmus(tmp_path_factory):
    """The faulty B-1.37 in every runtime (the Python one with and without its C kernel library)."""
    folder = tmp_path_factory.mktemp("hunting")
    pair = load_pair("B-1.37", FAULTS)
    return {
        "python": build_fmu(pair, folder / "python.fmu", TORQUE_RANGE, 3),
        "numba": build_fmu(pair, folder / "numba.fmu", TORQUE_RANGE, 3, compiled_kernel=False),
        "native2": build_fmu(pair, folder / "native2.fmu", TORQUE_RANGE, 3, runtime="native"),
        "native3": build_fmu(pair, folder / "native3.fmu", TORQUE_RANGE, 3, runtime="native", fmi_version=3),
    }


def _quasi_static(path, fm: float, periods: float, samples_per_cycle: int = 50, parameters=None):
    """(t, outputs) of a run at a steady f_m with 170 N.m over ``periods`` hunting periods of
    B-1.37 (50 mesh cycles), sampled after each step (quasi-static where f_m << f_n)."""
    speed = 2 * math.pi * fm / 50
    steps = int(round(periods * 50 * samples_per_cycle))
    h = 1.0 / (fm * samples_per_cycle)
    rows = []
    with MeshFMU(path, parameters={"gear_speed": speed, "pinion_torque": 170.0, **(parameters or {})}) as fmu:
        rows.append(fmu.get_reals(OUTPUTS))
        for _ in range(steps):
            fmu.step(h)
            rows.append(fmu.get_reals(OUTPUTS))
    return np.arange(steps + 1) * h, np.array(rows)


@pytest.mark.slow
def test_the_quasi_static_fmu_follows_the_hunting_ste(hunting_fmus):
    """At f_m = 20 Hz over 1.2 hunting periods (the phase wraps at 2 pi L): the STE output is the
    band-limited hunting STE to 2e-8 m (measured 6 nm: the Hermite interpolation of 32 knots per
    cycle), K_m to 1e-3 of K0, the DTE follows it, and its peak-to-peak is the unfiltered STE's
    within the truncation (the ringing of the pitch error's step)."""
    pair = load_pair("B-1.37", FAULTS)
    fm = 20.0
    t, out = _quasi_static(hunting_fmus["python"].path, fm, 1.2)
    period = hunting_period(pair, 170.0)
    cycles, points = period.cycles, period.mesh_position.size
    x = 2 * np.pi * fm * t
    k = _band_limited(period.mesh_stiffness, cycles, points, x)
    epsilon = _band_limited(period.unloaded_transmission_error, cycles, points, x)
    load = 170.0 / build_model(pair).mesh.pinion.base_radius
    ste = epsilon + pair.half_backlash + load / k
    col = OUTPUTS.index
    assert np.max(np.abs(out[:, col("mesh_stiffness")] - k)) < 1e-3 * k.mean()
    assert np.max(np.abs(out[:, col("unloaded_transmission_error")] - epsilon)) < 2e-8
    assert np.max(np.abs(out[:, col("static_transmission_error")] - ste)) < 2e-8
    settled = t > 0.1
    assert np.max(np.abs(out[settled, col("dte")] - out[settled, col("static_transmission_error")])) < 3e-8
    raw = period.ste_peak_to_peak
    truncation = abs(np.ptp(ste) - raw)
    assert abs(np.ptp(out[settled, col("dte")]) - raw) < truncation + 3e-8
    assert truncation < 0.05 * raw
    # the wrap: the second pass over the first 0.2 period repeats the first
    n = 50 * 50  # samples per hunting period
    assert np.max(np.abs(out[n + 100 : n + 500, col("static_transmission_error")] - out[100:500, col("static_transmission_error")])) < 1e-12


@pytest.mark.slow
def test_a_deviation_on_every_tooth_shifts_the_one_cycle_fmu_by_that_value(tmp_path):
    """3 um on every pinion tooth: the hunting FMU (knots) is the one-cycle FMU (Fourier series,
    8 harmonics) with epsilon and the STE shifted by 3 um, and the same stiffness; and dynamically,
    at f_m = 1400 Hz (f_n / 2), the same DTE shifted by 3 um to 2e-8 m (measured 1 nm; an
    epsilon'' off by a sixth of one of its terms moves it by 0.25 um): the excitation m epsilon''
    of the knots is the Fourier series'."""
    shift = 3e-6
    nominal = build_fmu(load_pair("B-1.37"), tmp_path / "nominal.fmu", TORQUE_RANGE, 3).path
    shifted = build_fmu(
        load_pair("B-1.37", {"pinion.flank_deviations": [shift] * 50}), tmp_path / "shifted.fmu", TORQUE_RANGE, 3
    ).path
    _, a = _quasi_static(nominal, 20.0, 0.1, parameters={"harmonics": 8})
    _, b = _quasi_static(shifted, 20.0, 0.1)
    col = OUTPUTS.index
    assert np.max(np.abs(b[:, col("static_transmission_error")] - a[:, col("static_transmission_error")] - shift)) < 2e-8
    assert np.max(np.abs(b[:, col("unloaded_transmission_error")] - a[:, col("unloaded_transmission_error")] - shift)) < 2e-8
    assert np.max(np.abs(b[:, col("mesh_stiffness")] / a[:, col("mesh_stiffness")] - 1.0)) < 1e-3
    t, a = _quasi_static(nominal, 1400.0, 1.0, parameters={"harmonics": 8})
    _, b = _quasi_static(shifted, 1400.0, 1.0)
    settled = t > 20 / 1400.0
    assert np.ptp(a[settled, col("dte")]) > 5e-6
    assert np.max(np.abs(b[settled, col("dte")] - a[settled, col("dte")] - shift)) < 2e-8


def _dynamic(path, steps: int = 3000, h: float = 2e-6):
    """Through f_n with the torque between the table's points, then a reversal of the speed."""
    rows = []
    with MeshFMU(path, parameters={"gear_speed": 300.0, "pinion_torque": 160.0, "initial_mesh_phase": 40.0}) as fmu:
        for i in range(steps):
            fmu.set("gear_speed", 365.0 * math.sin(2 * math.pi * i / steps) + 20.0 * (i < steps // 2))
            fmu.set("pinion_torque", 163.0 + 20.0 * math.cos(0.01 * i))
            fmu.step(h)
            rows.append(fmu.get_reals(OUTPUTS))
        messages = [m for status, m in fmu.messages if status > 0]
    return np.array(rows), messages


@pytest.mark.slow
def test_every_runtime_gives_the_same_bits(hunting_fmus):
    runs = {key: _dynamic(spec.path) for key, spec in hunting_fmus.items()}
    reference, messages = runs["python"]
    assert messages == []  # no warning: a strict master runs it
    assert np.ptp(reference[:, 0]) > 1e-6  # it does move
    for key, (rows, _) in runs.items():
        assert np.array_equal(rows, reference), key


def _outputs_after_steps(fmu, steps: int, h: float = 1e-5) -> list[list[float]]:
    rows = []
    for _ in range(steps):
        fmu.step(h)
        rows.append(fmu.get_reals(OUTPUTS))
    return rows


@pytest.mark.slow
@pytest.mark.parametrize("runtime", ["python", "native2", "native3"])
def test_a_hunting_state_round_trips_past_the_first_cycle(hunting_fmus, runtime):
    """A state saved at a phase beyond 2 pi (in its hunting period) restores, also serialised, and
    the run continues bit for bit."""
    path = hunting_fmus[runtime].path
    with MeshFMU(path, parameters={"gear_speed": 300.0, "initial_mesh_phase": 100.0}) as fmu:
        for _ in range(50):
            fmu.step(1e-5)
        saved = fmu.get_state()
        blob = fmu.serialize(saved)
        first = _outputs_after_steps(fmu, 20)
        fmu.set_state(saved)
        again = _outputs_after_steps(fmu, 20)
        fmu.set_state(fmu.deserialize(blob))
        third = _outputs_after_steps(fmu, 20)
        assert [m for status, m in fmu.messages if status > 0] == []
    assert first == again == third


@pytest.mark.slow
@pytest.mark.parametrize("runtime", ["python", "native2"])
def test_the_harmonics_of_a_hunting_fmu_are_its_tables(hunting_fmus, runtime):
    with pytest.raises(FMUInitializationError, match="harmonics must be 8 in a hunting-period FMU"):
        MeshFMU(hunting_fmus[runtime].path, parameters={"harmonics": 4})


@pytest.mark.slow
def test_corrupt_hunting_tables_refuse_to_initialise_and_say_which_file(hunting_fmus, tmp_path):
    source = hunting_fmus["python"].path
    broken = tmp_path / "broken.fmu"
    with zipfile.ZipFile(source) as z, zipfile.ZipFile(broken, "w") as out:
        for name in z.namelist():
            data = z.read(name)
            out.writestr(name, data[: len(data) // 2] if name.endswith("_hunting.npy") else data)
    with pytest.raises(FMUInitializationError, match=r"the hunting tables \S+_hunting.npy do not load"):
        MeshFMU(broken)


@pytest.mark.slow
@pytest.mark.parametrize("version", [2, 3])
def test_hunting_sources_compile_cleanly_as_strict_c99(hunting_fmus, tmp_path, version):
    """The knot path (GM_HUNTING_KNOTS > 0) under -std=c99 -pedantic -Wall -Wextra -Werror, with
    every compiler on the machine, as the one-cycle sources are (tests/test_native.py)."""
    with zipfile.ZipFile(hunting_fmus[f"native{version}"].path) as z:
        z.extractall(tmp_path)
    src = tmp_path / "sources"
    assert "#define GM_HUNTING_KNOTS 1600" in (src / "config.h").read_text()
    compilers = {c for c in (find_compiler(), shutil.which("gcc"), shutil.which("clang")) if c}
    assert compilers
    for cc in compilers:
        done = subprocess.run([cc, *CFLAGS, "-Werror", "-I.", "-o", "x.so", *SOURCES[version], "-lm"], cwd=src,
                              capture_output=True, text=True)
        assert done.returncode == 0, f"{cc}: {done.stderr}"


def test_the_hunting_tables_are_deterministic_and_a_few_mb():
    """The same pair gives the same knots and the same digest; B-1.37's period of 50 cycles holds
    1600 knots of 5 values per torque and ETC setting (20 torques by default: 2.56 MB)."""
    from gear_fmu.export.build import _tables_digest, fmu_tables, json_tables

    pair = load_pair("B-1.37", FAULTS)
    a, b = fmu_tables(pair, TORQUE_RANGE, 2), fmu_tables(pair, TORQUE_RANGE, 2)
    assert _tables_digest(a) == _tables_digest(b)
    plain, knots = json_tables(a)
    assert knots is not None and knots.shape == (2, 2, 1600, 5) and np.array_equal(knots, json_tables(b)[1])
    assert plain["hunting"] == {"cycles": 50, "knots_per_cycle": 32, "loose_without_etc": 0}
    assert 20 * knots[:, 0].nbytes == 2_560_000


@pytest.mark.slow
def test_the_direct_sweep_and_info_know_a_hunting_fmu(hunting_fmus, capsys):
    """tables_from_fmu brings a Python hunting FMU's knots along, so the in-process (direct) sweep
    of a study runs it, step for step the FMU's; a native one's knots are in its binary, which the
    direct path says; ``gear-fmu info`` names the period, and both runtimes describe their
    variables alike."""
    from fmpy import read_model_description

    from gear_fmu.cli import main
    from gear_fmu.fmu_info import tables_from_fmu
    from gear_fmu.analysis.sweep import SweepSettings, run_sweep

    settings = SweepSettings(steps=6, fmin=2000.0, fmax=3000.0)
    path = hunting_fmus["python"].path
    tables = tables_from_fmu(path)
    assert tables["hunting"]["etc"].shape == (3, 1600, 5)
    via_fmu, direct = run_sweep(path, 170.0, settings), run_sweep(tables, 170.0, settings, via="direct")
    assert np.array_equal(via_fmu.up.rms, direct.up.rms) and np.array_equal(via_fmu.down.rms, direct.down.rms)
    with pytest.raises(ValueError, match="a native FMU compiles them into its binary"):
        run_sweep(tables_from_fmu(hunting_fmus["native2"].path), 170.0, settings, via="direct")
    assert main(["info", str(path)]) == 0
    assert "hunting period: 50 mesh cycles" in capsys.readouterr().out
    described = [
        {v.name: v.description for v in read_model_description(str(hunting_fmus[k].path)).modelVariables}
        for k in ("python", "native2")
    ]
    assert described[0] == {k: v for k, v in described[1].items() if k in described[0]}  # + Model Exchange's
    assert described[0]["harmonics"].startswith("Mesh orders N of the hunting-period tables (8")


@pytest.mark.slow
def test_a_spall_that_leaves_no_pair_in_contact_without_etc_refuses_that_setting(tmp_path, capsys):
    """Without ETC a spall in single contact leaves no pair in its theoretical interval (K_m = 0:
    free flight at full load, and the band-limited K_m rings below zero there): both runtimes refuse
    etc_enabled = false, naming the positions; with ETC the next pair closes its gap and the
    quasi-static STE follows the hunting STE through the spike."""
    pair = load_pair("B-1.37", {"pinion.spall_tooth": 3, "pinion.spall_diameters": [0.1495, 0.151]})
    fmus = {rt: build_fmu(pair, tmp_path / f"{rt}.fmu", TORQUE_RANGE, 3, runtime=rt).path for rt in ("python", "native")}
    for path in fmus.values():
        with pytest.raises(FMUInitializationError, match=r"etc_enabled = false is not available in this FMU: without "
                                                         r"extended contact no tooth pair carries the load at 25 of"):
            MeshFMU(path, parameters={"etc_enabled": False})
    from gear_fmu.cli import main

    spall = ["--set", "pinion.spall_tooth=3", "--set", "pinion.spall_diameters=[0.1495,0.151]"]
    assert main(["stiffness", "B-1.37", "--period", "hunting", "--no-etc", *spall]) == 2  # the model says the same
    assert capsys.readouterr().err.strip() == (
        "gear-fmu: error: no tooth pair carries the load at 25 of the hunting period's 5000 positions (without ETC a "
        "spall in single contact leaves none in its theoretical interval): the STE is undefined there; leave out --no-etc"
    )
    t, out = _quasi_static(fmus["python"], 20.0, 1.0)
    period = hunting_period(pair, 170.0)
    col = OUTPUTS.index
    assert out[:, col("mesh_stiffness")].min() > 0.5 * out[:, col("mesh_stiffness")].mean()
    spike = np.max(out[:, col("static_transmission_error")]) - pair.half_backlash
    assert spike == pytest.approx(np.max(period.static_transmission_error), rel=0.05)  # 73 um, band-limited


def test_a_long_hunting_period_is_refused_before_any_work(capsys, tmp_path):
    """50/49 teeth repeat after 2450 mesh cycles: at 20 torques the knots would take 125 MB, above
    the 64 MB limit; the message names the size and the remedy."""
    from gear_fmu.cli import main

    args = ["build", "B-1.37", "--set", "gear.teeth=49", "--set", "pinion.runout=1e-5", "-o", str(tmp_path / "x.fmu")]
    assert main(args) == 2
    assert capsys.readouterr().err.strip() == (
        "gear-fmu: error: the hunting-period tables of 50/49 teeth at 20 torques would take 125 MB (limit 64 MB): "
        "build with fewer --torques"
    )
    assert not (tmp_path / "x.fmu").exists()
