"""Corrupted FMU states: none is accepted with a non-finite field, none steps to a non-finite output
with OK, and none reaches undefined behaviour.

* Native runtime: tests/c_host/state_fuzz.c, compiled with a native FMU's own sources under
  -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all (the sanitizers end
  the run on the first undefined behaviour), makes thousands of corrupted byte strings from a real
  state in tooth separation and sends each through fmi2DeSerializeFMUstate and fmi2SetFMUstate.
* Python runtime: corrupted JSON states (values replaced by NaN, inf, huge numbers, wrong types and
  lengths) through the slave's deserialisation and setFMUstate.
"""

from __future__ import annotations

import json
import math
import random
import subprocess
import zipfile

import numpy as np
import pytest

from gear_fmu.export.build import build_fmu
from gear_fmu.export.native_export import SOURCES, find_compiler
from gear_fmu.runtime.slave import GearMeshSlave
from model import load_pair

from hosts import HEADERS

pytestmark = pytest.mark.slow  # pytest -m 'not slow' leaves it out (README)

FUZZ = __import__("pathlib").Path(__file__).parent / "c_host" / "state_fuzz.c"
SANITIZERS = ("-fsanitize=address,undefined,float-cast-overflow", "-fno-sanitize-recover=all")


def _sanitizer_flags(cc: str, folder) -> list[str]:
    """The sanitizer flags when this compiler and its runtime have them, else none."""
    probe = folder / "probe.c"
    probe.write_text("int main(void) { return 0; }\n")
    done = subprocess.run([cc, *SANITIZERS, "-o", str(folder / "probe"), str(probe)], capture_output=True)
    ran = done.returncode == 0 and subprocess.run([str(folder / "probe")], capture_output=True).returncode == 0
    return list(SANITIZERS) if ran else []


# The one-cycle B-1.37, and a hunting-period one (a crack and a pitch error: the knot tables, whose
# indices the saved phase and torque decide) with 3 torques.
FUZZED = {"one-cycle": ({}, 20), "hunting": ({"pinion.crack_tooth": 25, "pinion.crack_depth": 2e-3,
                                            "pinion.flank_deviations": [0.0] * 10 + [5e-6] + [0.0] * 39}, 3)}


@pytest.fixture(scope="module", params=sorted(FUZZED))
def fuzzer(tmp_path_factory, request):
    cc = find_compiler()
    if cc is None:
        pytest.skip("no C compiler on this machine")
    folder = tmp_path_factory.mktemp("fuzz")
    overrides, torques = FUZZED[request.param]
    spec = build_fmu(load_pair("B-1.37", overrides), folder / "b.fmu", torques=torques, runtime="native",
                     source_only=True)
    with zipfile.ZipFile(spec.path) as z:
        for name in z.namelist():
            if name.startswith("sources/"):
                (folder / name.split("/", 1)[1]).write_bytes(z.read(name))
    flags = _sanitizer_flags(cc, folder)
    exe = folder / "state_fuzz"
    done = subprocess.run([cc, "-std=c99", "-O1", "-g", "-ffp-contract=off", *flags, f"-I{folder}", f"-I{HEADERS}",
                           "-o", str(exe), str(FUZZ), *(str(folder / u) for u in SOURCES[2]),
                           "-lm"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return exe, bool(flags)


@pytest.mark.parametrize("seed", [1, 2])
def test_corrupted_native_states_are_refused_or_harmless_under_the_sanitizers(fuzzer, seed):
    exe, sanitized = fuzzer
    done = subprocess.run([str(exe), "4000", str(seed)], capture_output=True, text=True, timeout=600,
                          env={"ASAN_OPTIONS": "detect_leaks=1:abort_on_error=0", "UBSAN_OPTIONS": "print_stacktrace=1"})
    assert done.returncode == 0, done.stdout + done.stderr[-3000:]
    accepted, rejected = (int(w) for w in done.stdout.split()[1::2])
    assert accepted + rejected == 4000
    assert rejected > 2000 and accepted > 100  # both paths exercised: harmless flips pass, lies do not
    if not sanitized:
        pytest.skip("ran without sanitizers: this compiler has no ASan/UBSan runtime")


# ---------------------------------------------------------------- the Python runtime

def _slave(folder, tables):
    (folder / "tables.json").write_text(json.dumps(tables))
    slave = GearMeshSlave(instance_name="fuzz", resources=str(folder))
    slave.setup_experiment(0.0)
    slave.enter_initialization_mode()
    slave.pinion_torque, slave.gear_speed = 20.0, 2 * math.pi * 2700.0 / 50
    slave.exit_initialization_mode()
    return slave


def _corrupt(state: dict, rng: random.Random) -> dict:
    bad = [math.nan, math.inf, -math.inf, 1e308, -1.0, 0.0, 7, True, None, "x", [], {}]
    out = json.loads(json.dumps(state))
    key = rng.choice(["inputs", "parameters", "state", "params", "coef", "flags"])
    values = out[key]
    what = rng.random()
    if what < 0.8:
        values[rng.randrange(len(values))] = rng.choice(bad)
    elif what < 0.9:
        values.pop(rng.randrange(len(values)))
    else:
        out[key] = rng.choice(bad)
    return out


def _finite(state: dict) -> bool:
    numbers = [*state["inputs"], *state["state"], *state["params"], *state["coef"], state["flags"][3]]
    numbers += [v for v in state["parameters"] if type(v) is float]
    return all(math.isfinite(v) for v in numbers)


def test_corrupted_python_states_are_refused_or_harmless(tmp_path, tables_b137):
    slave = _slave(tmp_path, tables_b137)
    for i in range(2000):
        slave.do_step(i * 1e-5, 1e-5)
    good = json.loads(slave._fmu_state_to_bytes(slave._get_fmu_state()).decode())
    rng = random.Random(7)
    accepted = rejected = 0
    for _ in range(600):
        corrupted = _corrupt(good, rng)
        slave._set_fmu_state(good)
        before = len(slave.log_queue)
        slave._set_fmu_state(slave._fmu_state_from_bytes(json.dumps(corrupted).encode()))
        errors = [m for m in list(slave.log_queue)[before:] if m.status.name == "error"]
        now = slave._get_fmu_state()
        assert _finite(now), corrupted  # accepted or kept, never a non-finite field
        if errors:
            rejected += 1
            assert "FMU state refused" in errors[0].msg
            assert now == good  # the current state is kept
            continue
        accepted += 1
        for k in range(20):
            if slave.do_step(0.02 + k * 1e-5, 1e-5):
                assert np.all(np.isfinite(slave._state))
    assert rejected > 300 and accepted > 30
