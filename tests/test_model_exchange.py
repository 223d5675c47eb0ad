"""Model Exchange of the native FMU: the host's solver integrates the mesh.

The checks are against numbers computed another way:

* fmpy's CVODE (BDF, variable order and step, root finding on the event indicators) integrating the
  ME right-hand side in q, against the co-simulation kernel (fixed RK4 sub-steps in u = q - epsilon,
  edges located on Hermite interpolants): the same DTE to a fraction of a nanometre through tooth
  separation, and the same contact changes, in FMI 2.0 and 3.0, both mass models, and over the
  hunting period of a cracked pinion with a pitch error (a large epsilon);
* the directional derivatives (forward mode) against central finite differences of the
  derivatives and outputs themselves, for every known (the states and both inputs), in contact and
  apart, on the Fourier and the hunting path;
* a strict host: every FMI call of a run from rest returns OK;
* the phase's step event takes whole periods off it and changes nothing else.
"""

from __future__ import annotations

import zipfile
from ctypes import c_double, c_int, c_void_p
from xml.etree import ElementTree

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Model
from fmpy.fmi3 import FMU3Model
from fmpy.validation import validate_fmu

from gear_fmu.export.build import build_fmu
from gear_fmu.fmu_info import describe_fmu
from gear_fmu.export.native_export import find_compiler
from gear_fmu.export.variables import DERIVATIVES, STATES
from model import load_pair

needs_compiler = pytest.mark.skipif(find_compiler() is None, reason="no C compiler")
pytestmark = needs_compiler

HUNTING_FAULTS = {"pinion.crack_tooth": 25, "pinion.crack_depth": 2e-3,
                  "pinion.flank_deviations": [0.0] * 10 + [5e-6] + [0.0] * 39}


@pytest.fixture(scope="module")
def me_fmus(tmp_path_factory):
    folder = tmp_path_factory.mktemp("me")
    out = {v: build_fmu(load_pair("B-1.37"), folder / f"B-1.37-fmi{v}.fmu", runtime="native", fmi_version=v)
           for v in (2, 3)}
    out["hunting"] = build_fmu(load_pair("B-1.37", HUNTING_FAULTS), folder / "hunting.fmu",
                               runtime="native", fmi_version=2, torque_range=(150.0, 190.0), torques=3)
    return out


def _changes(state: np.ndarray) -> int:
    return int(np.sum(np.diff(state) != 0))


def _run(path, interface: str, start: dict, stop: float):
    kwargs = dict(stop_time=stop, output_interval=1e-5, start_values=start,
                  output=["dte", "contact_state", "mesh_force", "mesh_dissipated_energy"])
    if interface == "ModelExchange":
        kwargs.update(solver="CVode", relative_tolerance=1e-8, record_events=False)
    return simulate_fmu(str(path), fmi_type=interface, **kwargs)


def test_the_model_description_offers_both_interfaces_and_validates(me_fmus):
    for version in (2, 3):
        path = str(me_fmus[version].path)
        assert validate_fmu(path) == []
        md = read_model_description(path)
        assert md.modelExchange is not None and md.coSimulation is not None
        assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier  # one binary
        states = [d.variable.derivative.name for d in md.derivatives]
        assert states == list(STATES)
        assert [d.variable.name for d in md.derivatives] == [DERIVATIVES[s] for s in STATES]
        indicators = md.numberOfEventIndicators if version == 2 else len(md.eventIndicators)
        assert indicators == 2
        me = ElementTree.fromstring(zipfile.ZipFile(path).read("modelDescription.xml")).find("ModelExchange")
        assert me.get("providesDirectionalDerivative" + ("s" if version == 3 else "")) == "true"
        info = describe_fmu(path)
        assert info["interfaces"] == ["ModelExchange", "CoSimulation"]
        assert info["input_derivatives"] is (version == 2)  # FMI 3.0 has no input derivatives
        nominal = {v.name: v.nominal for v in md.modelVariables if v.name in STATES}
        # the instance's own nominals at the start values (tests/test_conformance.py compares them with
        # getNominalsOfContinuousStates): the static deflection, about 20 um here
        assert 1e-5 < float(nominal["dte"]) < 3e-5 and float(nominal["mesh_phase"]) == 1.0


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("mass_model", [0, 1])
def test_cvode_reproduces_the_cosimulation_trajectory_through_tooth_separation(me_fmus, version, mass_model):
    """Near resonance under 50 N.m (2600 Hz mesh frequency with the pair's m_e, 1850 Hz with the
    pinion's twice larger mass) the teeth separate every mesh cycle: some 200 contact changes in
    50 ms. CVODE at rtol 1e-8 and the co-simulation kernel give the same DTE within 5 nm of a
    13 um peak-to-peak (measured: 0.5 nm) and the same contact changes."""
    mesh_frequency = 2600.0 if mass_model == 0 else 1850.0
    start = {"gear_speed": 2 * np.pi * mesh_frequency / 50, "pinion_torque": 50.0, "mass_model": mass_model}
    me = _run(me_fmus[version].path, "ModelExchange", start, 0.05)
    cs = _run(me_fmus[version].path, "CoSimulation", start, 0.05)
    assert len(me) == len(cs)
    assert np.ptp(cs["dte"]) > 1e-5
    assert np.max(np.abs(me["dte"] - cs["dte"])) < 5e-9
    assert _changes(cs["contact_state"]) > 150
    assert _changes(me["contact_state"]) == _changes(cs["contact_state"])
    assert np.array_equal(me["contact_state"], cs["contact_state"])
    # the energy integrals are states too: the mesh loss within 0.1 %
    loss_cs = cs["mesh_dissipated_energy"][-1]
    assert loss_cs > 0 and me["mesh_dissipated_energy"][-1] == pytest.approx(loss_cs, rel=1e-3)


