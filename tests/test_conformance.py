"""What third-party FMI tools and a call-sequence fuzzer found in the native runtime: each finding's
shortest call sequence, run in a fresh process (tests/conformance_child.py), so a crash fails the
test instead of killing pytest.

* Model Exchange of a hunting-period FMU: a huge mesh phase through setContinuousStates or a
  deserialised state reached the knot table's index (SIGSEGV); setContinuousStates was accepted in
  Event Mode.
* Another pair's FMU state was accepted (a NULL table read, or the other pair's tables).
* A source FMU exported its internal gm_* functions: two pairs' sources did not link together, and
  loaded RTLD_GLOBAL the second used the first one's tables.
* OK with an infinite output from huge but finite inputs.
* A multi-variable set that returned Error kept the elements before the bad one.
"""

from __future__ import annotations

import json
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description

from gear_fmu.export.build import build_fmu
from gear_fmu.export.native_export import SOURCES, find_compiler
from model import load_pair

pytestmark = pytest.mark.skipif(find_compiler() is None, reason="no C compiler")

CHILD = Path(__file__).with_name("conformance_child.py")
HUNTING = {"pinion.crack_tooth": 25, "pinion.crack_depth": 2e-3,
           "pinion.flank_deviations": [0.0] * 10 + [5e-6] + [0.0] * 39}


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    folder = tmp_path_factory.mktemp("conformance")
    small = {"torque_range": (150.0, 190.0), "torques": 3, "runtime": "native"}
    out = {
        "b2": build_fmu(load_pair("B-1.37"), folder / "b2.fmu", fmi_version=2, **small).path,
        "b3": build_fmu(load_pair("B-1.37"), folder / "b3.fmu", fmi_version=3, **small).path,
        "a2": build_fmu(load_pair("A"), folder / "a2.fmu", fmi_version=2, **small).path,
        "hunting2": build_fmu(load_pair("B-1.37", HUNTING), folder / "h2.fmu", fmi_version=2, **small).path,
        "hunting3": build_fmu(load_pair("B-1.37", HUNTING), folder / "h3.fmu", fmi_version=3, **small).path,
    }
    return out


def _run_child(scenario: str, *paths) -> subprocess.CompletedProcess:
    done = subprocess.run([sys.executable, str(CHILD), scenario, *map(str, paths)], capture_output=True, text=True,
                          timeout=120)  # a hang fails here
    assert done.returncode == 0, f"{scenario}: exit {done.returncode}\n{done.stderr[-2000:]}"
    return done


