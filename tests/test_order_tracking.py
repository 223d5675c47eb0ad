"""mesh_phase and gear_angle, the outputs for order tracking, in both runtimes and both interfaces.

* Co-simulation: gear_angle is the integral of the gear speed the steps ran with (held: the sum of
  h w_g; with input derivatives the parabola's integral), and mesh_phase is initial_mesh_phase +
  z_g gear_angle reduced to 2 pi; both runtimes give the same bits, FMU states keep them.
* Model Exchange: gear_angle follows the phase state through its wraps by whole periods.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import simulate_fmu

from gear_fmu.export.build import build_fmu, fmu_tables
from gear_fmu.export.native_export import find_compiler
from gear_fmu.systems.host import MeshFMU
from model import load_pair

RANGE, TORQUES, STEP = (10.0, 300.0), 6, 1e-5


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    if find_compiler() is None:
        pytest.skip("no C compiler on this machine")
    folder = tmp_path_factory.mktemp("order")
    tables = fmu_tables(load_pair("B-1.37"), RANGE, TORQUES)
    return {
        rt: build_fmu("B-1.37", folder / f"{rt}.fmu", RANGE, TORQUES, runtime=rt, tables=tables).path
        for rt in ("python", "native")
    }, tables


def _speeds(n: int) -> np.ndarray:
    """A run-up from rest, a reversal through zero and a hold [rad/s]."""
    return np.interp(np.arange(n), [0, 800, 1600, 2000, 3000], [0.0, 250.0, 250.0, -80.0, -80.0])


def test_the_angle_is_the_integral_of_the_speed_and_the_phase_follows_it(fmus):
    paths, tables = fmus
    speeds = _speeds(3000)
    runs = {}
    for runtime, path in paths.items():
        rows = []
        with MeshFMU(path, parameters={"gear_speed": 0.0, "initial_mesh_phase": 0.7, "mass_model": 1}) as fmu:
            rows.append(fmu.get_reals(["gear_angle", "mesh_phase"]))
            for w in speeds:
                fmu.set("gear_speed", float(w))
                fmu.step(STEP)
                rows.append(fmu.get_reals(["gear_angle", "mesh_phase"]))
        runs[runtime] = np.array(rows)
    assert np.array_equal(runs["python"], runs["native"])
    angle, phase = runs["native"].T
    expected = np.concatenate([[0.0], np.cumsum(STEP * speeds)])
    assert angle == pytest.approx(expected, rel=1e-12, abs=1e-15)
    assert angle.max() > 3.0 and angle[-1] < angle.max()  # it ran forward, then back
    wrapped = np.mod(0.7 + tables["teeth_gear"] * angle, 2 * math.pi)
    difference = np.angle(np.exp(1j * (wrapped - phase)))
    assert np.max(np.abs(difference)) < 1e-9
    assert np.all((0.0 <= phase) & (phase < 2 * math.pi))


def test_an_fmu_state_keeps_the_angle(fmus):
    paths, _ = fmus
    for path in paths.values():
        with MeshFMU(path, parameters={"gear_speed": 120.0}) as fmu:
            for _ in range(100):
                fmu.step(STEP)
            saved = fmu.get_state()
            angle = fmu.get_reals(["gear_angle"])[0]
            for _ in range(50):
                fmu.step(STEP)
            fmu.set_state(saved)
            assert fmu.get_reals(["gear_angle"])[0] == angle == pytest.approx(100 * STEP * 120.0, rel=1e-12)
            for _ in range(50):
                fmu.step(STEP)
            restored = fmu.deserialize(fmu.serialize(saved))  # through the bytes of a serialised state
            fmu.set_state(restored)
            assert fmu.get_reals(["gear_angle"])[0] == angle
            fmu.free_state(restored)
            fmu.free_state(saved)


def test_model_exchange_carries_the_angle_through_the_phase_wraps(fmus):
    """At 300 rad/s for 0.6 s the phase state turns 300 x 0.6 x 50 = 9000 rad: past 2 pi 1024 =
    6434 rad, where a step event takes whole periods off it (gm_exchange.c's me_wrap_phase)."""
    paths, _ = fmus
    result = simulate_fmu(
        str(paths["native"]),
        fmi_type="ModelExchange",
        solver="CVode",
        stop_time=0.6,
        output_interval=1e-3,
        start_values={"gear_speed": 300.0, "pinion_torque": 170.0},
        relative_tolerance=1e-8,
        output=["gear_angle", "mesh_phase"],
    )
    assert result["gear_angle"][-1] == pytest.approx(300.0 * 0.6, rel=1e-9)
    steps = np.diff(result["gear_angle"])  # no jump at the wrap (fmpy records an event's time twice: a 0)
    assert np.all(steps > -1e-9) and np.max(steps) < 300.0 * 1e-3 * (1 + 1e-6)
    assert result["mesh_phase"].max() > 2 * math.pi * 1000  # ME's phase state is not reduced every cycle
