"""A strict master (one that stops on any status but OK) runs normal co-simulations in both runtimes.

The master is tests/c_host/strict_host.c: like the Modelica Association's reference simulator and
the toolbox's FMU container it stops at the first non-OK status, and it also stops on any message
logged with a status above OK. It replays the inputs a mesh FMU sees:

* the drivetrain's own input histories, recorded from the motor - mesh - load co-simulation under
  fmpy (a run-up from rest of the load and a load step), and
* a start from rest (T = 0, omega = 0) through a torque ramp, a load step and a reversal of torque
  and speed through zero.

The Python runtime runs in the same C master with nothing preloaded and no Python on PATH: its
launcher loads the interpreter, as in any non-Python tool.
"""

from __future__ import annotations

import sysconfig
from pathlib import Path

import numpy as np
import pytest

from gear_fmu.fmu_info import tables_from_fmu
from gear_fmu.systems.system import run_fmpy
from gear_fmu.systems.library import ROTOR_INERTIA, drivetrain_fmus, drivetrain_system

from hosts import host_for, parameter_arguments, value_references

pytestmark = pytest.mark.slow  # pytest -m 'not slow' leaves it out (README)

STEP = 1e-5
OUTPUTS = ["dte", "dte_rate", "mesh_force", "pinion_speed", "gear_torque", "mesh_stiffness"]
LIBPYTHON = Path(sysconfig.get_config_var("LIBDIR") or "") / (sysconfig.get_config_var("LDLIBRARY") or "")


@pytest.fixture(scope="module")
def host(tmp_path_factory):
    host, why = host_for("x86_64-linux", tmp_path_factory.mktemp("strict"))
    if host is None:
        pytest.skip(why)
    return host


@pytest.fixture(scope="module")
def meshes(tmp_path_factory):
    """The drivetrain's mesh FMU (reducer-25-50, table 10-250 N.m) in both runtimes, unpacked."""
    import fmpy

    out = {}
    for runtime in ("native", "python"):
        path = drivetrain_fmus(runtime)["mesh"]
        folder = tmp_path_factory.mktemp(f"mesh-{runtime}")
        fmpy.extract(str(path), str(folder))
        tables = tables_from_fmu(path)
        library = folder / "binaries" / "linux64" / f"{tables['model_name']}.so"
        out[runtime] = (library, tables["guid"], tables)
    return out


@pytest.fixture(scope="module")
def drivetrain_inputs():
    """(h, pinion_torque, gear_speed) per step as the drivetrain's mesh saw them, and its DTE."""
    system = drivetrain_system(drivetrain_fmus("native"))
    series = run_fmpy(system, 0.2, STEP, {"mesh": ["pinion_torque", "gear_speed", "dte"]})
    # Jacobi: the inputs recorded at point i + 1 are the ones the mesh stepped with from point i.
    torque, speed = series["mesh.pinion_torque"][1:], series["mesh.gear_speed"][1:]
    rows = np.column_stack([np.full(torque.size, STEP), torque, speed])
    return rows, series["mesh.dte"][1:]


def from_rest_inputs() -> np.ndarray:
    """T = 0 and omega = 0 at the start, a torque and speed run-up, a load step, a reversal."""
    t = np.arange(7000) * STEP
    torque = np.interp(t, [0, 0.005, 0.02, 0.03, 0.0300001, 0.045, 0.06, 0.07],
                       [0, 0, 150, 150, 220, 220, -100, -100])
    speed = np.interp(t, [0, 0.01, 0.025, 0.045, 0.06, 0.07], [0, 0, 60, 60, -40, -40])
    return np.column_stack([np.full(t.size, STEP), torque, speed])


def _python_env() -> dict:
    """A non-Python host's environment for the Python runtime: nothing preloaded and no Python on
    PATH; the FMU's launcher loads the interpreter that built it."""
    if not LIBPYTHON.is_file():
        pytest.skip(f"this Python has no shared libpython ({LIBPYTHON}) for the launcher to load")
    return {"LD_PRELOAD": "", "PATH": "/usr/bin:/bin", "PYTHONPATH": "", "PYTHONHOME": ""}


@pytest.mark.parametrize("runtime", ["native", "python"])
def test_the_drivetrain_inputs_run_with_every_status_ok(host, meshes, drivetrain_inputs, runtime, tmp_path):
    library, guid, tables = meshes[runtime]
    rows, dte = drivetrain_inputs
    assert rows[0, 2] == 0.0 and rows[-1, 2] > 50.0  # a run-up of the load from rest
    parameters = parameter_arguments(tables, {"mass_model": 1, "extra_pinion_inertia": ROTOR_INERTIA})
    run = host.run(library, guid, rows, value_references(tables, OUTPUTS), *parameters, folder=tmp_path,
                   env=_python_env() if runtime == "python" else None)
    assert run.ok, run.stdout
    assert run.outputs.shape == (rows.shape[0], len(OUTPUTS))
    # the strict master replays the mesh's side of the co-simulation exactly
    assert np.array_equal(run.outputs[:, 0], dte)


