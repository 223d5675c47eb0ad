"""SSP archives of the drivetrain and the two-stage reducer: valid, loaded and run by libcosim and fmpy."""

import zipfile

import numpy as np
import pytest

from gear_fmu.cli import main
from gear_fmu.systems.ssp import fmpy_parameter_set, run_fmpy_ssp, write_ssp
from gear_fmu.systems.system import run_fmpy, run_libcosim
from gear_fmu.systems.library import drivetrain_fmus, drivetrain_system, two_stage_fmus, two_stage_system

pytestmark = pytest.mark.slow  # pytest -m 'not slow' leaves it out (README)


@pytest.fixture(scope="module")
def cache(module_cache):
    return module_cache


@pytest.fixture(scope="module")
def archives(cache, tmp_path_factory):
    folder = tmp_path_factory.mktemp("ssp")
    dt = drivetrain_system(drivetrain_fmus())
    ts = two_stage_system(two_stage_fmus())
    return {"drivetrain": (dt, write_ssp(dt, folder / "drivetrain.ssp", 0.35, 1e-5), 1e-5),
            "two-stage": (ts, write_ssp(ts, folder / "two-stage.ssp", 0.15, 5e-6), 5e-6)}


@pytest.mark.parametrize("name", ["drivetrain", "two-stage"])
def test_archive_is_valid_ssp(archives, name):
    """The SSD validates against the SSP 1.0 schema (fmpy's reader validates), and every FMU and
    parameter set it names is in the archive."""
    from fmpy.ssp.ssd import read_ssd

    system, path, _ = archives[name]
    ssd = read_ssd(str(path), validate=True)
    names = set(zipfile.ZipFile(path).namelist())
    assert {c.name for c in ssd.system.elements} == {c.name for c in system.components}
    for comp in system.components:
        assert f"resources/{comp.name}.fmu" in names and f"resources/{comp.name}.ssv" in names
    assert len(ssd.system.connections) == len(system.connections)
    params = {p.name: p.value for p in fmpy_parameter_set(path).parameters}
    mesh = "mesh" if name == "drivetrain" else "mesh1"
    assert params[f"{mesh}.mass_model"] == "1" and float(params["motor.stall_torque"]) == 200.0


@pytest.mark.parametrize("name", ["drivetrain", "two-stage"])
def test_libcosim_runs_the_archive_exactly_like_the_hand_wired_system(archives, name):
    system, path, step = archives[name]
    record = {c.name: [k.output for k in system.connections if k.source == c.name] for c in system.components}
    a = run_libcosim(None, 200 * step, step, record, ssp=path)
    b = run_libcosim(system, 200 * step, step, record)
    for key in a:
        assert np.array_equal(a[key], b[key], equal_nan=True), key
    assert np.nanmax(np.abs(a[f"{'load'}.speed"])) > 0  # it moved


def test_fmpy_runs_the_drivetrain_archive(archives):
    """fmpy's SSP master against our fmpy master on the hand-wired system: fmpy starts every
    connection at 0 for the first step (ours from the source's initial value) and records after
    each step, so the two agree once the first step's transient has passed: the mean start-up
    speeds over 30-40 ms within 0.2 %."""
    system, path, step = archives["drivetrain"]
    stop = 0.04
    theirs = run_fmpy_ssp(path, stop, step)
    ours = run_fmpy(system, stop, step, {"load": ["speed"], "mesh": ["pinion_speed"]})
    t_theirs = theirs["time"] + step  # fmpy's row at t holds the outputs after the step from t
    for key in ("load.speed", "mesh.pinion_speed"):
        value = np.mean(theirs[key][(t_theirs >= 0.03) & (t_theirs <= stop)])
        reference = np.mean(ours[key][(ours["time"] >= 0.03) & (ours["time"] <= stop)])
        assert reference > 10.0 and value == pytest.approx(reference, rel=2e-3)


def test_cli_writes_an_archive(cache, tmp_path, capsys):
    out = tmp_path / "dt.ssp"
    assert main(["ssp", "drivetrain", "-o", str(out)]) == 0
    assert out.is_file() and "SystemStructure.ssd" in zipfile.ZipFile(out).namelist()
    assert "wrote" in capsys.readouterr().out
    assert main(["ssp", "drivetrain", "-o", str(tmp_path / "dt.zip")]) == 2
    assert "must end in .ssp" in capsys.readouterr().err


def test_the_systems_take_a_users_pair(cache, tmp_path, capsys):
    """`gear-fmu ssp ... --pair/--pair2`: the archive's mesh is the given pair, its table covering
    what the system puts on it (1.25 times the motor's stall torque, times stage 1's ratio for stage
    2), and the drivetrain built around it runs under fmpy with the mesh loaded."""
    from gear_fmu.fmu_info import tables_from_fmu
    from gear_fmu.systems.library import MOTOR, drivetrain_fmus, drivetrain_system
    from gear_fmu.systems.system import run_fmpy

    out = tmp_path / "own.ssp"
    assert main(["ssp", "two-stage", "--pair", "B-1.37", "--pair2", "fzg-c", "-o", str(out)]) == 0
    assert "around B-1.37 and fzg-c" in capsys.readouterr().out
    with zipfile.ZipFile(out) as z:
        for name, pair, cover in (("mesh1", "B-1.37", 1.25 * MOTOR["stall_torque"]),
                                  ("mesh2", "fzg-c", 1.25 * MOTOR["stall_torque"] * 50 / 50)):
            (tmp_path / f"{name}.fmu").write_bytes(z.read(f"resources/{name}.fmu"))
            tables = tables_from_fmu(tmp_path / f"{name}.fmu")
            assert tables["pair"] == pair and tables["torque"][-1] >= cover
    assert main(["ssp", "drivetrain", "--pair2", "fzg-c", "-o", str(out)]) == 2
    assert "--pair2 is the two-stage reducer's second stage" in capsys.readouterr().err
    system = drivetrain_system(drivetrain_fmus(pair="fzg-c"))
    series = run_fmpy(system, 0.02, 1e-5, {"mesh": ["mesh_force"]})
    assert np.all(np.isfinite(series["mesh.mesh_force"])) and series["mesh.mesh_force"][-1] > 100.0


def test_companion_fmus_exit_cleanly(cache):
    """The companions are PythonFMU 0.7 FMUs too: without the exit guard copied into them, about
    one host exit in eight aborted (heap corruption in PythonFMU's library destructor). 20 hosts
    that load, step and free all three must all exit with status 0."""
    import subprocess
    import sys

    from gear_fmu.systems.library import companion_fmu

    paths = [str(companion_fmu(n)) for n in ("motor", "load", "shaft")]
    child = (
        "import sys\n"
        "from gear_fmu.systems.host import MeshFMU\n"
        "for i, p in enumerate(sys.argv[1:]):\n"
        "    f = MeshFMU(p, f'c{i}')\n"
        "    f.step(1e-4)\n"
        "    f.close()\n"
    )
    codes = [subprocess.run([sys.executable, "-c", child, *paths], capture_output=True, timeout=120).returncode
             for _ in range(20)]
    assert codes == [0] * 20
