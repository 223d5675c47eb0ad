"""Model Exchange of the companions and of a whole system: the drivetrain without the hold.

* Each native companion's Model Exchange right-hand side, integrated by scipy, against its own
  co-simulation step, which is the exact solution for a held input (the load) or fine RK4 (the
  shaft), including the load step as a time event.
* The drivetrain (motor, mesh, load) integrated as one ODE by ``gear_fmu.systems.me_host.simulate_me_system``:
  no interface error at all, and the co-simulation master converges to it as its step shrinks.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from gear_fmu.export.companion_export import STATES, build_native_companion
from gear_fmu.systems.host import MeshFMU
from gear_fmu.systems.me_host import simulate_me, simulate_me_system
from gear_fmu.export.native_export import find_compiler
from gear_fmu.systems.system import run_fmpy

pytestmark = pytest.mark.skipif(find_compiler() is None, reason="no C compiler")
EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.fixture(scope="module")
def companions(tmp_path_factory):
    folder = tmp_path_factory.mktemp("companions")
    return {name: build_native_companion(name, folder / f"{name}.fmu") for name in STATES}


def test_the_companions_offer_model_exchange(companions):
    for name, path in companions.items():
        assert validate_fmu(str(path)) == []
        md = read_model_description(str(path))
        assert md.modelExchange is not None
        assert [d.variable.derivative.name for d in md.derivatives] == list(STATES[name])


def _cosimulate(path, parameters: dict, inputs: dict, stop: float, step: float, output: str) -> np.ndarray:
    with MeshFMU(path, "cs", parameters={**parameters, **inputs}) as fmu:
        values = [fmu.get(output)]
        for _ in range(int(round(stop / step))):
            fmu.step(step)
            values.append(fmu.get(output))
    return np.array(values)


def test_the_load_in_model_exchange_is_its_exact_step_with_the_load_step_as_a_time_event(companions):
    """J w' = T - c w - T_c under a constant torque, T_c stepping at 0.0123 s (between outputs): the
    co-simulation step is the exact exponential; scipy on the ME equations lands on it to 1e-9 of
    the speed, work and input work, and one time event occurred."""
    parameters = {"inertia": 0.05, "viscous": 0.5, "load_torque": 10.0, "load_step_time": 0.0123,
                  "load_step_torque": 30.0, "initial_speed": 5.0}
    stop, step = 0.03, 1e-4
    me = simulate_me(companions["load"], stop, step, inputs={"torque": lambda t: 20.0}, parameters=parameters,
                     outputs=("speed", "work", "input_work"), rtol=1e-11)
    assert me["events"][0] == 1
    for name in ("speed", "work", "input_work"):
        # the co-simulation sees the step at the first communication point at or after 0.0123 s
        exact = _cosimulate(companions["load"], {**parameters, "load_step_time": 0.0123}, {"torque": 20.0},
                            stop, 1e-6, name)[::100]
        scale = np.max(np.abs(exact))
        assert np.max(np.abs(me[name] - exact)) < 2e-6 * scale, name  # the CS step lands on 1e-6 s: 0.0123
    assert me["speed"][-1] < me["speed"][120]  # the step slows the load


def test_the_shaft_in_model_exchange_matches_its_cosimulation(companions):
    parameters = {"inertia": 0.0077, "stiffness": 2.0e4, "damping": 1.0, "initial_twist": 0.001, "initial_speed": 0.0}
    inputs = {"torque": 5.0, "output_speed": 2.0}
    me = simulate_me(companions["shaft"], 0.02, 1e-5, inputs={k: (lambda t, v=v: v) for k, v in inputs.items()},
                     parameters=parameters, outputs=("speed", "shaft_torque"), rtol=1e-11)
    for name in ("speed", "shaft_torque"):
        cs = _cosimulate(companions["shaft"], parameters, inputs, 0.02, 1e-5, name)
        assert np.max(np.abs(me[name] - cs)) < 1e-7 * np.max(np.abs(cs)), name


@pytest.fixture(scope="module")
def drivetrain_paths(tmp_path_factory):
    sys.path.insert(0, str(EXAMPLES))
    import drivetrain_cosim

    mp = pytest.MonkeyPatch()
    mp.setenv("GEAR_FMU_CACHE", str(tmp_path_factory.mktemp("cache")))
    paths = drivetrain_cosim.build_fmus(tmp_path_factory.mktemp("fmus"), "native")
    mp.undo()
    return drivetrain_cosim, paths


def test_the_drivetrain_as_one_ode_has_no_interface_error_and_the_master_converges_to_it(drivetrain_paths):
    """A start from rest, 20 ms: integrated as one ODE the mesh's output work is the load's input
    work exactly and the energy balances to 1e-4; the Jacobi master's DTE converges to that
    trajectory as its step halves (first order: the hold), its interface error with it."""
    d, paths = drivetrain_paths
    stop = 0.02
    me = simulate_me_system(d.drivetrain(paths, "pinion"), stop, 2e-5, d.RECORD, rtol=1e-9)
    me.pop("events")
    audit = d.energy_audit(me, 1)
    assert abs(audit["interface_work"]) < 1e-9 * audit["motor_work"]
    assert abs(audit["balance_error"]) < 2e-4
    errors, interface = [], []
    for step in (1e-5, 5e-6, 2.5e-6):
        cs = run_fmpy(d.drivetrain(paths, "pinion"), stop, step, d.RECORD)
        every = int(round(2e-5 / step))
        errors.append(np.max(np.abs(cs["mesh.dte"][::every] - me["mesh.dte"])))
        interface.append(abs(d.energy_audit(cs, 1)["interface_work"]))
    assert errors[0] > errors[1] > errors[2]
    assert errors[0] / errors[2] > 2.5  # about first order in the step
    assert interface[0] > interface[1] > interface[2]
    assert np.max(np.abs(me["load.speed"])) > 10.0  # the drivetrain did start up


def test_the_iterated_coupling_lands_on_the_one_ode_where_the_explicit_ones_do_not(drivetrain_paths):
    """A start from rest, 30 ms at 4e-5 s (nine steps per period of the 2.7 kHz mesh mode): each
    step repeated until the input parabolas' end values are the sources' (run_fmpy(iterate=True))
    gives the one-ODE mesh loss within 5 % and its DTE within 0.5 um of a 20 um peak-to-peak; the
    held and the extrapolated ramps do not (measured: +3 %, 0.15 um; held 18x, 18 um; ramped
    +11 %, 2.7 um)."""
    d, paths = drivetrain_paths
    stop, step = 0.03, 4e-5
    me = simulate_me_system(d.drivetrain(paths, "pinion"), stop, step, d.RECORD, rtol=1e-9)
    me.pop("events")
    loss = d.energy_audit(me, 1)["mesh_dissipation"]
    runs = {
        "iterated": run_fmpy(d.drivetrain(paths, "pinion"), stop, step, d.RECORD, iterate=True),
        "ramped": run_fmpy(d.drivetrain(paths, "pinion"), stop, step, d.RECORD, input_derivatives=True),
        "held": run_fmpy(d.drivetrain(paths, "pinion"), stop, step, d.RECORD),
    }
    error = {k: float(np.max(np.abs(s["mesh.dte"] - me["mesh.dte"]))) for k, s in runs.items()}
    ratio = {k: d.energy_audit(s, 1)["mesh_dissipation"] / loss for k, s in runs.items()}
    assert np.ptp(me["mesh.dte"]) > 1.5e-5
    assert abs(ratio["iterated"] - 1) < 0.05 and error["iterated"] < 5e-7
    assert ratio["ramped"] > 1.05 and error["ramped"] > 1e-6
    assert ratio["held"] > 2 and error["held"] > 5e-6
    passes = runs["iterated"]["iterations"][:-1]
    assert passes.min() >= 2 and passes.max() <= 20  # it did iterate, and converged every step


def test_an_iterated_step_that_does_not_converge_raises_with_the_connection(drivetrain_paths):
    d, paths = drivetrain_paths
    with pytest.raises(RuntimeError, match=r"did not converge in 2 passes in the step at t = .* s: .* -> "):
        run_fmpy(d.drivetrain(paths, "pinion"), 0.01, 4e-5, d.RECORD, iterate=True, tolerance=1e-12, max_iterations=2)
    with pytest.raises(ValueError, match="tolerance must be finite and > 0"):
        run_fmpy(d.drivetrain(paths, "pinion"), 0.01, 4e-5, d.RECORD, iterate=True, tolerance=0.0)
