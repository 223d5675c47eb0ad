"""The native companions (motor, load, shaft in C) against their PythonFMU twins, and Python-free systems.

* Interface: the same variables (names, causalities, variabilities) in both runtimes.
* Numbers: each companion driven by the same input history in both runtimes gives the same bits.
  The PythonFMU companions are the reference; the load's closed-form step is also checked against
  an independent integration (solve_ivp) of J w' = T - c w - T_c.
* Systems: the drivetrain of native FMUs gives the same trajectory as the Python one, and
  ``gear-fmu ssp ... --runtime native`` writes an archive with no PythonFMU in it, whose libraries
  need no libpython, which libcosim runs to the numbers of the Python archive.
"""

from __future__ import annotations

import math
import shutil
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu
from scipy.integrate import solve_ivp

from gear_fmu.cli import main
from gear_fmu.fmu_info import input_derivative_order
from gear_fmu.export.companion_export import COMPANIONS, build_native_companion
from gear_fmu.systems.host import MeshFMU
from gear_fmu.export.native_export import find_compiler
from gear_fmu.systems.system import libcosim_available, run_fmpy, run_libcosim
from gear_fmu.systems.library import companion_fmu, drivetrain_fmus, drivetrain_system

pytestmark = pytest.mark.slow  # pytest -m 'not slow' leaves it out (README)

MOTOR_STALL, MOTOR_NO_LOAD = 200.0, 400.0  # the companion's defaults (gear_fmu/companions/motor.py)
needs_compiler = pytest.mark.skipif(find_compiler() is None, reason="no C compiler on this machine")
INPUTS = {"motor": ["speed"], "load": ["torque"], "shaft": ["torque", "output_speed"]}


@pytest.fixture(scope="module")
def pairs_of_fmus():
    if find_compiler() is None:
        pytest.skip("no C compiler on this machine")
    return {name: {rt: companion_fmu(name, runtime=rt) for rt in ("python", "native")} for name in COMPANIONS}


@pytest.mark.parametrize("name", list(COMPANIONS))
def test_same_interface_in_both_runtimes(pairs_of_fmus, name):
    described = {rt: read_model_description(str(p)) for rt, p in pairs_of_fmus[name].items()}
    python, native = ({v.name: (v.causality, v.variability) for v in d.modelVariables} for d in described.values())
    me_locals = {k: v for k, v in native.items() if k not in python}  # Model Exchange's, native only
    assert {k: v for k, v in native.items() if k in python} == python
    assert all(v == ("local", "continuous") for v in me_locals.values())
    assert (len(me_locals) > 0) == (name != "motor")
    assert validate_fmu(str(pairs_of_fmus[name]["native"])) == []
    assert all(v.unit for v in described["native"].modelVariables)  # every variable declares its unit


def _drive(path, name, history, parameters):
    """Outputs after each step of 1e-4 s, with the inputs of ``history`` (one row per step)."""
    outputs = [v.name for v in read_model_description(str(path)).modelVariables if v.causality == "output"]
    rows = []
    with MeshFMU(path, name, parameters=parameters) as fmu:
        vrs = [fmu.vr(v) for v in INPUTS[name]]
        out = [fmu.vr(v) for v in outputs]
        for values in history:
            fmu.set_reals(vrs, list(values))
            fmu.step(1e-4)
            rows.append(fmu.get_reals_vr(out))
    return np.array(rows)


@pytest.mark.parametrize(
    "name, parameters",
    [
        ("motor", {}),
        ("load", {"load_step_time": 0.05, "load_step_torque": 140.0, "initial_speed": 3.0}),
        ("load", {"viscous": 0.0}),
        ("shaft", {"inertia": 0.0077, "initial_twist": 1e-3}),
    ],
)
def test_native_companions_give_the_python_companions_bits(pairs_of_fmus, name, parameters):
    t = np.arange(1000) * 1e-4
    history = np.column_stack([120.0 + 80.0 * np.sin(2 * math.pi * 30 * t), 50.0 * t / t[-1]])[:, : len(INPUTS[name])]
    python = _drive(pairs_of_fmus[name]["python"], name, history, parameters)
    native = _drive(pairs_of_fmus[name]["native"], name, history, parameters)
    assert np.all(np.isfinite(python)) and np.ptp(python, axis=0).max() > 0
    assert np.array_equal(native, python)


