"""Random FMI 2.0 and 3.0 call sequences against the native FMU, co-simulation and Model Exchange,
one-cycle and over the hunting period: no crash, no undefined behaviour (the sanitizers end the run
on the first), and no OK with a non-finite output.

tests/c_host/call_fuzz.c (FMI 2.0) and call_fuzz3.c (FMI 3.0) are compiled with the FMU's own sources under
-fsanitize=address,undefined,float-cast-overflow where this compiler has them. A fixed seed makes
each run reproducible; ``python benchmarks/fuzz_calls.py`` runs the large campaign the README
quotes.
"""

from __future__ import annotations

import subprocess
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description
from test_state_fuzz import FUZZED, _sanitizer_flags

from gear_fmu.export.build import build_fmu
from gear_fmu.export.native_export import SOURCES, find_compiler
from model import load_pair

pytestmark = pytest.mark.slow  # pytest -m 'not slow' leaves it out (README)

FUZZ = {2: Path(__file__).parent / "c_host" / "call_fuzz.c", 3: Path(__file__).parent / "c_host" / "call_fuzz3.c"}


def compile_fuzzer(folder: Path, overrides: dict, torques: int, sanitize: bool = True,
                   fmi_version: int = 2) -> tuple[Path, int, bool]:
    """(executable, number of variables, sanitized) of the call fuzzer over a pair's native FMU sources."""
    cc = find_compiler()
    spec = build_fmu(load_pair("B-1.37", overrides), folder / "b.fmu", torques=torques, runtime="native",
                     source_only=True, fmi_version=fmi_version)
    with zipfile.ZipFile(spec.path) as z:
        for name in z.namelist():
            if name.startswith("sources/"):
                (folder / name.split("/", 1)[1]).write_bytes(z.read(name))
    variables = max(v.valueReference for v in read_model_description(str(spec.path)).modelVariables)
    flags = _sanitizer_flags(cc, folder) if sanitize else []
    exe = folder / "call_fuzz"
    done = subprocess.run([cc, "-std=c99", "-O1", "-g", "-ffp-contract=off", *flags, f"-I{folder}", "-o", str(exe),
                           str(FUZZ[fmi_version]), *(str(folder / u) for u in SOURCES[fmi_version]),
                           "-lm"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return exe, variables, bool(flags)


def run_fuzzer(exe: Path, variables: int, sequences: int, seed: int, interface: str, timeout: float = 600,
               env: dict | None = None):
    """(sequences, calls, ok) of one run in an otherwise empty environment (``env`` added); a
    violation, a crash or undefined behaviour fails."""
    args = [str(exe), str(sequences), str(seed), str(variables)] + (["me"] if interface == "me" else [])
    done = subprocess.run(args, capture_output=True, text=True, timeout=timeout,
                          env={"ASAN_OPTIONS": "detect_leaks=1:abort_on_error=0", "UBSAN_OPTIONS": "print_stacktrace=1",
                               **(env or {})})
    assert done.returncode == 0, f"seed {seed} {interface}: exit {done.returncode}\n{done.stdout[-1500:]}{done.stderr[-3000:]}"
    words = done.stdout.split()
    return int(words[1]), int(words[3]), int(words[5])


@pytest.fixture(scope="module", params=[(name, v) for name in sorted(FUZZED) for v in (2, 3)],
                ids=lambda p: f"{p[0]}-fmi{p[1]}")
def fuzzer(tmp_path_factory, request):
    if find_compiler() is None:
        pytest.skip("no C compiler on this machine")
    name, version = request.param
    overrides, torques = FUZZED[name]
    return compile_fuzzer(tmp_path_factory.mktemp("calls"), overrides, torques, fmi_version=version)


@pytest.mark.parametrize("interface", ["cs", "me"])
def test_random_call_sequences_never_crash_nor_return_ok_with_a_non_finite_value(fuzzer, interface):
    exe, variables, sanitized = fuzzer
    sequences, calls, ok = run_fuzzer(exe, variables, 600, 7, interface)
    assert sequences == 600 and calls > 5_000
    assert 0.1 < ok / calls < 0.95  # the sequences reach the running states, not only refusals


def compile_python_fuzzer(folder: Path, overrides: dict, torques: int) -> tuple[Path, int, dict]:
    """(executable, number of variables, environment) of the call fuzzer over a pair's Python FMU:
    call_fuzz.c linked with tests/c_host/dl_forward.c, which loads the FMU's library as a host does
    (the launcher in front of PythonFMU; no Python in the executable, nothing preloaded)."""
    import fmpy

    spec = build_fmu(load_pair("B-1.37", overrides), folder / "p.fmu", torques=torques)
    with zipfile.ZipFile(spec.path) as z:
        z.extractall(folder / "x")
    (folder / "config.h").write_text(f'#define INSTANTIATION_TOKEN "{spec.tables["guid"]}"\n')
    exe = folder / "call_fuzz_dl"
    done = subprocess.run([find_compiler(), "-std=c99", "-O1", "-g", f"-I{folder}",
                           f"-I{Path(fmpy.__file__).parent / 'c-code'}", "-o", str(exe), str(FUZZ[2]),
                           str(FUZZ[2].parent / "dl_forward.c"), "-ldl", "-lm"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    variables = max(v.valueReference for v in read_model_description(str(spec.path)).modelVariables)
    env = {"FUZZ_FMU_LIBRARY": str(folder / "x" / "binaries" / "linux64" / f"{spec.model_name}.so"),
           "FUZZ_RESOURCE_URI": (folder / "x" / "resources").as_uri()}
    return exe, variables, env


@pytest.mark.parametrize("name", sorted(FUZZED))
def test_random_call_sequences_against_the_python_runtime_in_a_c_host(tmp_path, name):
    """The Python FMU through its launcher, in a C host with an empty environment: no crash, no hang,
    no OK with a non-finite output, over the one-cycle and the hunting-period FMU (co-simulation, the
    Python runtime's only interface). Before the fix, seed 11 found a getReal OK with inf in 303 calls."""
    if find_compiler() is None:
        pytest.skip("no C compiler on this machine")
    exe, variables, env = compile_python_fuzzer(tmp_path, *FUZZED[name])
    sequences, calls, ok = run_fuzzer(exe, variables, 300, 11, "cs", env=env)
    assert sequences == 300 and calls > 2_000
    assert 0.1 < ok / calls < 0.95  # the sequences reach the running states, not only refusals
