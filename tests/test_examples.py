"""The figure scripts of the n-pair load sharing run and write their PNGs (non-interactive backend)."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow  # pytest -m 'not slow' leaves it out (README)

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run_example(name, tmp_path, share_kernel=False, args=()):
    """Run an example with a fresh FMU cache; ``share_kernel``: with this session's compiled numba
    kernel (its cache folder), so the example does not compile it again (about 20 s here)."""
    import os

    png = tmp_path / f"{name}.png"
    env = dict(os.environ, GEAR_FMU_CACHE=str(tmp_path / "cache"), MPLBACKEND="Agg")
    if share_kernel:
        from gear_fmu.runtime.kernel_loader import _kernel_cache_roots

        env["GEAR_FMU_KERNEL_CACHE"] = next(iter(_kernel_cache_roots()))
    done = subprocess.run([sys.executable, str(EXAMPLES / f"{name}.py"), "-o", str(png), *args], capture_output=True,
                          text=True, timeout=300, cwd=EXAMPLES, env=env)
    assert done.returncode == 0, done.stderr
    assert png.stat().st_size > 20_000
    return done.stdout


def test_fig_5_9_runs_in_triple_contact(tmp_path):
    out = run_example("fig_5_9_b175_340", tmp_path)
    ecr, k0, fn = (float(v) for v in re.search(r"ECR ([\d.]+), K0 ([\d.e+]+) N/m, f_n ([\d.]+) Hz", out).groups())
    assert 2.0 < ecr < 2.05 and 2.8e8 < k0 < 2.95e8 and 2900 < fn < 3200


def test_fig_harris_map_minima_move_up_with_the_relief(tmp_path):
    out = run_example("fig_harris_map", tmp_path)
    best = [float(t) for t in re.findall(r"um at (\d+) N.m \(", out)]  # the exact contact's minima
    rule = [float(t) for t in re.findall(r"rule: [\d.]+ um at (\d+) N.m", out)]  # the conjugate rule's
    assert len(best) == 4 and best == sorted(best) and len(set(best)) == 4
    assert len(rule) == 4 and all(abs(a - b) <= 20.0 for a, b in zip(best, rule))  # a long relief is gentle


@pytest.mark.parametrize("name", ["fig_load_sharing", "fig_contact_ratio"])
def test_figures_with_three_loaded_pairs(tmp_path, name):
    run_example(name, tmp_path)


def test_fig_dynamic_harris_relief_calms_the_resonance_only_with_epsilon(tmp_path):
    """The relief's dynamic benefit needs the unloaded transmission error: at 200 N.m the relieved
    pair's resonance is a fraction of the unmodified one's (measured 1.8 against 20.8 um), and the
    FMU without epsilon (the paper's Eq. 3.7) gave a ten times stronger one (19.6 um)."""
    out = run_example("fig_dynamic_harris", tmp_path)
    rows = {float(t): (float(a), float(b), float(c)) for t, a, b, c in re.findall(
        r"T = (\d+) N.m: peak A_rms unmodified ([\d.]+) um, relief ([\d.]+) um, relief without epsilon ([\d.]+) um", out)}
    assert len(rows) == 9
    plain, relief, without = rows[200.0]
    assert relief < 0.2 * plain and without > 5 * relief
    assert all(rows[t][1] > rows[t + 20][1] for t in (120.0, 140.0, 160.0, 180.0))  # falls towards the design load


def test_fig_tooth_faults_shows_the_shaft_orders_and_sidebands(tmp_path):
    """A run-out of F_r gives order 1 at F_r / 2; a pitch error excites the shaft orders; the
    sidebands around the mesh order 50 grow with a spall's length and a root crack's depth."""
    out = run_example("fig_tooth_faults", tmp_path)
    rows = {label: [float(v) for v in values] for label, *values in re.findall(
        r"^(.+?): order 1 ([\d.]+) um, order 2 ([\d.]+) um, sidebands 49/51 ([\d.]+)/([\d.]+) um", out, re.M)}
    assert rows["pinion F_r = 20 µm"][0] == pytest.approx(10.0, abs=1e-3)
    pitch = rows["5 µm on pinion tooth 25"]
    assert pitch[0] > 0.1 and pitch[1] > 0.1  # the impulse's shaft orders
    spalls = [rows[f"spall of {mm} mm on pinion tooth 25"] for mm in ("0.5", "1", "1.5")]
    assert spalls[0][2] < spalls[1][2] < spalls[2][2] and spalls[0][3] < spalls[1][3] < spalls[2][3]
    cracks = [values for label, values in rows.items() if label.startswith("crack of")]
    assert len(cracks) == 3  # a root crack 25, 50, 75 % of the way to the centre line: growing sidebands
    assert cracks[0][2] < cracks[1][2] < cracks[2][2] and cracks[0][3] < cracks[1][3] < cracks[2][3]


def test_fig_crack_sweep_sidebands_grow_with_the_crack_and_match_the_static_ste(tmp_path):
    """The stepped sweep of the cracked pair through its hunting-period FMU: the healthy teeth have
    no sidebands; the crack's first sidebands grow with its depth; and at 500 Hz,
    nearly quasi-static (f / f_n = 0.17), they are the loaded STE's of model.hunting (measured
    +3.6 % and +4.9 %, the dynamic amplification 1 / (1 - (f / f_n)^2) = 1.03 and the DTE's own
    response)."""
    out = run_example("fig_crack_sweep", tmp_path)
    rows = re.findall(
        r"(healthy teeth|crack \d+% of the way, q = [\d.]+ mm): sidebands 49/51 rms max ([\d.e+-]+) um at f_m = \d+ Hz, "
        r"at 500 Hz ([\d.e+-]+) um \(static STE ([\d.e+-]+) um\)", out)
    assert [r[0].split(",")[0] for r in rows] == ["healthy teeth", "crack 50% of the way", "crack 75% of the way"]
    (_, healthy, _, _), (_, half, half_500, half_static), (_, deep, deep_500, deep_static) = [
        (r[0], *map(float, r[1:])) for r in rows]
    assert healthy < 1e-5 and 1e-3 < half < deep  # um
    assert 1.0 < half_500 / half_static < 1.08 and 1.0 < deep_500 / deep_static < 1.08


def test_fig_response_finds_the_sweeps_jumps_at_its_folds_over_torque(tmp_path):
    """At every torque the stepped sweep's jumps (up and down) lie just past a fold of the
    continuation in the sweep's direction: the first frequency that shows the new amplitude is at
    most one and a half sweep steps (7.5 Hz) beyond the fold."""
    from gear_fmu.analysis.study import warm_kernel

    warm_kernel()  # compiled once in this session's kernel cache, which the example then loads
    out = run_example("fig_response", tmp_path, share_kernel=True)
    rows = re.findall(r"T = ([\d.]+) N.m: folds at ([\d., ]+) Hz; sweep jumps up ([\d., -]+), down ([\d., -]+) Hz", out)
    assert len(rows) == 6
    step = 3000.0 / 599
    for _, folds, up, down in rows:
        folds = [float(f) for f in folds.split(",")]
        up_jumps = [float(f) for f in up.split(",") if f.strip() != "-"]
        down_jumps = [float(f) for f in down.split(",") if f.strip() != "-"]
        assert up_jumps and down_jumps
        assert all(any(0 < j - f <= 1.5 * step for f in folds) for j in up_jumps), (folds, up_jumps)
        assert all(any(0 < f - j <= 1.5 * step for f in folds) for j in down_jumps), (folds, down_jumps)


def test_fig_fzg_c_runs_through_both_runtimes_bit_for_bit(tmp_path):
    """FZG C end to end: the stiffness at LS 6 and LS 9, and the sweep at LS 9 through the Python and
    the native FMU (the script exits 1 where they differ). K0 per face width against ISO 6336-1's
    c_gamma_alpha of a solid steel pair, about 20 N/(mm um), as a magnitude."""
    out = run_example("fig_fzg_c", tmp_path, share_kernel=True)
    assert "python and native sweeps bit-identical: True" in out
    k0 = {stage: float(v) for stage, v in re.findall(r"(LS \d) \([\d.]+ N.m\): K0 ([\d.e+]+) N/m", out)}
    assert set(k0) == {"LS 6", "LS 9"} and k0["LS 6"] < k0["LS 9"]
    assert 15.0 < k0["LS 9"] / 0.014 / 1e9 < 25.0
    peak, fn = (float(v) for v in re.search(r"python FMU: peak A_rms [\d.]+ um at (\d+) Hz \(f_n (\d+) Hz\)", out).groups())
    assert 0.8 * fn < peak < 1.05 * fn  # the softening primary resonance, just below f_n


USER_PAIR = """name = "user-30-45"
module = 0.0025
pressure_angle = 20.0
face_width = 0.025
youngs_modulus = 206.8e9
poisson_ratio = 0.3
density = 7850.0
tip_clearance = 0.25
rack_tip_radius = 0.38
half_backlash = 1.0e-5
damping_ratio = 0.04

[pinion]
teeth = 30
addendum = 1.0
bore_radius = 0.015

[gear]
teeth = 45
addendum = 1.0
bore_radius = 0.02
"""


def test_a_users_pair_file_runs_through_the_examples_that_take_one(tmp_path):
    """A pair file of the user's own (30/45 teeth, module 2.5 mm: f_n about 5.7 kHz, twice B-1.37's)
    through fig_response and run_up with --pair: the figures are drawn over its own frequencies, so
    the folds and the run-up's jump lie near its own f_n, not near B-1.37's 2.9 kHz."""
    import math

    from gear_fmu.analysis.sweep import table_natural_frequency
    from gear_fmu.export.build import fmu_tables
    from model import load_pair

    pair_file = tmp_path / "user.toml"
    pair_file.write_text(USER_PAIR)
    tables = fmu_tables(load_pair(pair_file))
    fn = table_natural_frequency(tables, tables["nominal_torque"])
    assert 5000 < fn < 6500
    out = run_example("fig_response", tmp_path, args=("--pair", str(pair_file)))
    folds = [float(f) for line in re.findall(r"folds at ([\d., ]+) Hz", out) for f in line.split(", ")]
    assert folds and max(folds) > 0.85 * fn and all(f < 1.2 * fn for f in folds)
    out = run_example("run_up", tmp_path, args=("--pair", str(pair_file), "--rate", "3000"))
    jump, swept = (float(v) for v in re.search(r"order 1 jumps at (\d+) Hz \(stepped sweep (\d+) Hz", out).groups())
    assert 0.85 * fn < swept < fn and math.isclose(jump, swept, rel_tol=0.05)
    assert "error" in subprocess.run([sys.executable, str(EXAMPLES / "run_up.py"), "--pair", str(tmp_path / "none.toml")],
                                     capture_output=True, text=True, cwd=EXAMPLES).stderr