def test_the_load_step_against_an_independent_integration(pairs_of_fmus):
    """J w' = T - c w - T_c with T held: the exact step against solve_ivp at rtol 1e-10."""
    j, c, tc, torque, w0 = 0.05, 0.5, 100.0, 160.0, 3.0
    rows = _drive(
        pairs_of_fmus["load"]["native"],
        "load",
        np.full((200, 1), torque),
        {"inertia": j, "viscous": c, "load_torque": tc, "initial_speed": w0},
    )
    sol = solve_ivp(
        lambda t, y: [(torque - c * y[0] - tc) / j, torque * y[0], c * y[0] ** 2 + tc * y[0]],
        (0, 0.02),
        [w0, 0.0, 0.0],
        rtol=1e-12,
        atol=1e-12,
        dense_output=True,
    )
    speed, work, input_work = rows[-1, 0], rows[-1, 1], rows[-1, 2]  # speed, work, input_work in XML order
    expect = sol.sol(0.02)
    assert speed == pytest.approx(expect[0], rel=1e-10)
    assert input_work == pytest.approx(expect[1], rel=1e-9) and work == pytest.approx(expect[2], rel=1e-9)


@pytest.mark.parametrize("accel", [0.0, -2.0e6])
def test_the_load_follows_input_derivatives_to_the_closed_form(pairs_of_fmus, accel):
    """J w' + c w = T(s) - T_c with T(s) = T + T' s + T'' s^2 / 2 over one step of 2 ms: the
    solution is the polynomial w_p = A + B s + C s^2 (c C = T''/2, 2 J C + c B = T', J B + c A =
    T - T_c) plus (w0 - A) exp(-s/tau). The ramp step (RK4 of the Model Exchange rates) lands on it,
    the held step does not; the input then holds the ramp's end value, and the next step is held."""
    j, c, tc, w0, t0, t1, h = 0.05, 0.5, 100.0, 3.0, 130.0, 4000.0, 2e-3
    cc = 0.5 * accel / c
    b = (t1 - 2 * j * cc) / c
    a = (t0 - tc - j * b) / c
    exact = a + b * h + cc * h * h + (w0 - a) * math.exp(-h * c / j)
    parameters = {
        "inertia": j,
        "viscous": c,
        "load_torque": tc,
        "load_step_torque": tc,
        "initial_speed": w0,
        "torque": t0,
    }
    path = pairs_of_fmus["load"]["native"]
    assert input_derivative_order(path) == 2 and input_derivative_order(pairs_of_fmus["load"]["python"]) == 0
    with MeshFMU(path, "ramp", parameters=parameters) as fmu, MeshFMU(path, "held", parameters=parameters) as held:
        vr = fmu.vr("torque")
        fmu.raw.setRealInputDerivatives([vr, vr], [1, 2], [t1, accel])
        fmu.step(h)
        held.step(h)
        assert fmu.get("speed") == pytest.approx(exact, rel=1e-11)
        assert abs(held.get("speed") - exact) > 1e-3
        assert fmu.get("torque") == t0 + t1 * h + 0.5 * accel * h * h
        end = fmu.get("speed")
        fmu.step(h)  # the derivatives were for one step: now T is held at the ramp's end
        s = (fmu.get("torque") - tc) / c
        assert fmu.get("speed") == pytest.approx(s + (end - s) * math.exp(-h * c / j), rel=1e-11)


