"""The figure scripts of the n-pair load sharing run and write their PNGs (non-interactive backend)."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run_example(name, tmp_path):
    import os

    png = tmp_path / f"{name}.png"
    env = dict(os.environ, GEAR_FMU_CACHE=str(tmp_path / "cache"), MPLBACKEND="Agg")
    done = subprocess.run([sys.executable, str(EXAMPLES / f"{name}.py"), "-o", str(png)], capture_output=True,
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
    best = [float(t) for t in re.findall(r"at (\d+) N.m", out)]
    assert len(best) == 4 and best == sorted(best) and len(set(best)) == 4


@pytest.mark.parametrize("name", ["fig_load_sharing", "fig_contact_ratio"])
def test_figures_with_three_loaded_pairs(tmp_path, name):
    run_example(name, tmp_path)
