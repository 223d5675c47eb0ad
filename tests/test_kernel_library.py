"""The C kernel library in the Python FMU (gear_fmu/native/kernel_abi.c) against kernel.py.

The library is the native runtime's kernel; kernel.py is the reference, run compiled by numba and
interpreted. They must agree bit for bit on hard cases: tooth separation and back-flank impacts
(many edge events per step), a reversed speed, and whole sweep points.
"""

import ctypes
import math
import zipfile

import numpy as np
import pytest

from gear_fmu.export.build import build_fmu
from gear_fmu.fmu_info import tables_from_fmu
from gear_fmu.export.native_export import find_compiler
from gear_fmu.runtime import kernel, kernel_loader
from model import load_pair

pytestmark = [pytest.mark.slow, pytest.mark.skipif(find_compiler() is None, reason="no C compiler: no kernel library is built")]


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    folder = tmp_path_factory.mktemp("kernel_library")
    spec = build_fmu(load_pair("B-1.37"), folder / "b137.fmu")
    with zipfile.ZipFile(spec.path) as z:
        names = [n for n in z.namelist() if n.endswith("_kernel.so")]
        assert len(names) == 1, "the Python FMU carries its compiled kernel"
        z.extractall(folder / "x")
    compiled = kernel_loader.CompiledKernel(ctypes.CDLL(str(folder / "x" / names[0])), kernel.interpreted())
    return compiled, tables_from_fmu(spec.path)


def _setup(tables, speed, zeta, b, torque):
    t = tables["etc"]  # with its unloaded transmission error: every term of the kernel takes part
    coef = np.array([t["mean"][5], *t["cos"][5], *t["sin"][5], t["ute_mean"][5], *t["ute_cos"][5], *t["ute_sin"][5]])
    mass = tables["equivalent_mass"]
    p = kernel.new_params()
    rate = tables["teeth_gear"] * speed
    fn = math.sqrt(coef[0] / mass) / (2 * math.pi)
    p[:8] = [mass, 2 * zeta * math.sqrt(mass * coef[0]), torque / tables["base_radius_pinion"], rate, b, 1.0,
            min(2 * math.pi / (64 * abs(rate)), 1 / (64 * fn)), tables["base_radius_gear"] * speed]
    state = kernel.new_state()
    state[kernel.DTE] = b + p[kernel.LOAD] / coef[0]
    state[kernel.CONTACT] = 1.0
    return coef, p, state


@pytest.mark.parametrize("speed,zeta,b,torque", [
    (2 * math.pi * 2650.0 / 50, 0.02, 1e-5, 170.0),   # near resonance: separation every cycle
    (2 * math.pi * 2400.0 / 50, 0.005, 2e-6, 20.0),   # light load, low damping: back-flank impacts
    (-2 * math.pi * 1800.0 / 50, 0.04, 1e-5, -120.0),  # reversed speed and torque
])
def test_library_advance_is_bit_identical_to_kernel_py(library, speed, zeta, b, torque):
    compiled, tables = library
    twin = kernel.interpreted()
    harmonics = int(tables["harmonics"])
    coef, p, start = _setup(tables, speed, zeta, b, torque)
    runs = {}
    for name, k in (("library", compiled), ("numba", kernel), ("python", twin)):
        state = start.copy()
        out, events = [], 0
        for _ in range(600 if name != "python" else 150):
            events += k.advance(state, coef, harmonics, p, k.NO_KNOTS, 3e-5)
            out.append(state.copy())
        runs[name] = (np.array(out), events)
    assert np.array_equal(runs["library"][0], runs["numba"][0])
    assert np.array_equal(runs["library"][0][:150], runs["python"][0])
    if torque > 20:
        assert runs["library"][1] > 50  # the case really crosses the backlash edges
    modes = set(runs["library"][0][:, kernel.CONTACT])
    assert len(modes) >= 2


