"""Co-simulation with input derivatives of orders 1 and 2 (native FMI 2.0: fmi2SetRealInputDerivatives).

The reference is independent of the co-simulation kernel: the FMU's Model Exchange right-hand side
integrated by scipy's DOP853 at rtol 1e-10 (``gear_fmu.systems.me_host``), with the torque and the gear
speed exact linear functions of time at every evaluation. The co-simulation steps of 1e-4 s with
the derivatives (RK4 sub-steps of the same right-hand side at the ramped inputs) must land on it;
the zero-order hold, at the same steps, must not, so the comparison can fail.
"""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave

from gear_fmu.export.build import build_fmu
from gear_fmu.systems.me_host import simulate_me
from gear_fmu.export.native_export import find_compiler
from model import load_pair

pytestmark = pytest.mark.skipif(find_compiler() is None, reason="no C compiler")

T0, T1 = 50.0, 150.0  # N.m
W0, W1 = 2 * np.pi * 1500 / 50, 2 * np.pi * 3000 / 50  # rad/s: a run-up from 1.5 to 3 kHz mesh frequency
STOP = 0.02  # s
STEP = 1e-4  # s


def torque(t: float) -> float:
    return T0 + (T1 - T0) * t / STOP


def speed(t: float) -> float:
    return W0 + (W1 - W0) * t / STOP


@pytest.fixture(scope="module")
def fmu(tmp_path_factory):
    return build_fmu(load_pair("B-1.37"), tmp_path_factory.mktemp("ramp") / "B-1.37.fmu", runtime="native").path


class _Slave:
    def __init__(self, path, parameters: dict):
        md = read_model_description(str(path))
        assert md.coSimulation.canInterpolateInputs
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)),
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName="ramp")
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        for name, value in parameters.items():
            self.fmu.setInteger([self.vr[name]], [value])
        self.fmu.setReal([self.vr["pinion_torque"], self.vr["gear_speed"]], [T0, W0])
        self.fmu.exitInitializationMode()

    def get(self, name: str) -> float:
        return self.fmu.getReal([self.vr[name]])[0]

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def torque_parabola(t: float) -> float:
    return T0 + (T1 - T0) * (t / STOP) ** 2


def speed_parabola(t: float) -> float:
    return W0 + (W1 - W0) * (t / STOP) ** 2


def _cosimulate(path, mass_model: int, derivatives: bool, parabola: bool = False, orders: int = 1):
    """DTE after each step with the inputs held, or with their derivatives up to ``orders`` at the
    step's start (the ramp, or the parabolas torque_parabola and speed_parabola)."""
    slave = _Slave(path, {"mass_model": mass_model})
    try:
        dte = [slave.get("dte")]
        inputs = [slave.vr["pinion_torque"], slave.vr["gear_speed"]]
        for k in range(int(round(STOP / STEP))):
            t = k * STEP
            if parabola:
                slave.fmu.setReal(inputs, [torque_parabola(t), speed_parabola(t)])
                rates = [2 * (T1 - T0) * t / STOP**2, 2 * (W1 - W0) * t / STOP**2]
                accels = [2 * (T1 - T0) / STOP**2, 2 * (W1 - W0) / STOP**2]
            else:
                slave.fmu.setReal(inputs, [torque(t), speed(t)])
                rates, accels = [(T1 - T0) / STOP, (W1 - W0) / STOP], [0.0, 0.0]
            if derivatives:
                slave.fmu.setRealInputDerivatives(inputs, [1, 1], rates)
                if orders == 2:
                    slave.fmu.setRealInputDerivatives(inputs, [2, 2], accels)
            slave.fmu.doStep(t, STEP)
            dte.append(slave.get("dte"))
        return np.array(dte), slave.get("mesh_dissipated_energy")
    finally:
        slave.close()


