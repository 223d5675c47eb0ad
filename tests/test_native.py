"""The native (C) runtime: against the Python runtime, in a plain C host, under fmpy through FMI 3.0.

The references are independent of the native code: the PythonFMU FMU (numba or interpreted Python,
a different implementation of the same algorithm, itself checked against solve_ivp in
test_dynamics.py), the FMI standard's call semantics, and third-party checkers.
"""

from __future__ import annotations

import ctypes
import math
import os
import shutil
import subprocess
import sys
import threading
import zipfile
from pathlib import Path
from xml.etree import ElementTree

import fmpy
import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from gear_fmu.export.build import build_fmu
from gear_fmu.systems.host import FMUInitializationError, MeshFMU
from gear_fmu.export.native_export import CFLAGS, SOURCES, find_compiler
from model import load_pair

pytestmark = pytest.mark.slow  # pytest -m 'not slow' leaves it out (README)

COMPILER = find_compiler()
needs_compiler = pytest.mark.skipif(COMPILER is None, reason="no C compiler on this machine (cc, gcc or clang)")
HOST_SOURCE = Path(__file__).parent / "c_host" / "fmi2_host.c"
HEADERS = Path(fmpy.__file__).parent / "c-code"

OUTPUTS = ["dte", "dte_rate", "mesh_force", "pinion_speed", "gear_torque", "mesh_stiffness", "mesh_frequency"]
STEPS, STEP = 20_000, 1e-5  # 0.2 s


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    """Python FMUs with the numba kernel (``compiled_kernel=False``): every comparison in this module
    pits the C runtime against kernel.py, not the C kernel against itself."""
    folder = tmp_path_factory.mktemp("python_numba")
    return {name: build_fmu(load_pair(name), folder / f"{name}.fmu", compiled_kernel=False) for name in ("B-1.37", "B-1.77")}


@pytest.fixture(scope="session")
def native(tmp_path_factory):
    """Native FMUs: B-1.37 for FMI 2.0 and 3.0, B-1.77 for both, built once."""
    if COMPILER is None:
        pytest.skip("no C compiler on this machine (cc, gcc or clang)")
    folder = tmp_path_factory.mktemp("native")
    return {(name, v): build_fmu(load_pair(name), folder / f"{name}-fmi{v}.fmu", runtime="native", fmi_version=v)
            for name in ("B-1.37", "B-1.77") for v in (2, 3)}