def test_library_sweep_point_equals_stepping_and_numba(library):
    compiled, tables = library
    harmonics = int(tables["harmonics"])
    coef, p, start = _setup(tables, 2 * math.pi * 2650.0 / 50, 0.02, 1e-5, 170.0)
    period, spc, n = 1 / 2650.0, 16, 160
    results = []
    for k in (compiled, kernel):
        state = start.copy()
        q, contact = np.empty(n), np.empty(n, dtype=np.int64)
        assert k.sweep_point(state, coef, harmonics, p, k.NO_KNOTS, period, 40, spc, q, contact) == 0
        results.append((state, q, contact))
    stepped = start.copy()
    for _ in range(40):
        compiled.advance(stepped, coef, harmonics, p, compiled.NO_KNOTS, period)
    q_step = []
    for _ in range(n):
        compiled.advance(stepped, coef, harmonics, p, compiled.NO_KNOTS, period / spc)
        q_step.append(stepped[kernel.DTE])
    (s_lib, q_lib, c_lib), (s_nb, q_nb, c_nb) = results
    assert np.array_equal(q_lib, q_nb) and np.array_equal(c_lib, c_nb) and np.array_equal(s_lib, s_nb)
    assert np.array_equal(q_lib, np.array(q_step)) and np.array_equal(s_lib, stepped)
    assert 0 in set(c_lib)  # the teeth separate in the recorded cycles


def test_library_interpolates_the_fmus_own_tables(library):
    compiled, tables = library
    grid = np.asarray(tables["torque"])
    t = tables["etc"]
    table = np.column_stack([t["mean"], t["cos"], t["sin"], t["ute_mean"], t["ute_cos"], t["ute_sin"]])
    for value in (grid[0] / 2, grid[0], 0.3 * grid[3] + 0.7 * grid[4], grid[-1], 2 * grid[-1]):
        a, b = np.zeros(table.shape[1]), np.zeros(table.shape[1])
        assert compiled.interpolate_compiled(True, value, a) == kernel.interpolate(grid, table, value, b)
        assert np.array_equal(a, b)


CHILD = """
import sys, json
from fmpy import simulate_fmu
r = simulate_fmu(sys.argv[1], stop_time=0.004, step_size=1e-5, output=["dte", "mesh_force", "contact_state"],
                 start_values={"gear_speed": 2 * 3.141592653589793 * 2650.0 / 50, "damping_ratio": 0.02, "half_backlash": 1e-5})
print(json.dumps({"numba": "numba" in sys.modules, "dte": r["dte"].tolist(), "force": r["mesh_force"].tolist(),
                  "contact": r["contact_state"].tolist()}))
"""


def test_fmu_with_library_starts_without_numba_and_equals_the_numba_fmu(tmp_path):
    """In a fresh process the default Python FMU never imports numba, and its trajectory through a
    separating resonance is bit-identical to the FMU built with the numba kernel."""
    import json
    import subprocess
    import sys

    runs = {}
    for name, compiled in (("library", None), ("numba", False)):
        path = build_fmu(load_pair("B-1.37"), tmp_path / f"{name}.fmu", compiled_kernel=compiled).path
        done = subprocess.run([sys.executable, "-c", CHILD, str(path)], capture_output=True, text=True, timeout=300,
                              env={**__import__("os").environ, "GEAR_FMU_KERNEL_CACHE": str(tmp_path / "kc")})
        assert done.returncode == 0, done.stderr[-2000:]
        runs[name] = json.loads(done.stdout.strip().splitlines()[-1])
    assert runs["library"]["numba"] is False and runs["numba"]["numba"] is True
    for key in ("dte", "force", "contact"):
        assert runs["library"][key] == runs["numba"][key]
    assert 0 in runs["library"]["contact"]


def test_cli_build_with_and_without_the_kernel_library(tmp_path, capsys):
    from gear_fmu.cli import main

    assert main(["build", "B-1.37", "-o", str(tmp_path / "a.fmu")]) == 0
    assert "kernel compiled in" in capsys.readouterr().out
    assert main(["build", "B-1.37", "-o", str(tmp_path / "b.fmu"), "--no-kernel-library"]) == 0
    assert "numba kernel" in capsys.readouterr().out
    libraries = {name: [n for n in zipfile.ZipFile(tmp_path / name).namelist() if n.endswith("_kernel.so")]
                 for name in ("a.fmu", "b.fmu")}
    assert len(libraries["a.fmu"]) == 1 and libraries["b.fmu"] == []
    assert main(["build", "B-1.37", "-o", str(tmp_path / "c.fmu"), "--no-kernel-library", "--runtime", "native"]) == 2
    assert "python runtime only" in capsys.readouterr().err