@pytest.mark.parametrize("mass_model", [0, 1])
def test_ramped_inputs_land_on_the_model_exchange_reference_and_the_hold_does_not(fmu, mass_model):
    """A run-up with the torque tripling in 20 ms (measured: 0.5 nm / 2 nm from the reference with
    the derivatives, 5 um / 11 um with the hold, of a 30 um peak-to-peak). With the pinion model the
    hold's sawtooth on dq/dt doubles the mesh loss; the ramp has it within 0.01 %."""
    reference = simulate_me(fmu, STOP, STEP, inputs={"pinion_torque": torque, "gear_speed": speed},
                            parameters={"mass_model": mass_model}, outputs=("dte", "mesh_dissipated_energy"),
                            rtol=1e-10)
    ramp, ramp_loss = _cosimulate(fmu, mass_model, derivatives=True)
    hold, hold_loss = _cosimulate(fmu, mass_model, derivatives=False)
    assert np.ptp(reference["dte"]) > 2e-5
    assert np.max(np.abs(ramp - reference["dte"])) < 1e-8
    assert np.max(np.abs(hold - reference["dte"])) > 1e-6
    loss = reference["mesh_dissipated_energy"][-1]
    assert ramp_loss == pytest.approx(loss, rel=1e-3)
    if mass_model == 1:
        assert hold_loss > 1.5 * loss


@pytest.mark.parametrize("mass_model", [0, 1])
def test_second_derivatives_follow_parabolic_inputs_and_first_ones_alone_do_not(fmu, mass_model):
    """T and w_g parabolic in t (the same run-up, its rate rising from zero): with the second
    derivatives each step sees the exact inputs (the gear angle cubic in t) and lands on the
    reference within 2 nm; the slopes alone miss each step's curvature by h^2 w_g'' / 2 and drift
    away by more than 10 nm (measured, mass models 0 / 1: 0.3 / 0.8 nm against 20 / 420 nm)."""
    reference = simulate_me(fmu, STOP, STEP, inputs={"pinion_torque": torque_parabola, "gear_speed": speed_parabola},
                            parameters={"mass_model": mass_model}, outputs=("dte",), rtol=1e-10)
    second, _ = _cosimulate(fmu, mass_model, derivatives=True, parabola=True, orders=2)
    first, _ = _cosimulate(fmu, mass_model, derivatives=True, parabola=True, orders=1)
    assert np.ptp(reference["dte"]) > 5e-6  # 13 / 8 um: the mesh does vibrate
    assert np.max(np.abs(second - reference["dte"])) < 2e-9
    assert np.max(np.abs(first - reference["dte"])) > 1e-8


def test_the_derivatives_hold_for_one_step_and_bad_ones_are_refused(fmu):
    """FMI 2.0: the derivatives apply to the next doStep only. A ramped step then a step without
    new derivatives equals a ramped step then a held one."""
    runs = []
    for second in ("repeat-value", "fresh"):
        slave = _Slave(fmu, {})
        try:
            inputs = [slave.vr["pinion_torque"], slave.vr["gear_speed"]]
            slave.fmu.setReal(inputs, [T0, W0])
            slave.fmu.setRealInputDerivatives(inputs, [1, 1], [1e4, 1e4])
            slave.fmu.doStep(0.0, STEP)
            if second == "fresh":
                slave.fmu.setRealInputDerivatives(inputs, [1, 1], [0.0, 0.0])
            slave.fmu.doStep(STEP, STEP)
            runs.append([slave.get("dte"), slave.get("dte_rate")])
            with pytest.raises(FMICallException):  # order 3: not offered
                slave.fmu.setRealInputDerivatives([inputs[0]], [3], [1.0])
            with pytest.raises(FMICallException):  # an output has no input derivative
                slave.fmu.setRealInputDerivatives([slave.vr["dte"]], [1], [1.0])
            with pytest.raises(FMICallException):
                slave.fmu.setRealInputDerivatives([inputs[0]], [1], [float("nan")])
        finally:
            slave.close()
    assert runs[0] == runs[1]


def test_the_model_exchange_host_agrees_with_cvode_where_fmpy_can_run_it(fmu):
    """Constant inputs (where fmpy's own loop is right) through tooth separation: scipy's DOP853
    and fmpy's CVODE on the same FMU give the same DTE within 1 nm and the same contact states."""
    from fmpy import simulate_fmu

    start = {"gear_speed": 2 * np.pi * 2600 / 50, "pinion_torque": 50.0}
    ours = simulate_me(fmu, 0.02, 1e-5, inputs={k: (lambda t, v=v: v) for k, v in start.items()}, rtol=1e-10)
    cvode = simulate_fmu(str(fmu), fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-8,
                         stop_time=0.02, output_interval=1e-5, start_values=start, record_events=False,
                         output=["dte", "contact_state"])
    assert np.max(np.abs(ours["dte"] - cvode["dte"])) < 1e-9
    assert np.array_equal(ours["contact_state"], cvode["contact_state"])
    assert ours["events"][0] > 50
