"""The run-up example: a gear-speed ramp through the FMU, order tracking against the stepped sweep."""

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.slow  # pytest -m 'not slow' leaves it out (README)

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "run_up.py"


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    import sys

    sys.path.insert(0, str(EXAMPLE.parent))
    spec = importlib.util.spec_from_file_location("run_up", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    mp = pytest.MonkeyPatch()
    mp.setenv("GEAR_FMU_CACHE", str(tmp_path_factory.mktemp("cache")))
    out = {}
    for rate in (1000.0, 3000.0):
        png = tmp_path_factory.mktemp("png") / "run_up.png"
        import contextlib
        import io

        buffer = io.StringIO()
        with contextlib.redirect_stdout(buffer):
            assert module.main(["--rate", str(rate), "--json", "-o", str(png)]) == 0
        out[rate] = json.loads(buffer.getvalue())
        assert png.stat().st_size > 50_000
    mp.undo()
    return out


def test_order_tracking_agrees_with_the_stepped_sweep_away_from_the_jump(runs):
    """Orders 1-3 of the ramp against the stepped sweep's A_1..A_3 where the response is quasi-static
    (below 2.4 kHz and above 2.8 kHz, clear of the jump at 2.6 kHz): within 5 % of the order-1 peak."""
    r = runs[1000.0]
    f, a = np.array(r["order_frequency"]), np.array(r["order_amplitudes"])
    fs, s = np.array(r["sweep_frequency"]), np.array(r["sweep_amplitudes"])
    away = ((f > 550) & (f < 2400)) | ((f > 2800) & (f < 3450))
    scale = s[:, 0].max()
    for k in range(3):
        assert np.max(np.abs(a[away, k] - np.interp(f[away], fs, s[:, k]))) < 0.05 * scale


def test_the_ramp_shifts_the_jump_up_with_its_rate(runs):
    """The slow ramp jumps where the stepped sweep does (within its 25 Hz grid); the faster ramp jumps later."""
    slow, fast = runs[1000.0], runs[3000.0]
    assert abs(slow["ramp_jump_frequency"] - slow["sweep_jump_frequency"]) <= 25.0
    assert fast["ramp_jump_frequency"] > slow["ramp_jump_frequency"] + 5.0
