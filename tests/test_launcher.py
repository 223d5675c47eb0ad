"""The Python runtime's launcher (gear_fmu/native/launcher.c) in a plain C host.

tests/c_host/launcher_host.c links no Python and runs under ``env -i`` (no PATH, no LD_PRELOAD,
no PYTHON* variables): before the launcher, PythonFMU's library failed there with "undefined
symbol: _Py_NoneStruct", crashed on two of the three file-URI forms of FMI 2.0.5 and on a missing
resource folder, accepted any GUID and calls in the wrong state with OK, and kept 175 kB per
instantiate/free cycle.
"""

from __future__ import annotations

import subprocess
import zipfile
from pathlib import Path

import fmpy
import pytest

from gear_fmu.export.build import build_fmu
from gear_fmu.export.launcher import INNER_LIBRARY
from gear_fmu.export.native_export import find_compiler
from model import load_pair

COMPILER = find_compiler()
pytestmark = pytest.mark.skipif(COMPILER is None, reason="no C compiler on this machine (cc, gcc or clang)")
SOURCE = Path(__file__).parent / "c_host" / "launcher_host.c"
HEADERS = Path(fmpy.__file__).parent / "c-code"


@pytest.fixture(scope="module")
def host(tmp_path_factory):
    exe = tmp_path_factory.mktemp("launcher_host") / "launcher_host"
    done = subprocess.run([COMPILER, "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", f"-I{HEADERS}", "-o", str(exe),
                           str(SOURCE), "-ldl", "-lm"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return exe


def _unpack(spec, folder: Path) -> tuple[Path, str, Path]:
    """(the FMU's library, its GUID, its resources folder), extracted under ``folder``."""
    with zipfile.ZipFile(spec.path) as z:
        z.extractall(folder)
    return folder / "binaries" / "linux64" / f"{spec.model_name}.so", spec.tables["guid"], folder / "resources"


@pytest.fixture(scope="module")
def python_fmu(fmus, tmp_path_factory):
    return _unpack(fmus["B-1.37"], tmp_path_factory.mktemp("python fmu"))  # a space in the path on purpose


@pytest.fixture(scope="module")
def native_fmu(tmp_path_factory):
    folder = tmp_path_factory.mktemp("native")
    spec = build_fmu(load_pair("B-1.37"), folder / "n.fmu", runtime="native")
    return _unpack(spec, folder / "x")


def _run(host, library, guid, uri, *mode) -> subprocess.CompletedProcess:
    return subprocess.run(["env", "-i", str(host), str(library), guid, uri, *map(str, mode)],
                          capture_output=True, text=True, timeout=300)


def _uri(folder: Path) -> str:
    return folder.as_uri()  # file:///..., with the space as %20


def test_the_python_fmu_runs_in_a_host_without_python_to_the_native_bits(host, python_fmu, native_fmu):
    library, guid, resources = python_fmu
    python = _run(host, library, guid, _uri(resources), "run", 3000)
    native = _run(host, native_fmu[0], native_fmu[1], _uri(native_fmu[2]), "run", 3000)
    assert python.stdout.startswith("ok "), python.stdout + python.stderr
    assert native.stdout.startswith("ok "), native.stdout + native.stderr
    assert python.stdout == native.stdout  # dte and mesh force after 3000 steps, to all 17 digits
    assert python.stderr == ""  # a normal run logs nothing (logging off)


def test_every_file_uri_form_reaches_the_same_resources(host, python_fmu):
    library, guid, resources = python_fmu
    plain = str(resources).replace(" ", "%20")
    forms = [_uri(resources), "file:" + plain, "file://localhost" + plain, _uri(resources) + "/"]
    outputs = {form: _run(host, library, guid, form, "run", 50).stdout for form in forms}
    assert len(set(outputs.values())) == 1 and next(iter(outputs.values())).startswith("ok "), outputs


@pytest.mark.parametrize("location, message", [
    ("file:///no/such/folder", "/no/such/folder is not this FMU's resources folder (no slavemodule.txt in it)"),
    ("file://otherhost/x/resources", "names a remote host"),
    ("resources", "is not an absolute file URI"),
    ("file:///x/%zz", "has a broken %-escape"),
    ("", "fmuResourceLocation is empty"),
])
def test_a_bad_resource_location_is_refused_with_null_and_a_message(host, python_fmu, location, message):
    library, guid, _ = python_fmu
    done = _run(host, library, guid, location, "run", 10)
    assert done.returncode == 0 and done.stdout.strip() == "null", done.stdout + done.stderr
    assert f"[3] fmi2Instantiate: " in done.stderr and message in done.stderr


def test_a_wrong_guid_is_refused_with_null_and_a_message(host, python_fmu):
    library, guid, resources = python_fmu
    done = _run(host, library, "00000000-0000-0000-0000-000000000000", _uri(resources), "run", 10)
    assert done.stdout.strip() == "null"
    assert f"the GUID does not match this FMU's modelDescription.xml ({guid})" in done.stderr


def test_calls_in_the_wrong_state_are_errors_and_change_nothing(host, python_fmu, native_fmu):
    """The same statuses as the native runtime, call for call (3 = fmi2Error)."""
    expected = ("doStep_before_init=3 exit_before_enter=3 terminate_before_init=3 setup_nan=3 setup=0 enter=0 "
                "enter_again=3 exit=0 setup_mid_run=3 enter_mid_run=3 exit_mid_run=3 state_kept=1 doStep_on=0 "
                "terminate=0 doStep_after_terminate=3 setReal_after_terminate=3 getReal_after_terminate=0")
    for library, guid, resources in (python_fmu, native_fmu):
        done = _run(host, library, guid, _uri(resources), "lifecycle")
        assert done.stdout.strip() == expected, (library.name, done.stdout, done.stderr)
    python_log = _run(host, *python_fmu[:2], _uri(python_fmu[2]), "lifecycle").stderr
    for text in ("doStep called before the FMU was initialized", "the start time must be finite (got nan)",
                 "enterInitializationMode is only allowed once", "doStep called after terminate",
                 "pinion_torque cannot be set after terminate"):
        assert text in python_log, text


def test_instantiate_and_free_do_not_accumulate_memory(host, python_fmu):
    """Resident memory from cycle 100 to cycle 1000: 175 kB a cycle before (PythonFMU compiled and
    ran the whole slave module again per instance and kept it); about 1.3 kB now."""
    library, guid, resources = python_fmu
    done = _run(host, library, guid, _uri(resources), "cycles", 1000)
    assert done.stdout.startswith("rss "), done.stdout + done.stderr
    early, late = map(int, done.stdout.split()[1:])
    assert (late - early) / 900 < 20, f"{(late - early) / 900:.1f} kB per cycle"


def test_the_fmu_carries_the_launcher_in_front_of_pythonfmu(fmus):
    spec = fmus["B-1.37"]
    assert spec.launcher.startswith("linux64: gear-fmu's launcher")
    with zipfile.ZipFile(spec.path) as z:
        names = z.namelist()
        launcher = z.read(f"binaries/linux64/{spec.model_name}.so")
    assert f"binaries/linux64/{INNER_LIBRARY}" in names
    assert b"fmi2Instantiate: the GUID does not match" in launcher  # ours, not PythonFMU's library
