"""The built FMU under tools that are not ours: fmpy, fmu-manipulation-toolbox, libcosimpy."""

import math
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from gear_fmu.export.build import build_fmu
from gear_fmu.systems.host import FMUInitializationError, MeshFMU
from model import load_pair


def test_fmpy_validate_reports_no_problems(fmus):
    for spec in fmus.values():
        assert validate_fmu(str(spec.path)) == []


def test_fmutool_check_reports_no_problems(fmus):
    tool = Path(sys.executable).with_name("fmutool")
    out = subprocess.run([str(tool), "-input", str(fmus["B-1.37"].path), "-check"], capture_output=True, text=True, timeout=120)
    text = out.stdout + out.stderr
    assert out.returncode == 0, text
    assert "No semantic error" in text and "ERROR" not in text.upper().replace("NO SEMANTIC ERROR", "")


def _member(path, name_end):
    with zipfile.ZipFile(path) as z:
        (name,) = [n for n in z.namelist() if n.endswith(name_end)]
        return z.read(name)


def test_build_is_deterministic_and_self_contained(fmus, tmp_path):
    again = build_fmu(load_pair("B-1.37"), tmp_path / "again.fmu")
    first = fmus["B-1.37"]
    assert _member(again.path, "modelDescription.xml") == _member(first.path, "modelDescription.xml")
    assert _member(again.path, "_tables.json") == _member(first.path, "_tables.json")
    with zipfile.ZipFile(first.path) as z:
        names = z.namelist()
    assert f"resources/{first.module_name}.py" in names and f"resources/{first.module_name}_kernel.py" in names
    assert not any("/model/" in n or n.startswith("resources/gear_fmu") for n in names)  # runtime code only


def test_names_derive_from_the_pair(fmus):
    a, b = fmus["B-1.37"], fmus["B-1.77"]
    assert a.model_name == "GearMesh_B_1_37" and b.model_name == "GearMesh_B_1_77"
    assert a.module_name != b.module_name


def test_units_declared(fmus):
    xml = _member(fmus["B-1.37"].path, "modelDescription.xml").decode()
    for unit in ('unit="N.m"', 'unit="rad/s"', 'unit="m"', 'unit="N/m"', 'unit="Hz"', "<UnitDefinitions>"):
        assert unit in xml


def test_simulate_fmu_power_and_speed_ratio(fmus):
    speed = 2 * math.pi * 1500.0 / 50
    res = simulate_fmu(str(fmus["B-1.37"].path), stop_time=0.02, output_interval=1e-4,
                       start_values={"gear_speed": speed, "pinion_torque": 120.0})
    late = res["time"] > 0.01
    assert res["gear_torque"][late].mean() == pytest.approx(120.0, rel=2e-3)  # equal base radii
    assert res["pinion_speed"][late].mean() == pytest.approx(speed, rel=1e-3)
    assert np.all(res["mesh_frequency"] == pytest.approx(1500.0))


def _trace(fmu, steps, step=1e-4):
    out = []
    for _ in range(steps):
        fmu.step(step)
        out.append(fmu.get_reals(["dte", "dte_rate", "mesh_force", "pinion_speed"]))
    return np.array(out)


def test_low_level_loop_and_state_round_trip(fmus):
    with MeshFMU(fmus["B-1.37"].path, parameters={"gear_speed": 2 * math.pi * 2700 / 50}) as fmu:
        _trace(fmu, 30)
        saved = fmu.get_state()
        blob = fmu.serialize(saved)
        first = _trace(fmu, 40)
        fmu.set("pinion_torque", 60.0)
        _trace(fmu, 5)
        fmu.set_state(saved)
        again = _trace(fmu, 40)
        fmu.set_state(fmu.deserialize(blob))
        third = _trace(fmu, 40)
    assert np.array_equal(first, again) and np.array_equal(first, third)


def test_instances_and_pairs_run_independently_in_one_process(fmus):
    speed = {"gear_speed": 2 * math.pi * 2000 / 50}
    alone = {}
    for name in ("B-1.37", "B-1.77"):
        with MeshFMU(fmus[name].path, parameters=speed) as fmu:
            alone[name] = _trace(fmu, 50)
    a1 = MeshFMU(fmus["B-1.37"].path, "a1", parameters=speed)
    a2 = MeshFMU(fmus["B-1.37"].path, "a2", parameters=dict(speed, pinion_torque=40.0))
    b1 = MeshFMU(fmus["B-1.77"].path, "b1", parameters=speed)
    try:
        rows = {"a1": [], "a2": [], "b1": []}
        for _ in range(50):
            for key, fmu in (("a1", a1), ("a2", a2), ("b1", b1)):
                fmu.step(1e-4)
                rows[key].append(fmu.get_reals(["dte", "dte_rate", "mesh_force", "pinion_speed"]))
    finally:
        for fmu in (a1, a2, b1):
            fmu.close()
    assert np.array_equal(np.array(rows["a1"]), alone["B-1.37"])
    assert np.array_equal(np.array(rows["b1"]), alone["B-1.77"])
    assert not np.allclose(np.array(rows["a2"]), alone["B-1.37"])


