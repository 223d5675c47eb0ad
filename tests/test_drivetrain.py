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
def test_steady_state_against_the_closed_form(summaries, master):
    """Speed ratio and the coupled steady state: 2 T_stall (1 - 2 w_g / w_0) = c w_g + T_c gives
    w_g = 120 rad/s and T_m w_p = 80 N.m x 240 rad/s. A wrong base-radius ratio in gear_torque or
    pinion_speed, or a mesh that does not carry the load, moves these by far more than the bounds."""
    s = summaries[master]
    assert s["speed_ratio"] == pytest.approx(50 / 25, rel=1e-4)
    assert s["gear_speed"] == pytest.approx(120.0, rel=2e-3)
    assert s["motor_power"] == pytest.approx(80.0 * 240.0, rel=3e-3)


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
    for key in ("master", "speed_ratio", "motor_power", "load_power", "closed_form_gear_speed", "closed_form_motor_power"):
        assert key in out
    assert out["closed_form_gear_speed"] == 120.0 and out["closed_form_motor_power"] == pytest.approx(19200.0)


def test_json_stdout_is_only_json_with_libcosim(tmp_path):
    """libcosim logs at warning level to stderr: --json output parses as it is."""
    import subprocess
    import sys

    env = dict(__import__("os").environ, GEAR_FMU_CACHE=str(tmp_path / "cache"))
    done = subprocess.run([sys.executable, str(EXAMPLE), "--master", "libcosim", "--json", "--out", str(tmp_path / "fmus")],
                          capture_output=True, text=True, env=env, timeout=600)
    assert done.returncode == 0, done.stderr[-500:]
    assert json.loads(done.stdout)["master"] == "libcosim"
    assert "[debug]" not in done.stderr and "[info]" not in done.stderr


def test_without_libcosimpy_the_example_falls_back_to_fmpy(drivetrain, capsys, tmp_path, monkeypatch):
    monkeypatch.setenv("GEAR_FMU_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(drivetrain, "libcosim_available", lambda: False)
    assert drivetrain.main(["--master", "libcosim", "--json", "--out", str(tmp_path / "fmus")]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["master"] == "fmpy"
    assert captured.err.strip() == ("drivetrain: libcosimpy is not installed (pip install '.[cosim]'); "
                                    "running the fmpy master instead")