@needs_compiler
def test_the_motor_torque_follows_its_ramped_speed_and_bad_derivatives_are_refused(pairs_of_fmus):
    from fmpy.fmi1 import FMICallException

    with MeshFMU(pairs_of_fmus["motor"]["native"], "motor", parameters={"speed": 100.0}) as fmu:
        vr = fmu.vr("speed")
        fmu.raw.setRealInputDerivatives([vr], [1], [1000.0])
        fmu.step(1e-3)
        assert fmu.get("torque") == pytest.approx(MOTOR_STALL * (1 - 101.0 / MOTOR_NO_LOAD), rel=1e-14)
        for order, ref, value in ((3, vr, 1.0), (1, fmu.vr("torque"), 1.0), (1, vr, float("nan"))):
            with pytest.raises(FMICallException, match="status 3"):
                fmu.raw.setRealInputDerivatives([ref], [order], [value])
        messages = " ".join(m for _, m in fmu.messages)
        assert "order 3 are not supported" in messages and "not an input" in messages and "must be finite" in messages


@needs_compiler
def test_companion_statuses(tmp_path):
    from fmpy.fmi1 import FMICallException

    path = build_native_companion("load", tmp_path / "load.fmu")
    with pytest.raises(Exception, match="inertia must be finite and > 0 kg.m2"):
        MeshFMU(path, "bad", parameters={"inertia": 0.0})
    with MeshFMU(path, "load") as fmu:
        fmu.step(1e-4)
        with pytest.raises(FMICallException, match="status 3"):
            fmu.set("inertia", 1.0)  # fixed after initialisation
        with pytest.raises(FMICallException, match="status 3"):
            fmu.set("speed", 1.0)  # an output
        fmu.set("torque", float("nan"))
        t, speed = fmu.time, fmu.get("speed")
        status = fmu.raw._functions["fmi2DoStep"](fmu.raw.component, t, 1e-4, 1)  # without fmpy's raise
        assert status == 3 and fmu.get("speed") == speed  # Error (no retry takes it), state kept, as the mesh
        assert any("input torque must be finite" in m for _, m in fmu.messages)


@pytest.mark.parametrize("name, port", [("load", "torque"), ("shaft", "output_speed")])
def test_a_non_finite_input_is_an_error_with_the_state_kept_in_both_runtimes(pairs_of_fmus, name, port):
    """The Python companions kept NaN in their state and returned a silent Discard; now, as the
    native ones and the mesh: Error with the reason, the state kept, and a finite input goes on."""
    for runtime in ("python", "native"):
        with MeshFMU(pairs_of_fmus[name][runtime], name) as fmu:
            fmu.step(1e-4)
            t, speed = fmu.time, fmu.get("speed")
            fmu.set(port, float("nan"))
            status = fmu.raw._functions["fmi2DoStep"](fmu.raw.component, t, 1e-4, 1)  # without fmpy's raise
            assert status == 3 and fmu.get("speed") == speed, runtime
            assert any(f"input {port} must be finite (got nan)" in m for _, m in fmu.messages), runtime
            fmu.set(port, 0.0)
            fmu.step(1e-4)
            assert math.isfinite(fmu.get("speed"))


@needs_compiler
def test_companion_sources_compile_cleanly_on_their_own(tmp_path):
    cc = find_compiler()
    for name in COMPANIONS:
        path = build_native_companion(name, tmp_path / f"{name}.fmu")
        folder = tmp_path / name
        with zipfile.ZipFile(path) as z:
            z.extractall(folder)
        units = [f"sources/{u}" for u in ("companion.c", "gm_state.c", f"{name}.c", "fmi2Functions.c")]
        done = subprocess.run(
            [
                cc,
                "-std=c99",
                "-O2",
                "-Wall",
                "-Wextra",
                "-pedantic",
                "-Werror",
                "-fPIC",
                "-shared",
                "-Isources",
                "-o",
                "x.so",
                *units,
                "-lm",
            ],
            cwd=folder,
            capture_output=True,
            text=True,
        )
        assert done.returncode == 0, done.stderr


# ---------------------------------------------------------------- systems without Python


@pytest.fixture(scope="module")
def drivetrains():
    if find_compiler() is None:
        pytest.skip("no C compiler on this machine")
    return {rt: drivetrain_system(drivetrain_fmus(rt)) for rt in ("python", "native")}