def test_fmi_errors_are_statuses_not_crashes(fmus):
    with MeshFMU(fmus["B-1.37"].path) as fmu:
        fmu.step(1e-4)
        fmu.set("pinion_torque", float("nan"))
        with pytest.raises(FMICallException, match="DoStep failed with status 3"):  # Error: no retry takes it
            fmu.step(1e-4)
        fmu.set("pinion_torque", 100.0)
        fmu.step(1e-4)  # still usable
        with pytest.raises(FMICallException):
            fmu.raw.doStep(currentCommunicationPoint=fmu.time, communicationStepSize=-1.0)
        fmu.step(1e-4)
        log = "\n".join(m for _, m in fmu.messages)
    assert "pinion_torque must be finite" in log and "step size must be finite and > 0" in log


def test_invalid_parameter_is_an_error_and_the_instance_stays_in_initialization(fmus):
    """No fmi2Fatal (PythonFMU would release its objects twice): exitInitializationMode returns
    fmi2Error with the reason logged, as in the native runtime; the instance stays in initialization
    mode, so a valid value and a second exit start it."""
    with pytest.raises(FMUInitializationError, match=r"initialization refused: invalid parameter: half_backlash must be in"):
        MeshFMU(fmus["B-1.37"].path, parameters={"half_backlash": -1e-3})
    from fmpy.fmi2 import FMU2Slave

    md_path = str(fmus["B-1.37"].path)
    with MeshFMU(md_path) as probe:  # a raw instance with the invalid value, stepped anyway
        raw = FMU2Slave(guid=probe.description.guid, unzipDirectory=probe._dir,
                        modelIdentifier=probe.description.coSimulation.modelIdentifier, instanceName="raw")
        raw.instantiate(callbacks=probe._callbacks, loggingOn=False)
        raw.setupExperiment(startTime=0.0)
        raw.enterInitializationMode()
        raw.setReal([probe.vr("half_backlash")], [-1.0])
        with pytest.raises(FMICallException, match="ExitInitializationMode failed with status 3"):
            raw.exitInitializationMode()
        with pytest.raises(FMICallException, match="DoStep failed with status 3"):
            raw.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-4)
        raw.setReal([probe.vr("half_backlash")], [1e-5])
        raw.exitInitializationMode()  # now valid: it starts
        raw.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-4)
        raw.terminate()
        raw.freeInstance()
        probe.step(1e-4)  # the other instance still runs
        log = [m for _, m in probe.messages]
    assert sum("half_backlash must be in" in m and "stays in initialization mode" in m for m in log) == 1
    assert sum("half_backlash must be in" in m and "step refused" in m for m in log) == 1


def test_misuse_is_refused_with_an_error_log_never_fatal(fmus):
    """Setting an output, a constant, an unknown reference or a wrong type: logged, refused, the instance runs on."""
    with MeshFMU(fmus["B-1.37"].path) as fmu:
        raw = fmu.raw
        dte = fmu.get("dte")
        refused = [
            lambda: raw.setReal([fmu.vr("dte")], [1.0]),
            lambda: raw.setReal([fmu.vr("equivalent_mass")], [1.0]),
            lambda: raw.setReal([999], [1.0]),
            lambda: raw.setInteger([fmu.vr("pinion_torque")], [3]),
            lambda: raw.getReal([999]),
            lambda: raw.setReal([fmu.vr("damping_ratio")], [0.5]),  # fixed after initialization
        ]
        for call in refused:  # each an fmi2Error (PythonFMU alone returned OK), none fmi2Fatal
            with pytest.raises(FMICallException, match="failed with status 3"):
                call()
        assert fmu.get("dte") == dte and fmu.get("damping_ratio") == 0.04
        for _ in range(1000):
            fmu.step(1e-5)
        blob = fmu.serialize(fmu.get_state())
        with pytest.raises(FMICallException, match="failed with status 3"):
            fmu.set_state(fmu.deserialize((b"not json", 0.0)))  # refused, state kept
        fmu.step(1e-5)
        log = " | ".join(m for s, m in fmu.messages if s == 3)
    assert blob[0]
    for text in ("dte is an output", "equivalent_mass is a constant", "value reference 999 is not a variable",
                 "(pinion_torque) is not an Integer", "damping_ratio is fixed after initialization",
                 "FMU state refused: not a serialized state"):
        assert text in log, text