@pytest.mark.slow
def test_cvode_reproduces_the_hunting_period_fmu(me_fmus):
    """A cracked pinion with a 5 um pitch error (the knots' path, a large epsilon) near resonance."""
    start = {"gear_speed": 2 * np.pi * 2500 / 50, "pinion_torque": 170.0}
    me = _run(me_fmus["hunting"].path, "ModelExchange", start, 0.03)
    cs = _run(me_fmus["hunting"].path, "CoSimulation", start, 0.03)
    assert np.ptp(cs["dte"]) > 1e-5
    assert np.max(np.abs(me["dte"] - cs["dte"])) < 5e-9
    assert _changes(me["contact_state"]) == _changes(cs["contact_state"]) > 0


class _ME:
    """A bare Model Exchange instance (fmpy's classes), for the calls a solver makes."""

    def __init__(self, spec, version: int, start: dict):
        md = read_model_description(str(spec.path))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.version = version
        cls = FMU2Model if version == 2 else FMU3Model
        self.fmu = cls(guid=md.guid, unzipDirectory=extract(str(spec.path)),
                       modelIdentifier=md.modelExchange.modelIdentifier, instanceName="me")
        self.fmu.instantiate()
        if version == 2:
            self.fmu.setupExperiment(startTime=0.0)
            self.fmu.enterInitializationMode()
        else:
            self.fmu.enterInitializationMode(startTime=0.0)
        for name, value in start.items():
            if name == "mass_model":
                (self.fmu.setInteger if version == 2 else self.fmu.setInt32)([self.vr[name]], [value])
            else:
                (self.fmu.setReal if version == 2 else self.fmu.setFloat64)([self.vr[name]], [float(value)])
        self.fmu.exitInitializationMode()
        self.update()
        self.fmu.enterContinuousTimeMode()

    def update(self):
        return (self.fmu.newDiscreteStates if self.version == 2 else self.fmu.updateDiscreteStates)()

    def states(self) -> np.ndarray:
        x = (c_double * 6)()
        self.fmu.getContinuousStates(x, 6)
        return np.array(x[:])

    def set_states(self, x) -> None:
        self.fmu.setContinuousStates((c_double * 6)(*x), 6)

    def set_inputs(self, torque: float, speed: float) -> None:
        setter = self.fmu.setReal if self.version == 2 else self.fmu.setFloat64
        setter([self.vr["pinion_torque"], self.vr["gear_speed"]], [torque, speed])

    def derivatives(self) -> np.ndarray:
        dx = (c_double * 6)()
        (self.fmu.getDerivatives if self.version == 2 else self.fmu.getContinuousStateDerivatives)(dx, 6)
        return np.array(dx[:])

    def reals(self, names) -> np.ndarray:
        getter = self.fmu.getReal if self.version == 2 else self.fmu.getFloat64
        return np.array(getter([self.vr[n] for n in names]))

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


UNKNOWNS = [DERIVATIVES[s] for s in STATES] + [
    "pinion_speed", "gear_torque", "mesh_force", "mesh_stiffness", "mesh_potential_energy", "pinion_kinetic_energy",
    "mesh_damping", "unloaded_transmission_error", "static_transmission_error", "drive_flank_overlap",
    "back_flank_overlap", "mesh_frequency"]