def test_the_native_drivetrain_gives_the_python_drivetrain_bits(drivetrains):
    record = {"mesh": ["dte", "pinion_speed", "input_work"], "load": ["speed", "work"], "motor": ["torque"]}
    a = run_fmpy(drivetrains["python"], 0.02, 1e-5, record)
    b = run_fmpy(drivetrains["native"], 0.02, 1e-5, record)
    for key in a:
        assert np.array_equal(a[key], b[key]), key


def _python_inside(archive) -> list[str]:
    """What in an SSP archive's FMUs belongs to PythonFMU: Python files, its launcher, libpython links."""
    found = []
    with zipfile.ZipFile(archive) as ssp:
        for member in (n for n in ssp.namelist() if n.endswith(".fmu")):
            with zipfile.ZipFile(ssp.open(member)) as fmu:
                for name in fmu.namelist():
                    data = fmu.read(name)
                    if (
                        name.endswith(".py")
                        or "pythonfmu" in name.lower()
                        or b"libpython" in data
                        or b"Py_Initialize" in data
                        or b"_Py_NoneStruct" in data
                    ):
                        found.append(f"{member}:{name}")
    return found


@pytest.mark.parametrize("system", ["drivetrain", "two-stage"])
def test_native_ssp_archives_hold_no_python_and_run_like_the_python_ones(tmp_path, system):
    if find_compiler() is None:
        pytest.skip("no C compiler on this machine")
    archives = {}
    for runtime in ("python", "native"):
        archives[runtime] = tmp_path / f"{runtime}.ssp"
        assert main(["ssp", system, "-o", str(archives[runtime]), "--runtime", runtime]) == 0
    assert _python_inside(archives["python"])  # the check finds PythonFMU where it is
    assert _python_inside(archives["native"]) == []
    if shutil.which("readelf"):
        with zipfile.ZipFile(archives["native"]) as ssp:
            for member in (n for n in ssp.namelist() if n.endswith(".fmu")):
                with zipfile.ZipFile(ssp.open(member)) as fmu:
                    lib = next(n for n in fmu.namelist() if n.startswith("binaries/linux64/"))
                    (tmp_path / "lib.so").write_bytes(fmu.read(lib))
                needed = subprocess.run(
                    ["readelf", "-d", str(tmp_path / "lib.so")], capture_output=True, text=True
                ).stdout
                libraries = sorted(
                    w.strip("[]")
                    for line in needed.splitlines()
                    if "(NEEDED)" in line
                    for w in line.split()
                    if w.startswith("[")
                )
                assert set(libraries) <= {"libc.so.6", "libm.so.6"}, (member, libraries)
    if not libcosim_available():
        pytest.skip("libcosimpy is not installed")
    step = 1e-5 if system == "drivetrain" else 5e-6
    record = {"load": ["speed"]}
    runs = {rt: run_libcosim(None, 300 * step, step, record, ssp=path) for rt, path in archives.items()}
    assert np.nanmax(runs["native"]["load.speed"]) > 0
    assert np.array_equal(runs["native"]["load.speed"], runs["python"]["load.speed"], equal_nan=True)


@pytest.mark.parametrize("runtime", ["python", "native"])
@pytest.mark.parametrize(
    ("name", "source", "output"), [("motor", "speed", "torque"), ("shaft", "output_speed", "shaft_torque")]
)
def test_an_output_of_a_non_finite_input_is_an_error_not_a_nan(pairs_of_fmus, runtime, name, source, output):
    """The motor's torque follows its speed input and the shaft's torque its output speed: with a
    NaN there, reading the output is an Error naming it (both runtimes), never a NaN with OK."""
    with MeshFMU(pairs_of_fmus[name][runtime], instance_name=name) as fmu:
        fmu.set(source, math.nan)
        with pytest.raises(Exception, match="fmi2GetReal"):
            fmu.get_reals([output])
        assert any(status == 3 and f"{output} is not finite" in m for status, m in fmu.messages)
        fmu.set(source, 10.0)
        assert math.isfinite(fmu.get_reals([output])[0])
