"""The drivetrain example: motor, gear mesh and load FMUs under libcosimpy and fmpy, with the
transient energy audit and the system's mesh mode, in both mass models and both runtimes."""

import importlib.util
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.slow  # pytest -m 'not slow' leaves it out (README)

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "drivetrain_cosim.py"


@pytest.fixture(scope="module")
def drivetrain():
    spec = importlib.util.spec_from_file_location("drivetrain_cosim", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def paths(drivetrain, tmp_path_factory):
    mp = pytest.MonkeyPatch()
    mp.setenv("GEAR_FMU_CACHE", str(tmp_path_factory.mktemp("cache")))
    folder = tmp_path_factory.mktemp("fmus")
    out = {rt: drivetrain.build_fmus(folder, rt) for rt in ("python", "native")}
    mp.undo()
    return out


@pytest.fixture(scope="module")
def runs(drivetrain, paths):
    """(series, summary) of the full transient for the cases the tests compare. The paper mass model
    runs on the native FMUs (the same trajectories as the Python ones, bit for bit: see below)."""
    cases = {("libcosim", "pinion", "python"), ("fmpy", "pinion", "python"), ("libcosim", "paper", "native"),
             ("libcosim", "pinion", "native")}
    return {case: drivetrain.run(paths[case[2]], case[0], case[1]) for case in cases}


@pytest.mark.parametrize("master", ["libcosim", "fmpy"])
def test_steady_states_against_the_closed_form(runs, master):
    """2 T_stall (1 - 2 w_g / w_0) = c w_g + T_c: w_g = 120 rad/s before the load step, 100 rad/s
    and T_m w_p = 100 N.m x 200 rad/s after it. A wrong base-radius ratio in gear_torque or
    pinion_speed, or a mesh that does not carry the load, moves these by far more than the bounds."""
    s = runs[(master, "pinion", "python")][1]
    assert s["before_step"]["speed_ratio"] == pytest.approx(2.0, rel=1e-4)
    assert s["after_step"]["speed_ratio"] == pytest.approx(2.0, rel=1e-4)
    assert s["before_step"]["gear_speed"] == pytest.approx(120.0, rel=3e-3)  # 5 time constants after start
    assert s["after_step"]["gear_speed"] == pytest.approx(100.0, rel=1e-3)
    assert s["after_step"]["motor_power"] == pytest.approx(100.0 * 200.0, rel=2e-3)


@pytest.mark.parametrize("master", ["libcosim", "fmpy"])
def test_transient_energy_balance_closes_with_the_pinion_mass_model(runs, master):
    """Over a start-up from rest and a load step: motor work = load work + mesh dissipation +
    kinetic change (pinion with rotor, load) + potential change, to 0.5 % of the motor work.

    Each term comes from the FMU that owns it, so the balance is not an identity: it fails when an
    inertia is counted twice or not at all (the paper mass model keeps the gear inertia in m_e while
    the load holds it as well, and leaves the pinion's out of the rigid motion: its error is 15 times
    larger, see the next test), when the mesh's -J_p R_bg / R_bp^2 w_g' term is missing (the
    same), or when the coupling step is too coarse (2.7e-3 at 4e-5 s, README's step study). The
    mesh dissipation here is only 0.02 % of the motor work, too small for this balance to check it:
    ``test_mesh_dissipation_matches_the_recorded_dte_rate`` does.
    """
    e = runs[(master, "pinion", "python")][1]["energy"]
    assert e["motor_work"] > 6000.0 and e["kinetic_change"] > 250.0  # a real transient
    assert abs(e["balance_error"]) < 5e-3
    # what is left is the coupling's interface error and the parametric work of K_m(t): below 0.05 %
    assert abs(e["balance_error"]) < 5e-4


def test_paper_mass_model_does_not_conserve_the_drivetrains_energy(runs):
    pinion = runs[("libcosim", "pinion", "python")][1]["energy"]["balance_error"]
    paper = runs[("libcosim", "paper", "native")][1]["energy"]["balance_error"]
    assert abs(paper) > 10 * abs(pinion)


@pytest.mark.parametrize("master", ["libcosim", "fmpy"])
def test_mesh_dissipation_matches_the_recorded_dte_rate(runs, master):
    """mesh_dissipated_energy (the FMU's RK4 quadrature of c q'^2) against c <q'^2> of the DTE
    rate recorded at every communication point (trapezoid), within 1 %: a wrong damping, a factor
    in the quadrature or dissipation counted while it should not would show far above that."""
    e = runs[(master, "pinion", "python")][1]["energy"]
    assert e["mesh_dissipation"] > 0.5
    assert e["sampled_dissipation"] == pytest.approx(e["mesh_dissipation"], rel=1e-2)


def test_doubling_the_damping_changes_the_dissipation_the_audit_checks(drivetrain, paths, runs):
    """zeta 0.04 -> 0.08 on the paper's Eq. 3.7 mesh (no unloaded transmission error): the
    dissipation moves by more than 10 times the 1 % the c <q'^2> check allows (not by 2x: much of it
    is ring-down energy, fixed by the excitation, and near the super-harmonic resonances the
    response falls as c rises), still matches c <q'^2> and the balance still closes. With epsilon
    (the default) the STE excites less than W / K_m alone, the loss drops from 1.26 to 0.85 J and is
    ring-down energy almost entirely: doubling zeta moves it by 2 % only, so it could not show here
    that the audit sees the damping; both balances close all the same (the other tests). The two
    runs use the native FMUs, whose trajectories are the Python ones bit for bit (see below), and
    only the transient the audit reads."""
    paper = {"unloaded_error_enabled": False}

    def energy(mesh):
        system = drivetrain.drivetrain(paths["native"], "pinion", mesh=mesh)
        return drivetrain.energy_audit(drivetrain.simulate(system, "libcosim"))

    base, double = energy(paper), energy({"damping_ratio": 0.08, **paper})
    assert abs(double["mesh_dissipation"] / base["mesh_dissipation"] - 1) > 0.1
    for e in (base, double, runs[("libcosim", "pinion", "python")][1]["energy"]):
        assert e["sampled_dissipation"] == pytest.approx(e["mesh_dissipation"], rel=1e-2)
        assert abs(e["balance_error"]) < 5e-3


@pytest.mark.parametrize("master", ["libcosim", "fmpy"])
def test_mesh_mode_lands_on_the_two_inertia_model(runs, master):
    """Ring-down at standstill with the pinion (and rotor) in the mesh FMU and J_L = 0.05 kg.m2 in
    the load: f = sqrt(K0 (R_bp^2 / J_p + R_bg^2 / J_L)) / 2 pi = 2681 Hz, within 0.5 % (zeta = 0.04
    lowers the damped frequency by 0.08 %; the coupling step adds less than 0.1 %). The paper mass
    model rings at sqrt(K0 / m_e) with the gear body's inertia instead, 26 % higher."""
    s = runs[(master, "pinion", "python")][1]
    assert s["lumped_mode_frequency"] == pytest.approx(2681.0, rel=1e-3)
    assert s["mesh_mode_frequency"] == pytest.approx(s["lumped_mode_frequency"], rel=5e-3)
    if master == "libcosim":
        paper = runs[("libcosim", "paper", "native")][1]
        assert paper["mesh_mode_frequency"] / paper["lumped_mode_frequency"] > 1.2


def test_paper_and_pinion_models_agree_when_the_load_holds_only_the_gear_body(drivetrain, paths):
    """With J_L = J_g the two-inertia model is the paper's f_n = sqrt(K0 / m_e) / 2 pi. The pinion
    model co-simulated with such a load and the paper model agree within 0.3 %, both within 0.5 %
    of f_n. The step is 2e-6 s: the gear now swings as much as the pinion, and the one-step delay
    of the explicit coupling lowers the frequency by 6 % at 1e-5 s, 0.3 % at 5e-6 s (README)."""
    from gear_fmu.fmu_info import tables_from_fmu

    jg = tables_from_fmu(paths["python"]["mesh"])["gear_inertia"]
    pinion = drivetrain.mesh_mode(paths["python"], "libcosim", "pinion", step=2e-6, load_inertia=jg)
    paper = drivetrain.mesh_mode(paths["python"], "libcosim", "paper", step=2e-6, load_inertia=jg)
    assert pinion["simulated"] == pytest.approx(paper["simulated"], rel=3e-3)
    for r in (pinion, paper):
        assert r["simulated"] == pytest.approx(r["lumped"], rel=5e-3)


def test_native_mesh_gives_the_same_transient(runs, drivetrain):
    """The native mesh FMU in the same libcosim system, pinion mass model: the same trajectory and
    energies as the PythonFMU mesh, to 1e-12 of each signal's scale."""
    py, nat = runs[("libcosim", "pinion", "python")][0], runs[("libcosim", "pinion", "native")][0]
    for name in py:
        scale = np.nanmax(np.abs(py[name])) or 1.0
        assert np.nanmax(np.abs(py[name] - nat[name])) <= 1e-12 * scale, name


def test_both_masters_agree(runs):
    a, b = (runs[(m, "pinion", "python")][1] for m in ("libcosim", "fmpy"))
    for phase in ("before_step", "after_step"):
        for key in ("speed_ratio", "motor_power", "gear_torque", "dte_mean"):
            assert a[phase][key] == pytest.approx(b[phase][key], rel=1e-5)
    assert a["energy"]["motor_work"] == pytest.approx(b["energy"]["motor_work"], rel=1e-4)


def test_json_contract_and_stdout_is_only_json_with_libcosim(tmp_path):
    env = dict(__import__("os").environ, GEAR_FMU_CACHE=str(tmp_path / "cache"))
    done = subprocess.run([sys.executable, str(EXAMPLE), "--master", "libcosim", "--json", "--stop-time", "0.02",
                           "--mass-model", "pinion", "--runtime", "native", "--out", str(tmp_path / "fmus")],
                          capture_output=True, text=True, env=env, timeout=600)
    assert done.returncode == 0, done.stderr[-500:]
    out = json.loads(done.stdout)
    assert out["master"] == "libcosim" and out["mass_model"] == "pinion"
    assert set(out["energy"]) >= {"motor_work", "load_work", "mesh_dissipation", "kinetic_change", "potential_change",
                                  "balance_error"}
    assert math.isfinite(out["mesh_mode_frequency"]) and out["lumped_mode_frequency"] == pytest.approx(2681.0, rel=1e-3)
    assert "[debug]" not in done.stderr and "[info]" not in done.stderr
    assert "runs backwards" not in done.stderr  # a start from rest is no reversal (issue 20)


def test_without_libcosimpy_the_example_falls_back_to_fmpy(drivetrain, capsys, tmp_path, monkeypatch):
    monkeypatch.setenv("GEAR_FMU_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(drivetrain, "libcosim_available", lambda: False)
    assert drivetrain.main(["--master", "libcosim", "--json", "--stop-time", "0.01", "--out", str(tmp_path / "fmus")]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["master"] == "fmpy"
    assert captured.err.strip() == ("drivetrain: libcosimpy is not installed (pip install '.[cosim]'); "
                                    "running the fmpy master instead")


def test_bad_step_is_a_one_line_usage_error(drivetrain, capsys):
    with pytest.raises(SystemExit) as done:
        drivetrain.main(["--step", "0"])
    assert done.value.code == 2 and "--step must be in (0, 1e-3] s" in capsys.readouterr().err


def test_a_users_pair_runs_to_the_closed_form_of_its_own_ratio(drivetrain, tmp_path_factory):
    """--pair fzg-c (z 16/24, r = 1.5): the drivetrain around a pair that is not the 2:1 reducer.
    Its steady state is the closed form of its own ratio, w_g = (r T_stall - T_c) / (c + r^2 T_stall
    / w_0) with w_p = r w_g: after the load step 92.3 rad/s, not the reducer's 100, under fmpy from a
    start at rest (its lower r^2 T_stall / w_0 settles it more slowly: 0.11 % off 0.17 s after the step)."""
    mp = pytest.MonkeyPatch()
    mp.setenv("GEAR_FMU_CACHE", str(tmp_path_factory.mktemp("own-cache")))
    try:
        paths = drivetrain.build_fmus(tmp_path_factory.mktemp("own"), "python", "fzg-c")
    finally:
        mp.undo()
    assert drivetrain.mesh_ratio(paths) == 1.5
    series = drivetrain.simulate(drivetrain.drivetrain(paths, "pinion"), "fmpy")
    s = drivetrain.steady(series, drivetrain.STEADY["after"])  # 0.17 s after the load step: settled
    load = drivetrain.LOAD["load_step_torque"]
    expected = drivetrain.closed_form_gear_speed(load, 1.5)
    assert abs(expected / drivetrain.closed_form_gear_speed(load) - 1) > 0.05  # against 0.2 %: not the reducer's
    assert s["speed_ratio"] == pytest.approx(1.5, rel=1e-4)
    assert s["gear_speed"] == pytest.approx(expected, rel=2e-3)