def _replace_member(fmu, suffix, data, out):
    """A copy of ``fmu`` with the member ending in ``suffix`` replaced by ``data``."""
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            dst.writestr(item, data if item.filename.endswith(suffix) else src.read(item.filename))
    return out


def test_a_library_that_does_not_load_falls_back_to_kernel_py(tmp_path):
    """A corrupt (or foreign-platform) kernel library is skipped quietly: the FMU runs kernel.py
    with numba and gives the same trajectory."""
    import json
    import os
    import subprocess
    import sys

    good = build_fmu(load_pair("B-1.37"), tmp_path / "good.fmu").path
    bad = _replace_member(good, "_kernel.so", b"this is not a shared library", tmp_path / "bad.fmu")
    env = {**os.environ, "GEAR_FMU_KERNEL_CACHE": str(tmp_path / "kc")}
    runs = {}
    for name, path in (("good", good), ("bad", bad)):
        done = subprocess.run([sys.executable, "-c", CHILD, str(path)], capture_output=True, text=True, timeout=300, env=env)
        assert done.returncode == 0, done.stderr[-2000:]
        runs[name] = json.loads(done.stdout.strip().splitlines()[-1])
    assert runs["good"]["numba"] is False and runs["bad"]["numba"] is True
    assert runs["good"]["dte"] == runs["bad"]["dte"] and runs["good"]["contact"] == runs["bad"]["contact"]


def test_a_library_built_for_other_tables_is_refused_with_its_reason(tmp_path):
    """A kernel library whose tables do not match the FMU's (a corrupt FMU) refuses to initialise,
    naming the problem; the host process lives on."""
    from gear_fmu.systems.host import FMUInitializationError, MeshFMU

    pair = load_pair("B-1.37")
    own = build_fmu(pair, tmp_path / "own.fmu").path
    other = build_fmu(pair, tmp_path / "other.fmu", torques=12).path
    with zipfile.ZipFile(other) as z:
        foreign = z.read(next(n for n in z.namelist() if n.endswith("_kernel.so")))
    mixed = _replace_member(own, "_kernel.so", foreign, tmp_path / "mixed.fmu")
    with pytest.raises(FMUInitializationError, match="compiled kernel library does not match its tables"):
        MeshFMU(mixed, "mixed")
    with MeshFMU(own, "own") as fmu:  # the process and a sound FMU still work
        fmu.raw.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-4)


def test_the_in_process_paths_run_the_compiled_library_and_give_the_numba_bits(tmp_path, monkeypatch, tables_b137):
    """A direct sweep point (DirectStepper, the in-process slave) runs the C library compiled for its
    tables, once, into the cache (the Python FMU of the same tables carries a copy of it, so a build
    compiles it once for both); without a compiler it runs kernel.py. Both give the same bits."""
    import uuid

    from gear_fmu.analysis import steppers
    from gear_fmu.export import compiler

    monkeypatch.setenv("GEAR_FMU_CACHE", str(tmp_path / "cache"))

    def record(tables):
        stepper = steppers.DirectStepper(tables, {"pinion_torque": 170.0, "gear_speed": 2 * math.pi * 2600 / 50})
        try:
            q, contact = np.zeros(256), np.zeros(256, dtype=np.int64)
            stepper.run_point(1 / 2600, 40, 16, q, contact)
            return type(stepper.slave._kernel).__name__, q, contact
        finally:
            stepper.close()

    kind, q, contact = record(tables_b137)
    libraries = list((tmp_path / "cache" / "kernel-libraries").rglob("gear_fmu_kernel*"))
    assert kind == "CompiledKernel" and len(libraries) == 1
    build_fmu(load_pair("B-1.37"), tmp_path / "b137.fmu")  # its kernel library is a copy of that one
    assert list((tmp_path / "cache" / "kernel-libraries").rglob("gear_fmu_kernel*")) == libraries
    monkeypatch.setattr(compiler, "find_compiler", lambda: None)
    fallback = dict(tables_b137, guid=str(uuid.uuid4()))
    kind_numba, q_numba, contact_numba = record(fallback)
    assert kind_numba != "CompiledKernel"
    assert np.array_equal(q, q_numba) and np.array_equal(contact, contact_numba)