@pytest.fixture(scope="session")
def c_host(tmp_path_factory):
    """The C host of tests/c_host, compiled with the system compiler against the FMI 2.0 headers."""
    if COMPILER is None:
        pytest.skip("no C compiler on this machine (cc, gcc or clang)")
    exe = tmp_path_factory.mktemp("host") / "fmi2_host"
    done = subprocess.run([COMPILER, "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", f"-I{HEADERS}", "-o", str(exe),
                           str(HOST_SOURCE), "-ldl", "-lm", "-pthread"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return exe


def _unpacked(spec, tmp_path_factory) -> tuple[str, str]:
    """(shared library, GUID) of an FMU, extracted to a fresh folder."""
    folder = tmp_path_factory.mktemp("unzipped")
    with zipfile.ZipFile(spec.path) as z:
        z.extractall(folder)
    lib = folder / "binaries" / "linux64" / f"{spec.model_name}.so"
    return str(lib), spec.tables["guid"]


@pytest.fixture(scope="session")
def libs(native, tmp_path_factory):
    return {name: _unpacked(native[(name, 2)], tmp_path_factory) for name in ("B-1.37", "B-1.77")}


def _host(exe, *args, timeout=120) -> subprocess.CompletedProcess:
    """Run the C host in an empty environment: no PATH, no Python, no LD_PRELOAD."""
    return subprocess.run(["env", "-i", str(exe), *map(str, args)], capture_output=True, text=True, timeout=timeout)


def _trajectory(path, fm, torque, zeta, steps=STEPS, h=STEP) -> np.ndarray:
    """Outputs (and contact state) after each step through fmpy, of either runtime and FMI version."""
    params = {"gear_speed": 2 * math.pi * fm / 50, "pinion_torque": torque, "damping_ratio": zeta}
    out = np.empty((steps, len(OUTPUTS) + 1))
    with MeshFMU(path, parameters=params) as fmu:
        vrs = [fmu.vr(n) for n in OUTPUTS]
        contact = [fmu.vr("contact_state")]
        for i in range(steps):
            fmu.step(h)
            out[i, :-1] = fmu.get_reals_vr(vrs)
            out[i, -1] = fmu.get_integers_vr(contact)[0]
    return out


def _scales(tables, torque, fm) -> np.ndarray:
    """The size of each output, to state errors relative to it: static deflection, its rate at f_m, the load, ..."""
    load = torque / tables["base_radius_pinion"]
    k0 = float(np.interp(torque, tables["torque"], tables["etc"]["mean"]))
    static = tables["half_backlash"] + load / k0
    omega_g = 2 * math.pi * fm / tables["teeth_gear"]
    return np.array([static, static * 2 * math.pi * fm, load, omega_g * tables["base_radius_gear"] / tables["base_radius_pinion"],
                     load * tables["base_radius_gear"], k0, fm])


def _compare_with_python(c_host, libs, fmus, tmp_path, fm, zeta, tolerance):
    lib, guid = libs["B-1.37"]
    out_file = tmp_path / "native.bin"
    done = _host(c_host, "trajectory", lib, guid, fm, 170.0, zeta, STEPS, STEP, out_file)
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stderr
    native = np.fromfile(out_file).reshape(STEPS, len(OUTPUTS) + 1)
    python = _trajectory(fmus["B-1.37"].path, fm, 170.0, zeta)
    scale = _scales(fmus["B-1.37"].tables, 170.0, fm)
    error = np.abs(native[:, :-1] - python[:, :-1]) / scale
    assert np.array_equal(native[:, -1], python[:, -1]), "contact states differ"
    assert error.max() <= tolerance, f"largest error {error.max():.3g} of the output scale (output {OUTPUTS[error.max(0).argmax()]})"
    return native


@needs_compiler
def test_c_host_in_empty_environment_matches_python_fmu(c_host, libs, fmus, tmp_path):
    """20 000 steps of 1e-5 s at 170 N.m and f_m = 2000 Hz: every output within 1e-9 of its scale."""
    native = _compare_with_python(c_host, libs, fmus, tmp_path, 2000.0, 0.04, 1e-9)
    assert np.all(native[:, -1] == 1)  # steady drive-flank contact


@needs_compiler
def test_c_host_with_tooth_separation_near_resonance_matches_python_fmu(c_host, libs, fmus, tmp_path):
    """Near the primary resonance (2650 Hz, zeta 0.02) the teeth separate every cycle: within 1e-6."""
    native = _compare_with_python(c_host, libs, fmus, tmp_path, 2650.0, 0.02, 1e-6)
    assert np.sum(native[:, -1] == 0) > 1000  # separation really happens, thousands of steps apart


def _keyed(stdout: str) -> dict[str, list[str]]:
    return {line.split()[0]: line.split()[1:] for line in stdout.splitlines() if line.strip()}


@needs_compiler
def test_c_host_state_round_trips_are_bit_exact(c_host, libs):
    (lib, guid), (other, other_guid) = libs["B-1.37"], libs["B-1.77"]
    done = _host(c_host, "state", lib, guid, other, other_guid)
    assert done.returncode == 0, done.stderr
    r = _keyed(done.stdout)
    assert r["set_state_bit_exact"] == ["1"] and r["serialize_bit_exact"] == ["1"]
    # refused with an error (status 3) and a log message: truncated, corrupt header, another pair's state
    assert r["truncated"] == ["3", "1"] and r["bad_magic"] == ["3", "1"]
    assert r["foreign"] == ["3", "1", "named"]
    assert r["small_buffer"] == ["3"] and r["freed_null"] == ["1"]


@needs_compiler
def test_c_host_two_instances_and_two_pairs_in_one_process(c_host, libs):
    (lib, guid), (other, other_guid) = libs["B-1.37"], libs["B-1.77"]
    done = _host(c_host, "pairs", lib, guid, other, other_guid)
    assert done.returncode == 0, done.stderr
    r = _keyed(done.stdout)
    assert r == {"instance_a1_bit_exact": ["1"], "pair_b_bit_exact": ["1"], "pairs_differ": ["1"],
                 "instance_a2_differs": ["1"]}


@needs_compiler
def test_c_host_two_threads(c_host, libs):
    done = _host(c_host, "threads", *libs["B-1.37"])
    assert done.returncode == 0, done.stderr
    r = _keyed(done.stdout)
    assert r == {"threads_ok": ["1"], "thread_1_bit_exact": ["1"], "thread_2_bit_exact": ["1"], "threads_differ": ["1"]}


# Each misuse case of the C host: (status, a message logged?). Status 0 ok, 1 warning, 2 discard, 3 error;
# for the *_null, *_kept, *_set, *_ok and *_advanced cases the "status" is a 1/0 truth value.
MISUSE = {
    "wrong_guid_null": (1, True), "bad_fmu_type_null": (1, True), "odd_resource_uri_ok": (1, False),
    "null_instance": (3, False), "exit_before_enter": (3, True), "step_before_init": (3, True),
    "enter_twice": (3, True), "invalid_parameter": (3, True), "calculated_output_with_invalid_parameter": (3, True),
    "fixed_then_exit": (0, False), "set_output": (3, True), "set_constant": (3, True), "unknown_vr_get": (3, True),
    "unknown_vr_set": (3, True), "wrong_type": (3, True), "null_array": (3, True), "parameter_after_init": (3, True),
    "parameter_kept": (1, False), "bad_log_category": (3, True), "nan_torque": (3, True),
    "last_successful_time_kept": (1, False), "terminated_not_set": (1, False), "inf_torque": (3, True),
    "nan_speed": (3, True), "zero_step": (2, True), "negative_step": (2, True), "nan_step": (2, True),
    "nan_time": (2, True), "huge_step": (2, True), "recovered": (0, False), "last_successful_time_advanced": (1, False),
    "torque_outside_table": (0, True), "clamp_warned_once": (0, False), "deserialize_garbage": (3, True),
    "deserialize_null": (3, True), "set_state_null": (3, True), "terminate": (0, False),
    "step_after_terminate": (3, True), "set_after_terminate": (3, True), "get_after_terminate": (0, False),
    "reset": (0, False), "init_after_reset": (0, False), "steps_after_reset": (0, False),
    "invalid_harmonics": (3, True), "fresh_instance_1000_steps": (0, False), "quiet_set_output": (3, True),
    "quiet_step_before_init": (3, True), "logging_switched_on": (3, True),
}


@needs_compiler
def test_c_host_misuse_gets_the_right_status_and_the_process_lives(c_host, libs):
    done = _host(c_host, "misuse", *libs["B-1.37"])
    assert done.returncode == 0, done.stderr  # the host ran every case and exited normally
    seen = {}
    for line in done.stdout.splitlines():
        name, status, messages, text = line.split(" ", 3)
        seen[name] = (int(status), int(messages) > 0, text)
    assert {k: v[:2] for k, v in seen.items()} == MISUSE
    # the messages name the quantity and the allowed range
    assert "half_backlash must be in [0, 0.0003] m (got -1)" in seen["invalid_parameter"][2]
    assert "harmonics must be in [1, 8] (got 9)" in seen["invalid_harmonics"][2]
    assert "pinion_torque must be finite" in seen["nan_torque"][2]
    assert "step size must be finite and > 0 s" in seen["zero_step"][2]
    assert "above the stiffness table [10, 200] N.m" in seen["torque_outside_table"][2]
    assert "dte is an output" in seen["set_output"][2]
    assert "GUID does not match" in seen["wrong_guid_null"][2]


@needs_compiler
def test_c_host_exits_normally_200_times(c_host, libs):
    lib, guid = libs["B-1.37"]
    failures = []
    for _ in range(200):
        done = _host(c_host, "exit", lib, guid, timeout=30)
        if done.returncode != 0 or done.stdout.strip() != "ok":
            failures.append((done.returncode, done.stderr[-200:]))
    assert failures == []


# ------------------------------------------------------------------ model description


def _xml(path) -> ElementTree.Element:
    with zipfile.ZipFile(path) as z:
        return ElementTree.fromstring(z.read("modelDescription.xml"))


def _variables_fmi2(root) -> dict[str, dict]:
    out = {}
    for sv in root.find("ModelVariables"):
        (typed,) = list(sv)
        out[sv.get("name")] = dict(vr=int(sv.get("valueReference")), causality=sv.get("causality"),
                                   variability=sv.get("variability"), type=typed.tag, unit=typed.get("unit"),
                                   start=typed.get("start"), initial=sv.get("initial"),
                                   min=typed.get("min"), max=typed.get("max"), display=typed.get("displayUnit"))
    return out


def _start(variable: dict):
    """A start value as a number (Real, Integer) or a bool (Boolean)."""
    return variable["start"] == "true" if variable["type"] == "Boolean" else float(variable["start"])


def test_native_declares_the_python_runtimes_variables(native, fmus):
    """Names, value references, causality, variability, types, units and parameter/input starts are
    the PythonFMU slave's, so a host or an SSP file can swap the runtimes; the native FMU adds only
    Model Exchange's locals, after them."""
    from gear_fmu.export.variables import model_exchange_variables

    python = _variables_fmi2(_xml(fmus["B-1.37"].path))
    c = _variables_fmi2(_xml(native[("B-1.37", 2)].path))
    extra = [v.name for v in model_exchange_variables({})]
    assert list(python) + extra == list(c)
    assert all(c[name]["causality"] == "local" and c[name]["vr"] not in {p["vr"] for p in python.values()}
               for name in extra)
    for name, p in python.items():
        n = c[name]
        assert (n["vr"], n["causality"], n["variability"], n["type"], n["unit"]) == \
               (p["vr"], p["causality"], p["variability"], p["type"], p["unit"]), name
        assert (n["min"] is None, n["max"] is None) == (p["min"] is None, p["max"] is None), name  # the same ranges
        for key in ("min", "max"):
            if p[key] is not None:
                assert float(n[key]) == float(p[key]), (name, key)
        if p["causality"] != "output":
            assert _start(n) == _start(p), name
        else:  # outputs: calculated at initialisation, no start value
            assert n["initial"] == "calculated" and n["start"] is None, name


def test_calculated_initial_outputs_equal_the_python_runtimes(native, fmus):
    """After initialisation both runtimes give the same calculated outputs (both declare them
    initial="calculated"; the Python FMU once declared them "exact" with these values)."""
    names = ("dte", "mesh_force", "mesh_stiffness", "gear_torque", "pinion_speed", "mesh_frequency")
    with MeshFMU(fmus["B-1.37"].path) as python, MeshFMU(native[("B-1.37", 2)].path) as fmu:
        for name in names:
            assert fmu.get(name) == pytest.approx(python.get(name), rel=1e-15), name
        assert fmu.get("contact_state") == python.get("contact_state") == 1


@pytest.mark.parametrize("version", [2, 3])
def test_parameters_and_inputs_start_at_their_declared_start_values(native, version):
    path = native[("B-1.37", version)].path
    with MeshFMU(path) as fmu:
        declared = {v.name: v for v in fmu.description.modelVariables if v.causality in ("parameter", "input")}
        assert len(declared) == 16
        for name, v in declared.items():
            start = v.start in ("true", True) if v.type == "Boolean" else float(v.start)
            assert fmu.get(name) == start, name


@pytest.mark.parametrize("version", [2, 3])
def test_model_description_is_complete(native, version):
    spec = native[("B-1.37", version)]
    root = _xml(spec.path)
    cosim = root.find("CoSimulation")
    assert cosim.get("needsExecutionTool") == "false"
    state = "FMUstate" if version == 2 else "FMUState"
    assert cosim.get(f"canGetAndSet{state}") == "true" and cosim.get(f"canSerialize{state}") == "true"
    units = {u.get("name"): {d.get("name"): float(d.get("factor")) for d in u.findall("DisplayUnit")}
             for u in root.find("UnitDefinitions")}
    assert units["m"]["um"] == 1e6 and units["N"]["kN"] == 1e-3
    assert units["rad/s"]["rpm"] == pytest.approx(60 / (2 * math.pi), rel=1e-15)
    variables = root.find("ModelVariables")
    by_name = {v.get("name"): (v if version == 3 else list(v)[0]) for v in variables}
    assert by_name["dte"].get("displayUnit") == "um" and by_name["gear_speed"].get("displayUnit") == "rpm"
    assert (by_name["half_backlash"].get("min"), float(by_name["half_backlash"].get("max"))) == ("0.0", pytest.approx(3e-4))
    assert by_name["harmonics"].get("max") == "8" and by_name["steps_per_cycle"].get("min") == "8"
    assert float(by_name["damping_ratio"].get("max")) < 1.0
    structure = root.find("ModelStructure")
    # the initial unknowns: the outputs, and Model Exchange's states and derivatives (38..44), each once
    # (mesh_phase is both an output and a state)
    if version == 2:
        outputs = [u.get("index") for u in structure.find("Outputs")]
        me = [str(i + 1) for i, v in enumerate(variables) if v.get("name") in ("mesh_phase", "velocity_state")
              or v.get("name").startswith("der(")]
        assert [u.get("index") for u in structure.find("InitialUnknowns")] == sorted(set(outputs + me), key=int)
        files = [f.get("name") for f in cosim.find("SourceFiles")]
    else:
        outputs = [u.get("valueReference") for u in structure.findall("Output")]
        me = [str(vr) for vr in range(38, 45)]
        order = [v.get("valueReference") for v in variables]  # FMI 3.0: in the order of ModelVariables
        expected = [vr for vr in order if vr in set(outputs + me)]
        assert [u.get("valueReference") for u in structure.findall("InitialUnknown")] == expected
        build = ElementTree.fromstring(zipfile.ZipFile(spec.path).read("sources/buildDescription.xml"))
        files = [f.get("name") for f in build.iter("SourceFile")]
    assert len(outputs) == 18
    names = zipfile.ZipFile(spec.path).namelist()
    assert all(f"sources/{f}" in names for f in files) and "sources/config.h" in names and "sources/tables.h" in names
    assert not any(n.endswith(".py") for n in names)  # no Python anywhere in a native FMU


@pytest.mark.parametrize("version", [2, 3])
def test_third_party_checkers_are_clean(native, version):
    path = native[("B-1.37", version)].path
    assert validate_fmu(str(path)) == []
    tool = Path(sys.executable).with_name("fmutool")
    out = subprocess.run([str(tool), "-input", str(path), "-check"], capture_output=True, text=True, timeout=120)
    text = out.stdout + out.stderr
    assert out.returncode == 0, text
    assert f"No semantic error against the FMI-{version} standard" in text
    assert f"compliant with FMI-{version}.0" in text


def test_native_build_is_deterministic(native, tmp_path):
    again = build_fmu(load_pair("B-1.37"), tmp_path / "again.fmu", runtime="native", fmi_version=3)
    assert again.path.read_bytes() == native[("B-1.37", 3)].path.read_bytes()


@needs_compiler
@pytest.mark.parametrize("version", [2, 3])
def test_sources_compile_cleanly_as_strict_c99(native, tmp_path, version):
    """-std=c99 -pedantic -Wall -Wextra -Werror, with every compiler on the machine."""
    with zipfile.ZipFile(native[("B-1.37", version)].path) as z:
        z.extractall(tmp_path)
    src = tmp_path / "sources"
    for cc in {c for c in (COMPILER, shutil.which("gcc"), shutil.which("clang")) if c}:
        done = subprocess.run([cc, *CFLAGS, "-Werror", "-I.", "-o", "x.so", *SOURCES[version], "-lm"],
                              cwd=src, capture_output=True, text=True)
        assert done.returncode == 0, f"{cc}: {done.stderr}"


@pytest.mark.skipif(shutil.which("cmake") is None or COMPILER is None, reason="needs cmake and a C compiler")
@pytest.mark.parametrize("version", [2, 3])
def test_source_only_fmu_compiles_with_fmpys_source_build(tmp_path, native, version):
    """Another tool can build the binary from the sources alone: fmpy's cmake-based source build."""
    from fmpy import simulate_fmu
    from fmpy.build import build_platform_binary

    spec = build_fmu(load_pair("B-1.37"), tmp_path / "src.fmu", runtime="native", fmi_version=version, source_only=True)
    names = zipfile.ZipFile(spec.path).namelist()
    assert not any(n.startswith("binaries/") for n in names)
    folder = tmp_path / "unzipped"
    with zipfile.ZipFile(spec.path) as z:
        z.extractall(folder)
    (tmp_path / "build").mkdir()
    build_platform_binary(folder, build_dir=tmp_path / "build")
    rebuilt = tmp_path / "rebuilt.fmu"
    with zipfile.ZipFile(rebuilt, "w") as z:
        for f in sorted(folder.rglob("*")):
            if f.is_file():
                z.write(f, f.relative_to(folder).as_posix())
    args = dict(stop_time=0.01, output_interval=1e-4, start_values={"gear_speed": 2 * math.pi * 2500 / 50})
    ours = simulate_fmu(str(native[("B-1.37", version)].path), **args)
    theirs = simulate_fmu(str(rebuilt), **args)
    assert np.array_equal(ours["dte"], theirs["dte"])


def test_without_a_compiler_the_build_says_what_to_install(tmp_path):
    env = dict(os.environ, CC=str(tmp_path / "no-such-cc"))
    out = subprocess.run([sys.executable, "-m", "gear_fmu.cli", "build", "B-1.37", "--runtime", "native", "-o",
                          str(tmp_path / "x.fmu")], capture_output=True, text=True, env=env, timeout=300)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "no C compiler found" in lines[0] and "--source-only" in lines[0], out.stderr
    assert not (tmp_path / "x.fmu").exists()


def test_python_runtime_refuses_fmi3_and_source_only(tmp_path):
    with pytest.raises(ValueError, match="--runtime native"):
        build_fmu(load_pair("B-1.37"), tmp_path / "x.fmu", fmi_version=3)
    with pytest.raises(ValueError, match="--runtime native"):
        build_fmu(load_pair("B-1.37"), tmp_path / "x.fmu", source_only=True)


# ------------------------------------------------------------------ FMI 3.0 under fmpy


@pytest.mark.parametrize("fm, zeta, tolerance", [(2000.0, 0.04, 1e-9), (2650.0, 0.02, 1e-6)])
def test_fmi3_trajectory_matches_python_fmu(native, fmus, fm, zeta, tolerance):
    with MeshFMU(native[("B-1.37", 3)].path) as probe:
        assert probe.fmi_version == 3
    ours = _trajectory(native[("B-1.37", 3)].path, fm, 170.0, zeta)
    reference = _trajectory(fmus["B-1.37"].path, fm, 170.0, zeta)
    scale = _scales(fmus["B-1.37"].tables, 170.0, fm)
    assert np.array_equal(ours[:, -1], reference[:, -1])
    assert (np.abs(ours[:, :-1] - reference[:, :-1]) / scale).max() <= tolerance


def _trace(fmu, steps, step=1e-5):
    return np.array([(fmu.step(step), fmu.get_reals(OUTPUTS))[1] for _ in range(steps)])


def test_fmi3_state_round_trips_and_foreign_state(native):
    with MeshFMU(native[("B-1.37", 3)].path, parameters={"gear_speed": 2 * math.pi * 2650 / 50, "damping_ratio": 0.02}) as fmu:
        _trace(fmu, 500)
        saved = fmu.get_state()
        blob = fmu.serialize(saved)
        first = _trace(fmu, 300)
        fmu.set("pinion_torque", 60.0)
        _trace(fmu, 50)
        fmu.set_state(saved)
        again = _trace(fmu, 300)
        fmu.set_state(fmu.deserialize(blob))
        third = _trace(fmu, 300)
        with MeshFMU(native[("B-1.77", 3)].path) as other:
            foreign = other.serialize(other.get_state())
        fmu.messages.clear()
        with pytest.raises(FMICallException, match="status 3"):
            fmu.deserialize(foreign)
        with pytest.raises(FMICallException, match="status 3"):
            fmu.deserialize((blob[0][:-1], blob[1]))
        log = " ".join(m for _, m in fmu.messages)
    assert np.array_equal(first, again) and np.array_equal(first, third)
    assert "another FMU" in log and "format" in log


def test_fmi3_two_instances_two_pairs_and_two_threads(native):
    speed = {"gear_speed": 2 * math.pi * 2000 / 50}
    alone = {}
    for name in ("B-1.37", "B-1.77"):
        with MeshFMU(native[(name, 3)].path, parameters=speed) as fmu:
            alone[name] = _trace(fmu, 2000)
    a1 = MeshFMU(native[("B-1.37", 3)].path, "a1", parameters=speed)
    a2 = MeshFMU(native[("B-1.37", 3)].path, "a2", parameters=dict(speed, pinion_torque=40.0))
    b1 = MeshFMU(native[("B-1.77", 3)].path, "b1", parameters=speed)
    results: dict[str, np.ndarray] = {}
    try:
        threads = [threading.Thread(target=lambda k=k, f=f: results.__setitem__(k, _trace(f, 2000)))
                   for k, f in (("a1", a1), ("a2", a2), ("b1", b1))]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    finally:
        for fmu in (a1, a2, b1):
            fmu.close()
    assert np.array_equal(results["a1"], alone["B-1.37"]) and np.array_equal(results["b1"], alone["B-1.77"])
    assert not np.allclose(results["a2"], alone["B-1.37"])


def _raw_do_step(fmu, h):
    """fmi3DoStep through ctypes without fmpy's raise, to see the status and lastSuccessfulTime."""
    flags = [ctypes.c_bool() for _ in range(3)]
    last = ctypes.c_double(-1.0)
    status = fmu.raw._functions["fmi3DoStep"](fmu.raw.component, fmu.time, h, True, *map(ctypes.byref, flags),
                                              ctypes.byref(last))
    return status, last.value, flags[1].value


def test_fmi3_status_semantics(native):
    path = native[("B-1.37", 3)].path
    with pytest.raises(FMUInitializationError, match=r"half_backlash must be in \[0, 0.0003\] m"):
        MeshFMU(path, parameters={"half_backlash": -1.0})
    with MeshFMU(path, parameters={"gear_speed": 2 * math.pi * 2000 / 50}) as fmu:  # a fresh instance runs
        _trace(fmu, 1000)
        for call in (lambda: fmu.set("dte", 1.0), lambda: fmu.set("equivalent_mass", 1.0),
                     lambda: fmu.raw.setFloat64([999], [1.0]), lambda: fmu.raw.setInt32([0], [1]),
                     lambda: fmu.set("damping_ratio", 0.1)):
            with pytest.raises(FMICallException, match="status 3"):
                call()
        t = fmu.time
        fmu.set("pinion_torque", float("nan"))
        status, last, terminate = _raw_do_step(fmu, 1e-5)
        assert (status, last, terminate) == (3, t, False)  # Error: no retry can take it; the state kept
        fmu.set("pinion_torque", 500.0)  # outside the table: OK with a notice, the step is taken
        status, last, terminate = _raw_do_step(fmu, 1e-5)
        assert status == 0 and last == pytest.approx(t + 1e-5, abs=1e-18) and not terminate
        log = [(s, m) for s, m in fmu.messages]
    statuses = {s for s, _ in log}
    assert statuses == {0, 3}
    assert any("pinion_torque must be finite" in m for s, m in log if s == 3)
    assert any("above the stiffness table" in m for s, m in log if s == 0)
    with pytest.raises(Exception, match="Failed to instantiate"):
        from fmpy.fmi3 import FMU3Slave

        bad = FMU3Slave(guid="{wrong}", unzipDirectory=fmpy.extract(str(path)), modelIdentifier="GearMesh_B_1_37",
                        instanceName="bad")
        bad.instantiate(loggingOn=True, logMessage=lambda *a: None)


# ------------------------------------------------------------------ sweeps and studies on a native FMU


def test_native_sweep_equals_python_sweep(native, fmus):
    from gear_fmu.analysis.sweep import SweepSettings, run_sweep

    settings = SweepSettings(fmin=2400, fmax=2800, steps=9, direction="both", transient_cycles=20, recorded_cycles=4)
    python = run_sweep(fmus["B-1.37"].path, 170.0, settings)
    for version in (2, 3):
        ours = run_sweep(native[("B-1.37", version)].path, 170.0, settings)
        for direction in ("up", "down"):
            assert np.array_equal(getattr(ours, direction).arms, getattr(python, direction).arms)
    assert python.up.separation.any()  # the branch crosses the jump: a demanding case


def test_cli_sweep_with_native_runtime(tmp_path, monkeypatch, capsys):
    import json

    from gear_fmu.cli import main

    monkeypatch.setenv("GEAR_FMU_CACHE", str(tmp_path / "cache"))
    args = ["sweep", "B-1.37", "--fmin", "1000", "--fmax", "1200", "--steps", "3", "--direction", "up", "--json"]
    assert main(args + ["--runtime", "native", "--fmi", "3"]) == 0
    native = json.loads(capsys.readouterr().out)
    assert main(args) == 0
    python = json.loads(capsys.readouterr().out)
    assert native["up"]["arms"] == python["up"]["arms"]
    assert len(list((tmp_path / "cache").glob("B-1.37-native-fmi3-*.fmu"))) == 1
    assert main(args + ["--runtime", "native", "--via", "direct"]) == 2
    assert "--via direct runs the Python slave" in capsys.readouterr().err


def test_run_study_on_native_fmus(tmp_path, monkeypatch):
    from gear_fmu.analysis.study import StudyCase, run_study
    from gear_fmu.analysis.sweep import SweepSettings

    monkeypatch.setenv("GEAR_FMU_CACHE", str(tmp_path / "cache"))
    settings = SweepSettings(fmin=1000, fmax=1400, steps=3, direction="up", transient_cycles=10, recorded_cycles=2)
    cases = [StudyCase("B-1.37", 100.0), StudyCase("B-1.37", 170.0)]
    native = run_study(cases, settings, runtime="native")
    python = run_study(cases, settings, via="fmu")
    assert [r.via for r in native] == ["fmu", "fmu"]
    for a, b in zip(native, python):
        assert np.array_equal(a.up.arms, b.up.arms)
    with pytest.raises(ValueError, match="via='fmu'"):
        run_study(cases, settings, runtime="native", via="direct")


ENERGY_OUTPUTS = ["pinion_speed", "dte", "dte_rate", "mesh_force", "input_work", "output_work",
                  "mesh_dissipated_energy", "mesh_potential_energy", "pinion_kinetic_energy", "mesh_damping"]


def _pinion_trace(path, steps=400, h=1e-5):
    """The pinion mass model with a moving gear speed and torque: every output after each step."""
    params = {"mass_model": 1, "extra_pinion_inertia": 2e-3, "damping_reference": 1, "pinion_torque": 150.0,
              "gear_speed": 20.0}
    rows = []
    with MeshFMU(path, parameters=params) as fmu:
        for i in range(steps):
            fmu.set("gear_speed", 20.0 + 8.0 * math.sin(0.05 * i))
            fmu.set("pinion_torque", 150.0 + 30.0 * math.cos(0.03 * i))
            fmu.step(h)
            rows.append(fmu.get_reals(ENERGY_OUTPUTS))
    return np.array(rows)


@needs_compiler
@pytest.mark.parametrize("version", [2, 3])
def test_pinion_mass_model_and_energies_are_bit_identical_across_runtimes(native, fmus, version):
    """mass_model 1, damping_reference 1 and the energy outputs: the C model file and the Python
    slave give the same bits under fmpy, FMI 2.0 and 3.0."""
    ours = _pinion_trace(native[("B-1.37", version)].path)
    reference = _pinion_trace(fmus["B-1.37"].path)
    assert np.array_equal(ours, reference)
    assert reference[-1, ENERGY_OUTPUTS.index("input_work")] != 0.0  # the energies do move