KNOWNS = [*STATES, "pinion_torque", "gear_speed"]


@pytest.mark.parametrize("case", ["fourier-paper-contact", "fourier-pinion-contact", "fourier-pinion-apart",
                                  "fmi3-paper-back", "hunting-pinion-contact"])
def test_directional_derivatives_match_central_differences(me_fmus, case):
    """Every column of the Jacobian of the derivatives and outputs, with respect to the states and
    both inputs, against central differences of the FMU's own values, to 1e-6 of each row's largest
    entry (measured: 1e-7, the differences' own truncation). A dropped term (the damping's slope in
    T, the phase-rate part of w) moves an entry by 1e-3 of its row or more."""
    source, mass, contact = case.split("-")
    version = 3 if source == "fmi3" else 2
    spec = me_fmus["hunting" if source == "hunting" else version]
    torque = 160.0 if source == "hunting" else 125.0  # between table points: T enters piecewise linearly
    if contact == "back":
        torque = -torque
    speed = 300.0
    inst = _ME(spec, version, {"pinion_torque": torque, "gear_speed": speed, "mass_model": 0 if mass == "paper" else 1})
    try:
        x0 = inst.states()
        x0[2] += 0.37  # a phase between knots and harmonics' zeros
        x0[1] += 0.004  # a velocity off the steady one
        if contact == "apart":
            x0[0] = 0.0  # inside the backlash: |q - epsilon| < b
        inst.set_states(x0)
        inst.fmu.enterEventMode()
        inst.update()  # the contact state of these states
        inst.fmu.enterContinuousTimeMode()
        state = int(inst.fmu.getInteger([inst.vr["contact_state"]])[0] if version == 2
                    else inst.fmu.getInt32([inst.vr["contact_state"]])[0])
        assert state == {"contact": 1, "apart": 0, "back": -1}[contact]
        point = np.r_[x0, torque, speed]
        scale = np.array([1e-5, 1e-2, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0])  # steps of 1e-6 of these
        unknown_vrs = [inst.vr[n] for n in UNKNOWNS]

        def values(p):
            inst.set_states(p[:6])
            inst.set_inputs(p[6], p[7])
            return np.r_[inst.derivatives(), inst.reals(UNKNOWNS[6:])]

        jacobian = np.empty((len(UNKNOWNS), len(KNOWNS)))
        differences = np.empty_like(jacobian)
        for j, name in enumerate(KNOWNS):
            inst.set_states(x0)
            inst.set_inputs(torque, speed)
            jacobian[:, j] = inst.fmu.getDirectionalDerivative(unknown_vrs, [inst.vr[name]], [1.0])
            step = 1e-6 * scale[j]
            up, down = point.copy(), point.copy()
            up[j] += step
            down[j] -= step
            differences[:, j] = (values(up) - values(down)) / (2 * step)
        row = np.max(np.abs(differences), axis=1, keepdims=True)
        row[row == 0] = 1.0
        error = np.abs(jacobian - differences) / row
        worst = np.unravel_index(np.argmax(error), error.shape)
        assert error[worst] < 1e-6, (UNKNOWNS[worst[0]], KNOWNS[worst[1]], jacobian[worst], differences[worst])
        assert np.count_nonzero(jacobian) > 30  # not a matrix of zeros
    finally:
        inst.close()


def test_a_strict_host_sees_only_ok_from_a_start_from_rest(me_fmus):
    """Gear speed and torque zero at the start (the table's lowest point holds quietly), then a
    run through the whole ME cycle to 300 N.m, 1.5 times the table's top (its top holds, with a
    notice; this was a Warning, and fmusim's CVODE failed on it): every call returns OK."""
    statuses = []

    def log_call(message: str) -> None:
        statuses.append(message.rsplit("-> ", 1)[-1])

    for version in (2, 3):
        statuses.clear()  # (fmpy logs freeInstance, which returns nothing, without a status)
        signals = np.array([(0.0, 0.0, 0.0), (0.02, 300.0, 300.0)],
                           dtype=[("time", float), ("pinion_torque", float), ("gear_speed", float)])
        simulate_fmu(str(me_fmus[version].path), fmi_type="ModelExchange", solver="CVode", stop_time=0.02,
                     output_interval=1e-4, start_values={"pinion_torque": 0.0, "gear_speed": 0.0}, input=signals,
                     fmi_call_logger=log_call, relative_tolerance=1e-6)
        returned = [s for s in statuses if s in ("OK", "Warning", "Discard", "Error", "Fatal", "Pending")]
        assert len(returned) > 1000 and set(returned) == {"OK"}, set(returned)


