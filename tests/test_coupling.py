"""The coupling layout of the mesh FMU: both shaft speeds in, both mesh torques out.

* Both runtimes: the same variables, and the same bits for the same input history (the PythonFMU
  slave is the reference, gear_fmu/native/coupling.c its twin).
* Closed forms: the static start balances the load torque on both shafts, a speed difference
  integrates into the DTE exactly, mesh_phase is z_g gear_angle reduced to one cycle.
* Between two shaft models (examples/coupling_drivetrain.py) the co-simulation converges to the
  one-ODE reference of the same machine, integrated independently by DOP853: in Model Exchange as
  one ODE, iterated at 1e-5 s, and with the speeds held at first order in the step.
* A strict master (every call OK, nothing logged above OK) runs it from rest, in both interfaces.
* Bad parameters and inputs are errors naming the quantity; the build refuses what it cannot make.
"""

from __future__ import annotations

import importlib.util
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from gear_fmu.export.build import build_fmu, fmu_tables
from gear_fmu.export.cache import cached_fmu
from gear_fmu.export.native_export import find_compiler
from gear_fmu.systems.host import FMUInitializationError, MeshFMU
from model import load_pair

needs_compiler = pytest.mark.skipif(find_compiler() is None, reason="no C compiler on this machine")
EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
PAIR, RANGE, TORQUES = "B-1.37", (10.0, 300.0), 12
OUTPUTS = [
    "pinion_torque",
    "gear_torque",
    "mesh_force",
    "dte",
    "dte_rate",
    "mesh_stiffness",
    "mesh_phase",
    "gear_angle",
    "contact_state",
    "unloaded_transmission_error",
]


@pytest.fixture(scope="module")
def couplings():
    if find_compiler() is None:
        pytest.skip("no C compiler on this machine")
    pair = load_pair(PAIR)
    return {rt: cached_fmu(pair, RANGE, TORQUES, runtime=rt, ports="coupling") for rt in ("python", "native")}


@pytest.fixture(scope="module")
def tables():
    return fmu_tables(load_pair(PAIR), RANGE, TORQUES)


