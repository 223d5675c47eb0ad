"""The drivetrain example: motor, gear mesh and load FMUs under libcosimpy and fmpy."""

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "drivetrain_cosim.py"


@pytest.fixture(scope="module")
def drivetrain():
    spec = importlib.util.spec_from_file_location("drivetrain_cosim", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def summaries(drivetrain, tmp_path_factory):
    mp = pytest.MonkeyPatch()
    mp.setenv("GEAR_FMU_CACHE", str(tmp_path_factory.mktemp("cache")))
    paths = drivetrain.build_fmus(tmp_path_factory.mktemp("fmus"))
    out = {m: drivetrain.summarize(run(paths), m) for m, run in (("libcosim", drivetrain.run_libcosim), ("fmpy", drivetrain.run_fmpy))}
    mp.undo()
    return out


@pytest.mark.parametrize("master", ["libcosim", "fmpy"])
def test_steady_state_speed_ratio_and_power_balance(summaries, master):
    s = summaries[master]
    assert s["speed_ratio"] == pytest.approx(50 / 25, rel=1e-4)
    assert abs(s["power_balance_error"]) < 5e-3
    # closed-form steady state: 2 T_stall (1 - 2 w_g / w_0) = c w_g + T_c  ->  w_g = 120 rad/s, T_m = 80 N.m
    assert s["gear_speed"] == pytest.approx(120.0, rel=2e-3)
    assert s["motor_power"] == pytest.approx(80.0 * 240.0, rel=3e-3)
    assert abs(s["mesh_loss_power"]) < 1e-3 * s["motor_power"]


def test_libcosim_runs_the_native_mesh_with_the_same_results(drivetrain, tmp_path_factory):
    """The native mesh FMU in the same libcosim system: the same trajectory as the PythonFMU mesh."""
    mp = pytest.MonkeyPatch()
    mp.setenv("GEAR_FMU_CACHE", str(tmp_path_factory.mktemp("cache_native")))
    folder = tmp_path_factory.mktemp("fmus_native")
    series = {rt: drivetrain.run_libcosim(drivetrain.build_fmus(folder, rt), stop_time=0.05) for rt in ("python", "native")}
    mp.undo()
    for name in drivetrain.SIGNALS:
        py, nat = series["python"][name], series["native"][name]
        scale = np.max(np.abs(py))
        assert np.max(np.abs(py - nat)) <= 1e-12 * scale, name
    # and it is a real transient, not a constant: the motor spins up from rest
    assert series["native"]["gear_speed"][-1] > 10 * abs(series["native"]["gear_speed"][1])


def test_both_masters_agree(summaries):
    a, b = summaries["libcosim"], summaries["fmpy"]
    for key in ("speed_ratio", "motor_power", "load_power", "gear_torque", "dte_mean"):
        assert a[key] == pytest.approx(b[key], rel=1e-6)


def test_cli_json_keys(drivetrain, capsys, tmp_path, monkeypatch):
    monkeypatch.setenv("GEAR_FMU_CACHE", str(tmp_path / "cache"))
    assert drivetrain.main(["--master", "fmpy", "--json", "--out", str(tmp_path / "fmus")]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("master", "speed_ratio", "motor_power", "load_power", "mesh_loss_power"):
        assert key in out