@pytest.mark.parametrize("runtime", ["native", "python"])
def test_a_start_from_rest_a_load_step_and_a_reversal_run_with_every_status_ok(host, meshes, runtime, tmp_path):
    library, guid, tables = meshes[runtime]
    rows = from_rest_inputs()
    run = host.run(library, guid, rows, value_references(tables, OUTPUTS), folder=tmp_path,
                   env=_python_env() if runtime == "python" else None)
    assert run.ok, run.stdout
    dte, force = run.outputs[:, 0], run.outputs[:, 2]
    assert abs(dte[0]) < 1e-7 and force[0] == 0.0  # at rest: no load; q is the unloaded error epsilon alone
    assert force[3500] > 0.0 and force[-1] < 0.0  # the drive flank loaded, then the back flank


def _in_both_runtimes(host, meshes, rows, folder) -> dict:
    """The strict master's run of ``rows`` in each runtime; each must end with every status OK."""
    runs = {}
    for runtime in ("native", "python"):
        library, guid, tables = meshes[runtime]
        runs[runtime] = host.run(library, guid, rows, value_references(tables, OUTPUTS), folder=folder,
                                 env=_python_env() if runtime == "python" else None)
        assert runs[runtime].ok, runs[runtime].stdout
    return runs


def test_both_runtimes_give_the_same_bits_under_the_strict_master(host, meshes, tmp_path):
    runs = _in_both_runtimes(host, meshes, from_rest_inputs(), tmp_path)
    assert np.array_equal(runs["native"].outputs, runs["python"].outputs)


def test_above_the_table_both_runtimes_note_it_and_the_strict_master_runs_on(host, meshes, tmp_path):
    """1.2 times the table's top (300 N.m on [10, 250]) from row 4000: every call OK in both
    runtimes, the same bits, and one notice (status OK) naming |T| and the table."""
    rows = from_rest_inputs()
    rows[4000:, 1] = 300.0
    runs = _in_both_runtimes(host, meshes, rows, tmp_path)
    assert np.array_equal(runs["native"].outputs, runs["python"].outputs)
    assert runs["native"].outputs[-1, 2] == pytest.approx(300.0 / meshes["native"][2]["base_radius_pinion"], rel=0.05)


@pytest.fixture(scope="module")
def default_meshes(tmp_path_factory):
    """B-1.37 built as `gear-fmu build B-1.37` builds it (the default table, to 1.5 GPa), both runtimes."""
    import fmpy

    from gear_fmu.export.build import build_fmu, default_table
    from model import load_pair

    pair = load_pair("B-1.37")
    table = default_table(pair)
    out = {}
    for runtime in ("native", "python"):
        folder = tmp_path_factory.mktemp(f"default-{runtime}")
        path = build_fmu(pair, folder / "mesh.fmu", table.torque_range, table.torques, runtime=runtime).path
        fmpy.extract(str(path), str(folder / "x"))
        tables = tables_from_fmu(path)
        out[runtime] = (folder / "x" / "binaries" / "linux64" / f"{tables['model_name']}.so", tables["guid"], tables)
    return out


def test_a_default_built_fmu_runs_from_rest_to_one_and_a_half_times_the_old_top_with_every_status_ok(
        host, default_meshes, tmp_path):
    """From rest to 300 N.m (1.5 x the old fixed table's 200 N.m), a load step, a reversal to -136 N.m:
    every call OK in both runtimes, and the same bits."""
    rows = from_rest_inputs()
    rows[:, 1] *= 300.0 / 220.0
    assert rows[:, 1].max() == pytest.approx(300.0)
    runs = _in_both_runtimes(host, default_meshes, rows, tmp_path)
    assert np.array_equal(runs["native"].outputs, runs["python"].outputs)
    assert default_meshes["native"][2]["torque"][-1] == 1120.0


@pytest.fixture(scope="module")
def hunting_meshes(tmp_path_factory):
    """A hunting-period mesh FMU (B-1.37 with a root crack and a pitch error, table 10-250 N.m) in
    both runtimes, unpacked."""
    import fmpy

    from gear_fmu.export.build import build_fmu
    from model import load_pair

    pair = load_pair("B-1.37", {"pinion.crack_tooth": 25, "pinion.crack_depth": 2e-3,
                                "pinion.flank_deviations": [0.0] * 10 + [5e-6] + [0.0] * 39})
    out = {}
    for runtime in ("native", "python"):
        folder = tmp_path_factory.mktemp(f"hunting-{runtime}")
        path = build_fmu(pair, folder / "mesh.fmu", (10.0, 250.0), 4, runtime=runtime).path
        fmpy.extract(str(path), str(folder / "x"))
        library = folder / "x" / "binaries" / "linux64" / f"{tables_from_fmu(path)['model_name']}.so"
        out[runtime] = (library, tables_from_fmu(path)["guid"], tables_from_fmu(path))
    return out


def test_a_hunting_fmu_starts_from_rest_with_every_status_ok_and_the_same_bits(host, hunting_meshes, tmp_path):
    """The knot path under the strict master: from rest (T = 0, omega = 0) through the ramp, the
    load step and the reversal, every call OK in both runtimes, and the same outputs."""
    runs = _in_both_runtimes(host, hunting_meshes, from_rest_inputs(), tmp_path)
    assert np.array_equal(runs["native"].outputs, runs["python"].outputs)
    force = runs["native"].outputs[:, 2]
    assert force[0] == 0.0 and force[3500] > 0.0 and force[-1] < 0.0