def test_the_phase_wraps_by_whole_periods_at_a_step_event(me_fmus):
    inst = _ME(me_fmus[2], 2, {"pinion_torque": 125.0, "gear_speed": 300.0})
    try:
        x = inst.states()
        wrap = 2 * np.pi * 1024
        x[2] = wrap + 0.25
        inst.set_states(x)
        before = np.r_[inst.derivatives(), inst.reals(["mesh_force", "mesh_stiffness"])]
        enter, terminate = inst.fmu.completedIntegratorStep()
        assert enter and not terminate
        inst.fmu.enterEventMode()
        needed, terminate, nominals, values_changed, time_defined, _ = inst.update()
        assert values_changed and not needed and not terminate and not time_defined
        inst.fmu.enterContinuousTimeMode()
        after = inst.states()
        assert after[2] == pytest.approx(0.25, abs=1e-9)
        assert np.array_equal(after[[0, 1, 3, 4, 5]], x[[0, 1, 3, 4, 5]])
        now = np.r_[inst.derivatives(), inst.reals(["mesh_force", "mesh_stiffness"])]
        assert np.allclose(now, before, rtol=1e-9, atol=0)
        assert inst.fmu.completedIntegratorStep() == (False, False)
    finally:
        inst.close()


def test_calls_of_the_other_interface_or_out_of_order_are_errors_and_the_instance_lives(me_fmus):
    inst = _ME(me_fmus[2], 2, {"pinion_torque": 125.0, "gear_speed": 300.0})
    try:
        x = inst.states()
        # the C functions themselves, for their statuses (fmpy's wrappers raise above Warning)
        do_step = inst.fmu.dll.fmi2DoStep
        do_step.argtypes, do_step.restype = [c_void_p, c_double, c_double, c_int], c_int
        assert do_step(inst.fmu.component, 0.0, 1e-4, 1) == 3  # co-simulation's call: Error
        with pytest.raises(FMICallException):
            inst.update()  # newDiscreteStates outside event mode
        with pytest.raises(FMICallException):
            inst.fmu.getContinuousStates((c_double * 5)(), 5)  # the wrong number of states
        with pytest.raises(FMICallException):  # a parameter is no known of a directional derivative
            inst.fmu.getDirectionalDerivative([inst.vr["dte_rate"]], [inst.vr["damping_ratio"]], [1.0])
        bad = x.copy()
        bad[0] = np.nan
        set_states = inst.fmu.dll.fmi2SetContinuousStates
        set_states.argtypes, set_states.restype = [c_void_p, c_double * 6, c_int], c_int
        assert set_states(inst.fmu.component, (c_double * 6)(*bad), 6) == 2  # Discard, the states kept
        assert np.array_equal(inst.states(), x)
        assert np.all(np.isfinite(inst.derivatives()))
    finally:
        inst.close()


def test_fmu_states_of_model_exchange_round_trip_and_stay_with_their_interface(me_fmus):
    """A saved ME state, also serialised, gives the same derivatives again after the states moved; a
    co-simulation instance refuses it."""
    inst = _ME(me_fmus[2], 2, {"pinion_torque": 125.0, "gear_speed": 300.0, "mass_model": 1})
    try:
        x = inst.states()
        x[2] += 1.0
        inst.set_states(x)
        expected = inst.derivatives()
        saved = inst.fmu.getFMUstate()
        blob = inst.fmu.serializeFMUstate(saved)
        moved = x.copy()
        moved[0] += 3e-6
        inst.set_states(moved)
        assert not np.array_equal(inst.derivatives(), expected)
        inst.fmu.setFMUstate(saved)
        assert np.array_equal(inst.derivatives(), expected)
        inst.set_states(moved)
        inst.fmu.setFMUstate(inst.fmu.deSerializeFMUstate(blob))
        assert np.array_equal(inst.states(), x) and np.array_equal(inst.derivatives(), expected)
        from gear_fmu.systems.host import MeshFMU

        with MeshFMU(me_fmus[2].path) as cs:
            with pytest.raises(Exception, match="state"):
                cs.set_state(cs.deserialize((bytes(blob), 0.0)))
    finally:
        inst.close()