def test_libcosimpy_runs_the_fmu(fmus):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    path = str(fmus["B-1.77"].path)
    execution = CosimExecution.from_step_size(int(1e5))  # 1e-4 s in ns
    index = execution.add_local_slave(CosimLocalSlave(fmu_path=path, instance_name="mesh"))
    refs = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    manipulator = CosimManipulator.create_override()
    execution.add_manipulator(manipulator)
    execution.real_initial_value(index, refs["gear_speed"], 2 * math.pi * 1000 / 50)
    execution.real_initial_value(index, refs["pinion_torque"], 150.0)
    assert execution.simulate_until(int(2e7))  # 0.02 s
    cosim = observer.last_real_values(index, [refs["gear_torque"], refs["pinion_speed"], refs["dte"]])
    # the same FMU and steps under fmpy give the same trajectory
    with MeshFMU(path, parameters={"gear_speed": 2 * math.pi * 1000 / 50, "pinion_torque": 150.0}) as fmu:
        for _ in range(200):
            fmu.step(1e-4)
        direct = fmu.get_reals(["gear_torque", "pinion_speed", "dte"])
    assert cosim == pytest.approx(direct, rel=1e-9)
    assert cosim[1] == pytest.approx(2 * math.pi * 1000 / 50, rel=0.01)


def test_build_after_an_fmu_was_loaded_in_this_process(fmus, tmp_path):
    """Loading a PythonFMU FMU first makes ``import pythonfmu`` resolve to the FMU's own copy, which
    has no binaries; the exporter must notice and still produce a complete FMU (fresh process)."""
    script = f"""
import zipfile
from gear_fmu.systems.host import MeshFMU
with MeshFMU({str(fmus["B-1.37"].path)!r}) as fmu:
    fmu.step(1e-4)
import pythonfmu
assert "resources" in pythonfmu.__file__, pythonfmu.__file__  # the shadowing really happened
from gear_fmu.export.build import build_fmu
from model import load_pair
spec = build_fmu(load_pair("A"), {str(tmp_path / "a.fmu")!r}, torque_range=(5.0, 40.0), torques=4)
assert f"binaries/linux64/{{spec.model_name}}.so" in zipfile.ZipFile(spec.path).namelist()
with MeshFMU(spec.path) as fmu:
    fmu.step(1e-4)
print("ok", flush=True)
"""
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0 and out.stdout.strip().endswith("ok"), out.stderr[-2000:]


def test_exporter_template_markers_are_substituted_exactly_once():
    from gear_fmu.export.python_export import substitute

    assert substitute("a MARK b", "MARK", "x") == "a x b"
    for template in ("no marker here", "MARK twice MARK"):
        with pytest.raises(RuntimeError, match="expected exactly one 'MARK'"):
            substitute(template, "MARK", "x")


def test_build_fmu_takes_a_pair_name_or_a_pair_file(tmp_path):
    """build_fmu("pair.toml") once failed with AttributeError; a name or a file is read as load_pair
    reads it, and the FMU is the one built from the loaded pair (the same tables)."""
    from pathlib import Path

    from gear_fmu.export.build import build_fmu
    from gear_fmu.fmu_info import tables_from_fmu
    from model import load_pair

    file = Path(__file__).resolve().parents[1] / "model" / "pairs" / "fzg-c.toml"
    kwargs = dict(torque_range=(50.0, 150.0), torques=3, compiled_kernel=False)
    by_name = build_fmu("fzg-c", tmp_path / "name.fmu", **kwargs).path
    by_file = build_fmu(file, tmp_path / "file.fmu", **kwargs).path
    by_text = build_fmu(str(file), tmp_path / "text.fmu", **kwargs).path
    loaded = build_fmu(load_pair("fzg-c"), tmp_path / "loaded.fmu", **kwargs).path
    reference = tables_from_fmu(loaded)
    for path in (by_name, by_file, by_text):
        tables = tables_from_fmu(path)
        assert tables["etc"] == reference["etc"] and tables["torque"] == reference["torque"]
    with pytest.raises(TypeError, match="pair must be a GearPair, a built-in pair's name or a pair file"):
        build_fmu(42, tmp_path / "bad.fmu")
