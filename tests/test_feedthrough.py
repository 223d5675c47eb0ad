"""Co-simulation's direct feedthrough: outputs read after new inputs, before the next doStep.

Both runtimes declare one ModelStructure, Model Exchange's: the mesh force, the stiffness and the
transmission errors depend on pinion_torque and gear_speed. In co-simulation that holds too: an
output read after a new input is the output at the current state with the new input. The checks:

* against a second instance started at the same state (static_start off, initial_dte,
  initial_dte_rate and initial_mesh_phase read from the first) with the new inputs, whose outputs
  at initialisation are computed from nothing but those; with the pinion mass model the pinion
  speed w_p is the state, so a new gear speed keeps w_p and moves q' = R_bp w_p - R_bg w_g;
* the declared dependencies against what a perturbation of each input changes, in both mass
  models: nothing changes that is not declared, and every declared input changes its output in
  one of them;
* reading the outputs in between changes no step, bit for bit, and the Python runtime gives the
  native one's values bit for bit;
* a non-finite input read through is an Error with its reason, the last step's outputs kept.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException

from gear_fmu.export.build import build_fmu
from gear_fmu.systems.host import MeshFMU
from gear_fmu.export.native_export import find_compiler
from model import load_pair

pytestmark = pytest.mark.skipif(find_compiler() is None, reason="no C compiler")

T0, T1 = 100.0, 160.0  # N.m: two torques inside the default table
W0, W1 = 2 * math.pi * 2000 / 50, 2 * math.pi * 2600 / 50  # rad/s: mesh frequencies 2 and 2.6 kHz
STEP = 1e-5  # s
INPUTS = ("pinion_torque", "gear_speed")
# the outputs a state at rest in the energies shares with a fresh instance (the energies start at 0)
MESH_OUTPUTS = ("pinion_speed", "gear_torque", "dte", "dte_rate", "mesh_force", "mesh_stiffness", "mesh_frequency",
                "mesh_potential_energy", "pinion_kinetic_energy", "mesh_damping", "unloaded_transmission_error",
                "static_transmission_error")


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    folder = tmp_path_factory.mktemp("feedthrough")
    pair = load_pair("B-1.37")
    return {
        "python": build_fmu(pair, folder / "python.fmu").path,
        "native2": build_fmu(pair, folder / "native2.fmu", runtime="native", fmi_version=2).path,
        "native3": build_fmu(pair, folder / "native3.fmu", runtime="native", fmi_version=3).path,
    }


class Slave(MeshFMU):
    """A co-simulation instance at (T0, W0) unless told, by variable name, with steps of STEP."""

    def __init__(self, path, parameters: dict | None = None, inputs=(T0, W0)):
        super().__init__(path, parameters={**(parameters or {}), "pinion_torque": inputs[0], "gear_speed": inputs[1]})

    def get(self, *names: str) -> list[float]:
        return list(self.get_reals(names))

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            super().step(STEP)


@pytest.mark.parametrize("kind", ["native2", "native3"])
@pytest.mark.parametrize("mass_model", [0, 1])
def test_new_inputs_read_through_are_the_outputs_of_a_fresh_instance_at_that_state(fmus, kind, mass_model):
    """After 300 steps at (T0, W0), set (T1, W1) and read: the same outputs as a new instance started
    at that state with (T1, W1). Before the fix the last step's outputs came back (a stiffness of
    T0's table row, a force with W0's mesh-phase rate)."""
    slave = Slave(fmus[kind], {"mass_model": mass_model})
    try:
        slave.step(300)
        stale = dict(zip(MESH_OUTPUTS, slave.get(*MESH_OUTPUTS)))
        q, qd, x = slave.get("dte", "dte_rate", "mesh_phase")
        pinion_speed = stale["pinion_speed"]
        slave.set("pinion_torque", T1)
        slave.set("gear_speed", W1)
        fed = dict(zip(MESH_OUTPUTS, slave.get(*MESH_OUTPUTS)))
    finally:
        slave.close()
    pair = load_pair("B-1.37")
    radius = 0.5 * pair.module * pair.gear.teeth * math.cos(pair.pressure_angle)  # R_bg [m]
    # the pinion model holds w_p: q' moves by -R_bg (W1 - W0); the paper model holds q'
    expected_qd = qd - radius * (W1 - W0) if mass_model == 1 else qd
    assert fed["dte_rate"] == pytest.approx(expected_qd, rel=1e-12, abs=1e-15)
    if mass_model == 1:
        assert fed["pinion_speed"] == pytest.approx(pinion_speed, rel=1e-12)
    fresh = Slave(fmus[kind], {"mass_model": mass_model, "static_start": False, "initial_dte": q,
                               "initial_dte_rate": fed["dte_rate"], "initial_mesh_phase": x}, inputs=(T1, W1))
    try:
        reference = dict(zip(MESH_OUTPUTS, fresh.get(*MESH_OUTPUTS)))
    finally:
        fresh.close()
    for name in MESH_OUTPUTS:
        assert fed[name] == pytest.approx(reference[name], rel=1e-13, abs=1e-300), name
    for name in ("mesh_stiffness", "mesh_force", "static_transmission_error", "mesh_frequency"):
        assert abs(fed[name] - stale[name]) > 1e-4 * abs(stale[name]), name  # the old outputs would fail


def _declared(md) -> dict[str, set[str]]:
    return {u.variable.name: {d.name for d in (u.dependencies or []) if d.causality == "input"} for u in md.outputs}


@pytest.mark.parametrize("kind", ["python", "native2", "native3"])
def test_the_declared_input_dependencies_are_the_ones_co_simulation_has(fmus, kind):
    """Perturb each input before the next step: an output that changes must declare the input,
    and every declared input must change its output in one of the two mass models."""
    md = read_model_description(str(fmus[kind]))
    declared = _declared(md)
    reals = [n for n in declared if n != "contact_state"]
    seen: dict[str, set[str]] = {n: set() for n in declared}
    for mass_model in (0, 1):
        for name, value in (("pinion_torque", T1), ("gear_speed", W1)):
            slave = Slave(fmus[kind], {"mass_model": mass_model})
            try:
                slave.step(300)
                before = dict(zip(reals, slave.get(*reals)))
                slave.set(name, value)
                after = dict(zip(reals, slave.get(*reals)))
            finally:
                slave.close()
            for output in reals:
                if abs(after[output] - before[output]) > 1e-12 * abs(before[output]):
                    assert name in declared[output], f"{output} changes with {name}, which it does not declare"
                    seen[output].add(name)
    for output in reals:
        assert seen[output] == declared[output], output
    assert declared["contact_state"] == set()  # a discrete output: the contact changes only in a step


def _run(path, mass_model: int, read_between: bool) -> list[float]:
    slave = Slave(path, {"mass_model": mass_model})
    try:
        out = []
        slave.step(200)
        for torque, speed in ((T1, W1), (T0, W1), (T0, W0)):
            slave.set("pinion_torque", torque)
            slave.set("gear_speed", speed)
            if read_between:
                out += slave.get(*MESH_OUTPUTS)
            slave.step(50)
            out += slave.get(*MESH_OUTPUTS, "mesh_dissipated_energy", "input_work", "output_work")
        return out
    finally:
        slave.close()


@pytest.mark.parametrize("mass_model", [0, 1])
def test_reading_through_changes_no_step_and_both_runtimes_agree_bit_for_bit(fmus, mass_model):
    runs = {kind: _run(fmus[kind], mass_model, read_between=True) for kind in fmus}
    plain = _run(fmus["native2"], mass_model, read_between=False)
    assert runs["python"] == runs["native2"] == runs["native3"]  # bit for bit, the read-through values too
    width = len(MESH_OUTPUTS)
    assert len(plain) == 3 * (width + 3)
    after_steps = []
    for k in range(3):  # each block: the read-through, then the outputs after 50 steps
        start = k * (2 * width + 3) + width
        after_steps += runs["native2"][start:start + width + 3]
    assert after_steps == plain  # the same steps, bit for bit, with or without the reads


@pytest.mark.parametrize("kind", ["python", "native2", "native3"])
def test_a_non_finite_input_read_through_is_an_error_and_the_outputs_are_kept(fmus, kind):
    slave = Slave(fmus[kind])
    try:
        slave.step(10)
        force = slave.get("mesh_force")
        slave.set("pinion_torque", math.nan)
        with pytest.raises(FMICallException):
            slave.get("mesh_force")
        assert any("pinion_torque must be finite" in m and "the outputs are those of the last step" in m
                   for _, m in slave.messages), slave.messages
        slave.set("pinion_torque", T0)  # the same torque again: the last step's outputs, and it runs on
        assert slave.get("mesh_force") == force
        slave.step(1)
        assert np.isfinite(slave.get("mesh_force"))
    finally:
        slave.close()