def _child(scenario: str, *paths) -> dict:
    return json.loads(_run_child(scenario, *paths).stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("key", ["hunting2", "hunting3"])
def test_a_huge_model_exchange_phase_is_refused_not_a_crash(fmus, key):
    out = _child("me_huge_phase", fmus[key])
    assert out["set"] == 2  # Discard: the states are kept
    assert out["derivatives"] == 0 and out["finite"]


@pytest.mark.parametrize("key", ["hunting2", "hunting3", "b2"])
def test_set_continuous_states_only_in_continuous_time_mode(fmus, key):
    out = _child("me_states_in_event_mode", fmus[key])
    assert out == {"in_event_mode": 3, "in_continuous_time_mode": 0}


@pytest.mark.parametrize("key", ["hunting2", "hunting3"])
def test_a_deserialised_state_with_a_huge_phase_is_refused(fmus, key):
    out = _child("me_deserialized_huge_phase", fmus[key])
    assert out == {"deserialize": 3, "derivatives_after": 0, "finite": True}


def test_another_pairs_fmu_state_is_refused(fmus):
    out = _child("foreign_state", fmus["b2"], fmus["a2"])
    mass_b = read_model_description(str(fmus["b2"]))
    assert out["set_state"] == 3 and out["step"] == 0
    start = {v.name: v.start for v in mass_b.modelVariables}
    assert out["equivalent_mass"] == pytest.approx(float(start["equivalent_mass"]), rel=1e-15)


def test_a_refused_multi_set_changes_nothing(fmus):
    out = _child("set_all_or_nothing", fmus["b2"])
    assert out["set"] == 3 and out["after"] == out["before"]


def test_a_huge_torque_never_gives_ok_with_an_infinite_output(fmus):
    """At the start (a static start at 1e200 N.m): exitInitializationMode is an Error and nothing
    after it returns OK with an infinite value; in a run: the step is refused and the outputs stay
    those of the last good step."""
    out = _child("huge_torque", fmus["b2"])
    assert out["init"] == 3 and out["step"] == 3 and (out["get"] == 3 or out["finite"])
    out = _child("huge_torque_in_run", fmus["b2"])
    assert out == {"step": 2, "get": 0, "finite": True}


def test_an_output_past_the_range_of_a_double_is_an_error(fmus):
    assert _child("huge_speed", fmus["b2"])["get"] == 3


@pytest.mark.parametrize("key", ["b2", "b3"])
def test_fmpy_ends_a_refused_run_with_an_exception_and_the_reason(fmus, key):
    """fmpy 0.3.32 retried a Discarded step forever: a NaN input is an Error now. Its default logger
    prints the FMU's reason without debug_logging, which names the variable and its range."""
    done = _run_child("fmpy_refusals", fmus[key])
    out = json.loads(done.stdout.strip().splitlines()[-1])
    fmi = "fmi2" if key == "b2" else "fmi3"
    assert out == {"nan_input": f"{fmi}DoStep failed with status 3 (error).",
                   "invalid_parameter": f"{fmi}ExitInitializationMode failed with status 3 (error)."}
    assert "input pinion_torque must be finite (got nan)" in done.stdout
    assert "damping_ratio must be in [0, 1) (got 1.5)" in done.stdout


def _sources(fmu: Path, folder: Path) -> Path:
    with zipfile.ZipFile(fmu) as z:
        for name in z.namelist():
            if name.startswith("sources/"):
                (folder / name.split("/", 1)[1]).parent.mkdir(parents=True, exist_ok=True)
                (folder / name.split("/", 1)[1]).write_bytes(z.read(name))
    return folder


HOST = r"""
#include <stdio.h>
#include <stdlib.h>
#include "fmi2FunctionTypes.h"
#define DECLARE(p) \
    fmi2InstantiateTYPE p##fmi2Instantiate; fmi2SetupExperimentTYPE p##fmi2SetupExperiment; \
    fmi2EnterInitializationModeTYPE p##fmi2EnterInitializationMode; \
    fmi2ExitInitializationModeTYPE p##fmi2ExitInitializationMode; fmi2DoStepTYPE p##fmi2DoStep; \
    fmi2GetRealTYPE p##fmi2GetReal; fmi2FreeInstanceTYPE p##fmi2FreeInstance;
DECLARE(B_)
DECLARE(A_)
#define RUN(p, guid, vr) do { \
    fmi2CallbackFunctions cb = {0}; \
    fmi2Component c = p##fmi2Instantiate("x", fmi2CoSimulation, guid, "file:///tmp", &cb, fmi2False, fmi2False); \
    fmi2ValueReference r = (fmi2ValueReference)atoi(vr); fmi2Real v = 0.0; \
    if (!c) return 2; \
    if (p##fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) || p##fmi2EnterInitializationMode(c) || \
        p##fmi2ExitInitializationMode(c) || p##fmi2DoStep(c, 0.0, 1e-5, fmi2True) || p##fmi2GetReal(c, &r, 1, &v)) \
        return 3; \
    printf("%.17g\n", v); p##fmi2FreeInstance(c); } while (0)
int main(int argc, char **argv) {
    if (argc != 5) return 1;
    RUN(B_, argv[1], argv[2]);
    RUN(A_, argv[3], argv[4]);
    return 0;
}
"""


def _start(fmu: Path, name: str) -> tuple[str, int, float]:
    md = read_model_description(str(fmu))
    var = next(v for v in md.modelVariables if v.name == name)
    return md.guid, var.valueReference, float(var.start)


def test_two_source_fmus_link_into_one_program_and_load_together(fmus, tmp_path):
    """Two pairs' sources with FMI2_FUNCTION_PREFIX, compiled with plain flags (no hidden visibility
    of our own) into one program: each reports its own equivalent mass. And both built as shared
    libraries without -fvisibility=hidden, loaded RTLD_GLOBAL into one process: no gm_* symbol is
    exported, and each uses its own tables."""
    cc = find_compiler()
    objects = []
    for prefix, key in (("B_", "b2"), ("A_", "a2")):
        src = _sources(fmus[key], tmp_path / key)
        for unit in SOURCES[2]:
            obj = tmp_path / f"{key}-{unit}.o"
            done = subprocess.run([cc, "-std=c99", "-O1", "-c", f"-DFMI2_FUNCTION_PREFIX={prefix}", f"-I{src}",
                                   str(src / unit), "-o", str(obj)], capture_output=True, text=True)
            assert done.returncode == 0, done.stderr
            objects.append(obj)
    (tmp_path / "host.c").write_text(HOST)
    exe = tmp_path / "host"
    done = subprocess.run([cc, "-std=c99", f"-I{tmp_path / 'b2'}", str(tmp_path / "host.c"), *map(str, objects),
                           "-o", str(exe), "-lm"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr  # no multiple definitions
    (guid_b, vr_b, mass_b), (guid_a, vr_a, mass_a) = _start(fmus["b2"], "equivalent_mass"), _start(fmus["a2"], "equivalent_mass")
    run = subprocess.run([str(exe), guid_b, str(vr_b), guid_a, str(vr_a)], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert [float(v) for v in run.stdout.split()] == [mass_b, mass_a] and mass_a != mass_b

    libraries = []
    for key in ("b2", "a2"):
        src = tmp_path / key
        lib = tmp_path / f"{key}.so"
        done = subprocess.run([cc, "-std=c99", "-O1", "-shared", "-fPIC", f"-I{src}",
                               *[str(src / u) for u in SOURCES[2]],
                               "-o", str(lib), "-lm"], capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        symbols = subprocess.run(["nm", "-D", "--defined-only", str(lib)], capture_output=True, text=True).stdout
        exported = [line.split()[-1] for line in symbols.splitlines() if line.split()]
        assert exported and all(name.startswith("fmi2") for name in exported), exported
        libraries.append(lib)
    guids = [_start(fmus[key], "equivalent_mass") for key in ("b2", "a2")]
    script = f"""
import ctypes, json
libs = [ctypes.CDLL(p, mode=ctypes.RTLD_GLOBAL) for p in {[str(p) for p in libraries]!r}]
out = []
for dll, (guid, vr) in zip(libs, {[(g, v) for g, v, _ in guids]!r}):
    dll.fmi2Instantiate.restype = ctypes.c_void_p
    dll.fmi2Instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p,
                                    ctypes.c_void_p, ctypes.c_int, ctypes.c_int]
    c = dll.fmi2Instantiate(b"x", 1, guid.encode(), b"file:///tmp", (ctypes.c_void_p * 5)(), 0, 0)
    dll.fmi2GetReal.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_uint), ctypes.c_size_t,
                                ctypes.POINTER(ctypes.c_double)]
    ref, value = (ctypes.c_uint * 1)(vr), (ctypes.c_double * 1)()
    status = dll.fmi2GetReal(c, ref, 1, value)
    out.append([status, value[0]])
print(json.dumps(out))
"""
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    got = json.loads(done.stdout)
    assert got == [[0, mass] for _, _, mass in guids]


@pytest.mark.parametrize("key", ["b2", "b3", "hunting2"])
def test_the_model_descriptions_nominals_are_the_instances(fmus, key):
    """modelDescription.xml declared 1e-5 m and 0.1 m/s where an instance returned 1.955e-5 and 0.357:
    the XML now carries what getNominalsOfContinuousStates gives at the start values."""
    from ctypes import c_double

    from fmpy import extract
    from fmpy.fmi2 import FMU2Model
    from fmpy.fmi3 import FMU3Model

    path = str(fmus[key])
    md = read_model_description(path)
    by_name = {v.name: v for v in md.modelVariables}
    declared = [float(by_name[n].nominal) for n in ("dte", "velocity_state", "mesh_phase")]
    cls = FMU3Model if md.fmiVersion.startswith("3") else FMU2Model
    fmu = cls(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.modelExchange.modelIdentifier,
              instanceName="nominals")
    fmu.instantiate()
    if cls is FMU2Model:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
    else:
        fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    nominals = (c_double * 6)()
    fmu.getNominalsOfContinuousStates(nominals, 6)
    fmu.terminate()
    fmu.freeInstance()
    assert declared[0] != 1e-5 and declared[1] != 0.1
    assert declared == pytest.approx(list(nominals[:3]), rel=1e-12)


def test_a_log_message_names_the_function_not_its_call_site_label(fmus):
    from gear_fmu.systems.host import MeshFMU

    with MeshFMU(fmus["b2"]) as fmu:
        from ctypes import POINTER, c_double, c_int, c_size_t, c_void_p

        call = fmu._fmu.dll.fmi2GetEventIndicators  # a Model Exchange function on a co-simulation instance
        call.argtypes, call.restype = [c_void_p, POINTER(c_double), c_size_t], c_int
        assert call(fmu._fmu.component, (c_double * 2)(), 2) == 3
        text = " ".join(m for _, m in fmu.messages)
    assert "getEventIndicators is a Model Exchange function" in text and "(number of" not in text


def test_the_python_fmus_outputs_are_calculated_initial_unknowns(tmp_path):
    """PythonFMU declared the 16 outputs initial="exact" with their values at the default parameters:
    with pinion_torque = 160 N.m the FMU Compliance Checker found gear_torque 160 against an exact
    start of 170. They are now initial="calculated" without a start, listed in InitialUnknowns, as
    in the native FMU's model description, and fmpy's validation (the FMI 2.0 schema and rules) is
    clean."""
    from fmpy import simulate_fmu
    from fmpy.validation import validate_fmu

    path = build_fmu(load_pair("B-1.37"), tmp_path / "py.fmu", torque_range=(150.0, 190.0), torques=3).path
    md = read_model_description(str(path))
    outputs = [v for v in md.modelVariables if v.causality == "output"]
    assert len(outputs) == 18 and all(v.initial == "calculated" and v.start is None for v in outputs)
    assert {u.variable.name for u in md.initialUnknowns} == {v.name for v in outputs}
    assert validate_fmu(str(path)) == []
    native = read_model_description(str(build_fmu(load_pair("B-1.37"), tmp_path / "n.fmu", torque_range=(150.0, 190.0),
                                                  torques=3, runtime="native").path))
    assert {v.name: v.initial for v in native.modelVariables if v.causality == "output"} == {
        v.name: v.initial for v in outputs}
    result = simulate_fmu(str(path), stop_time=1e-4, output_interval=1e-4, start_values={"pinion_torque": 160.0})
    assert result["gear_torque"][0] == 160.0