@pytest.fixture(scope="module")
def example():
    spec = importlib.util.spec_from_file_location("coupling_drivetrain", EXAMPLES / "coupling_drivetrain.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _history(ratio: float, steps: int = 3000) -> np.ndarray:
    """(pinion_speed, gear_speed, load_torque) per step: a run-up from rest, a load change, a speed
    reversal through zero and a slip between the shafts that opens the backlash."""
    t = np.arange(steps) * 1e-5
    gear = np.interp(t, [0, 0.01, 0.02, 0.025, 0.03], [0, 80, 80, -30, -30])
    slip = 3.0 * np.sin(2 * math.pi * 300 * t) * (t > 0.012)  # rad/s: a DTE swing of about 50 um
    torque = np.interp(t, [0, 0.005, 0.015, 0.03], [0, 120, 250, 60])
    return np.column_stack([ratio * gear + slip, gear, torque])


def _drive(path, history, parameters=None) -> np.ndarray:
    rows = []
    with MeshFMU(path, parameters=parameters or {}) as fmu:
        rows.append(fmu.get_reals(OUTPUTS))
        for wp, wg, torque in history:
            fmu.set("pinion_speed", wp)
            fmu.set("gear_speed", wg)
            fmu.set("load_torque", torque)
            fmu.step(1e-5)
            rows.append(fmu.get_reals(OUTPUTS))
    return np.array(rows)


def test_both_runtimes_declare_the_same_variables_with_units(couplings):
    described = {rt: read_model_description(str(p)) for rt, p in couplings.items()}
    python, native = (
        {v.name: (v.causality, v.variability, v.unit) for v in d.modelVariables} for d in described.values()
    )
    assert {k: v for k, v in native.items() if k in python} == python
    assert set(native) - set(python) == {"der(dte)", "der(gear_angle)"}  # Model Exchange's
    assert {k for k, v in python.items() if v[0] == "input"} == {"pinion_speed", "gear_speed", "load_torque"}
    assert python["pinion_torque"][0] == python["gear_torque"][0] == "output"
    assert all(v[2] for k, v in python.items() if k not in ("damping_ratio", "harmonics", "contact_state"))
    for path in couplings.values():
        assert validate_fmu(str(path)) == []
    assert described["native"].modelExchange is not None


def test_both_runtimes_give_the_same_bits(couplings, tables):
    history = _history(tables["teeth_gear"] / tables["teeth_pinion"])
    runs = {rt: _drive(p, history, {"harmonics": 6.0, "initial_mesh_phase": 0.4}) for rt, p in couplings.items()}
    assert np.array_equal(runs["python"], runs["native"])
    contact = runs["native"][:, OUTPUTS.index("contact_state")]
    assert {1.0, 0.0}.issubset(set(contact))  # the slip opened the backlash: the test covers N(u) = 0


def test_the_static_start_balances_the_load_and_a_speed_difference_is_the_dte_rate(couplings, tables):
    torque = 170.0
    rp, rg, zg = tables["base_radius_pinion"], tables["base_radius_gear"], tables["teeth_gear"]
    with MeshFMU(couplings["native"], parameters={"load_torque": torque, "initial_mesh_phase": 1.0}) as fmu:
        start = dict(zip(OUTPUTS, fmu.get_reals(OUTPUTS)))
        # at rest the elastic force carries the load: T on the pinion, (R_bg / R_bp) T on the gear
        assert start["pinion_torque"] == pytest.approx(-torque, rel=1e-12)
        assert start["gear_torque"] == pytest.approx(torque * rg / rp, rel=1e-12)
        assert start["gear_angle"] == 0.0 and start["mesh_phase"] == 1.0
        wp, wg, h, steps = 201.0, 100.0, 1e-5, 50
        fmu.set("pinion_speed", wp)
        fmu.set("gear_speed", wg)
        for _ in range(steps):
            fmu.step(h)
        end = dict(zip(OUTPUTS, fmu.get_reals(OUTPUTS)))
    assert end["dte_rate"] == pytest.approx(rp * wp - rg * wg, rel=1e-12)
    assert end["dte"] - start["dte"] == pytest.approx(steps * h * (rp * wp - rg * wg), rel=1e-9)
    assert end["gear_angle"] == pytest.approx(steps * h * wg, rel=1e-12)
    assert end["mesh_phase"] == pytest.approx(math.fmod(1.0 + zg * steps * h * wg, 2 * math.pi), abs=1e-9)


def test_the_quasi_static_force_is_the_mesh_fmus_at_the_same_dte(couplings, tables):
    """At the same DTE, phase and torque the coupling's elastic force is the torque layout's
    K_m N(q - epsilon): both FMUs' static starts agree (q from one, the force from the other)."""
    torque = 220.0
    mesh = build_fmu(
        PAIR,
        Path(couplings["native"]).with_name("mesh-for-coupling.fmu"),
        RANGE,
        TORQUES,
        runtime="native",
        tables=tables,
    ).path
    with MeshFMU(mesh, parameters={"pinion_torque": torque, "gear_speed": 0.0, "initial_mesh_phase": 2.0}) as fmu:
        dte, stiffness = fmu.get_reals(["dte", "mesh_stiffness"])
    with MeshFMU(couplings["native"], parameters={"load_torque": torque, "initial_mesh_phase": 2.0}) as fmu:
        q, k, force = fmu.get_reals(["dte", "mesh_stiffness", "mesh_force"])
    assert q == dte and k == stiffness
    assert force == pytest.approx(torque / tables["base_radius_pinion"], rel=1e-12)


@needs_compiler
def test_model_exchange_between_two_shafts_is_the_one_ode_reference(example):
    result = example.run("me", "native", "reducer-25-50", 1e-5, 0.02)
    errors = result["errors"]
    assert errors["load.speed"] < 1e-5 and errors["pinion.speed"] < 1e-5
    assert errors["mesh.dte"] < 1e-4 and errors["mesh.gear_torque"] < 1e-3
    series = result["series"]
    assert np.ptp(series["mesh.gear_torque"]) > 5.0  # the mesh mode rings over the run-up: a real comparison
    assert series["load.speed"][-1] > 10.0


@needs_compiler
def test_co_simulation_between_two_shafts_converges_to_the_one_ode_reference(example):
    """Iterated at 1e-5 s the coupling lands on the reference; with the speeds held the error is
    first order in the step (measured: DTE 1.0 % and 0.46 % of its range at 1e-6 and 5e-7 s)."""
    iterated = example.run("fmpy-iterate", "native", "reducer-25-50", 1e-5, 0.02)["errors"]
    assert iterated["mesh.dte"] < 1e-3 and iterated["mesh.gear_torque"] < 5e-3
    held = {h: example.run("fmpy", "native", "reducer-25-50", h, 0.01)["errors"]["mesh.dte"] for h in (2e-6, 1e-6)}
    assert held[1e-6] < 0.02
    assert 0.35 < held[1e-6] / held[2e-6] < 0.65  # first order: half the step, half the error


@pytest.mark.parametrize("runtime", ["python", "native"])
def test_a_strict_master_runs_it_from_rest_with_every_status_ok(couplings, tables, runtime):
    """From rest with no load, a run-up, a reversal of speed and torque: every call OK, nothing
    logged. The speeds keep the ratio, so the teeth keep their static deflection of t = 0."""
    r = tables["teeth_gear"] / tables["teeth_pinion"]
    statuses, messages = [], []

    def log_call(message: str) -> None:
        statuses.append(message.rsplit("-> ", 1)[-1])

    signals = np.array(
        [
            (0.0, 0.0, 0.0, 0.0),
            (0.01, 60.0 * r, 60.0, 200.0),
            (0.02, 60.0 * r, 60.0, 200.0),
            (0.03, -25.0 * r, -25.0, -80.0),
        ],
        dtype=[("time", float), ("pinion_speed", float), ("gear_speed", float), ("load_torque", float)],
    )
    result = simulate_fmu(
        str(couplings[runtime]),
        stop_time=0.03,
        output_interval=1e-5,
        input=signals,
        start_values={"load_torque": 0.0},
        fmi_call_logger=log_call,
        logger=lambda *args: messages.append(args),
        output=OUTPUTS,
    )
    returned = [s for s in statuses if s in ("OK", "Warning", "Discard", "Error", "Fatal", "Pending")]
    assert len(returned) > 3000 and set(returned) == {"OK"}, set(returned)
    assert messages == []
    for name in OUTPUTS:
        assert np.all(np.isfinite(result[name]))
    dte = result["dte"]
    assert np.max(np.abs(dte - dte[0])) < 1e-12  # no relative motion: the start's DTE holds
    assert np.ptp(result["gear_angle"]) > 0.5 and np.ptp(result["mesh_stiffness"]) > 0.0


@needs_compiler
def test_a_strict_host_sees_only_ok_in_model_exchange(couplings):
    statuses = []
    signals = np.array(
        [(0.0, 0.0, 0.0, 0.0), (0.02, 200.0, 100.0, 250.0)],
        dtype=[("time", float), ("pinion_speed", float), ("gear_speed", float), ("load_torque", float)],
    )
    result = simulate_fmu(
        str(couplings["native"]),
        fmi_type="ModelExchange",
        solver="CVode",
        stop_time=0.02,
        output_interval=1e-4,
        input=signals,
        start_values={"load_torque": 0.0},
        fmi_call_logger=lambda m: statuses.append(m.rsplit("-> ", 1)[-1]),
        output=["gear_angle"],
    )
    returned = [s for s in statuses if s in ("OK", "Warning", "Discard", "Error", "Fatal", "Pending")]
    assert len(returned) > 100 and set(returned) == {"OK"}, set(returned)
    # theta_g = int w_g dt of the ramp 0 -> 100 rad/s over 20 ms = 1 rad, a little less as fmpy
    # holds a Model Exchange FMU's inputs between its output points (measured 0.983)
    assert 0.95 < result["gear_angle"][-1] <= 1.0


@pytest.mark.parametrize("runtime", ["python", "native"])
def test_bad_parameters_and_inputs_are_errors_naming_them(couplings, runtime):
    for name, value, text in (
        ("harmonics", 2.5, "harmonics must be a whole number in [1, 8] (got 2.5)"),
        ("damping_ratio", 1.0, "damping_ratio must be in [0, 1) (got 1)"),
        ("half_backlash", -1e-6, "half_backlash must be in [0, 0.0003] m (got -1e-06)"),
    ):
        with pytest.raises(FMUInitializationError, match=re.escape(text)):
            MeshFMU(couplings[runtime], parameters={name: value})
    with MeshFMU(couplings[runtime]) as fmu:
        fmu.set("gear_speed", math.nan)
        with pytest.raises(Exception, match="fmi2GetReal"):  # an output never comes back NaN with OK
            fmu.get_reals(["mesh_force"])
        assert any(status == 3 and "mesh_force is not finite" in m for status, m in fmu.messages)
        with pytest.raises(Exception, match="fmi2DoStep"):
            fmu.step(1e-5)
        assert any(status == 3 and "input gear_speed must be finite" in m for status, m in fmu.messages)
        fmu.set("gear_speed", 10.0)
        fmu.step(1e-5)  # the state was kept: the instance runs on
        assert fmu.get_reals(["gear_angle"])[0] == pytest.approx(1e-4, rel=1e-12)


def test_the_build_refuses_what_the_layout_cannot_hold(tmp_path):
    with pytest.raises(ValueError, match="--ports must be one of torque, coupling"):
        build_fmu(PAIR, tmp_path / "x.fmu", ports="speeds")
    with pytest.raises(ValueError, match="FMI 2.0"):
        build_fmu(PAIR, tmp_path / "x.fmu", runtime="native", fmi_version=3, ports="coupling")
    with pytest.raises(ValueError, match="hunting period"):
        build_fmu(load_pair(PAIR, {"pinion.runout": 5e-6}), tmp_path / "x.fmu", ports="coupling")


def test_info_lists_every_variable_of_the_model_description(couplings, capsys):
    from gear_fmu.cli import main

    for runtime, path in couplings.items():
        assert main(["info", str(path), "--json"]) == 0
        info = json.loads(capsys.readouterr().out)
        assert info["ports"] == "coupling" and info["runtime"] == runtime
        listed = {v["name"]: v["unit"] for group in ("parameters", "inputs", "outputs") for v in info[group]}
        described = {v.name: v.unit for v in read_model_description(str(path)).modelVariables if v.causality != "local"}
        assert listed == described
        assert main(["info", str(path)]) == 0
        assert "layout: coupling" in capsys.readouterr().out
