"""The FMU's dynamics: kernel accuracy against an independent solver, limits, and the slave's FMI behaviour."""

import json
import math
import uuid

import numpy as np
import pytest

from gear_fmu.export.build import fmu_tables
from gear_fmu.runtime import kernel
from gear_fmu.runtime.slave import GearMeshSlave
from model import load_pair
from reference import reference_dte
from reference import epsilon as reference_epsilon
from reference import stiffness as reference_stiffness


@pytest.fixture(scope="session")
def tables_relieved():
    """B-1.37 with 12 um of linear tip relief on both bodies from d = 152.5 mm (near its optimum at
    170 N.m)."""
    tables = fmu_tables(load_pair("B-1.37", {"tip_relief": 12e-6, "tip_relief_start_diameter": 0.1525}))
    tables["model_name"] = "GearMeshSlave"
    tables["guid"] = str(uuid.uuid4())
    return tables




def make_slave(tmp_path, tables, **params):
    (tmp_path / "tables.json").write_text(json.dumps(tables))
    slave = GearMeshSlave(instance_name="test", resources=str(tmp_path))
    slave.setup_experiment(0.0)
    slave.enter_initialization_mode()
    for key, value in params.items():
        setattr(slave, key, value)
    slave.exit_initialization_mode()
    return slave


def get(slave, name):
    return next(v for v in slave.vars.values() if v.name == name).getter()


def run(slave, duration, step, record=None):
    t, rows = 0.0, []
    n = int(round(duration / step))
    for i in range(n):
        assert slave.do_step(t, step)
        t = (i + 1) * step
        rows.append([t] + [get(slave, v) for v in record or []])
    return np.array(rows)


def coefficients(tables, torque, harmonics=4, etc=True, ute=False):
    """The kernel's coefficient array [K0, a_n, b_n, e_0, e_n, f_n] at ``torque``, interpolated here
    with numpy; the unloaded transmission error epsilon is the table's with ``ute``, else zero."""
    key = "etc" if etc else "no_etc"
    grid = np.array(tables["torque"])

    def block(mean, cos, sin):
        return [np.interp(torque, grid, tables[key][mean]),
                *[np.interp(torque, grid, np.array(tables[key][cos])[:, n]) for n in range(harmonics)],
                *[np.interp(torque, grid, np.array(tables[key][sin])[:, n]) for n in range(harmonics)]]

    stiffness = block("mean", "cos", "sin")
    epsilon = block("ute_mean", "ute_cos", "ute_sin") if ute else [0.0] * (2 * harmonics + 1)
    return np.array([*stiffness, *epsilon])


@pytest.mark.slow
@pytest.mark.parametrize("relief, torque, zeta", [(0.0, 170.0, 0.04), (12e-6, 60.0, 0.02)])
def test_kernel_matches_dop853_reference_with_separation(tables_b137, tables_relieved, relief, torque, zeta):
    """200 mesh cycles near resonance with tooth separation: DTE error < 0.5 % of the static deflection,
    without and with the unloaded transmission error epsilon of a 12 um tip relief on both bodies
    (the reference integrates q itself, the kernel u = q - epsilon). The relief calms the mesh at
    170 N.m; below its design load it excites it again, and the teeth separate."""
    b, n = 1e-5, 4
    tables = tables_relieved if relief else tables_b137
    coef = coefficients(tables, torque, n, ute=bool(relief))
    mass, rbp = tables_b137["equivalent_mass"], tables_b137["base_radius_pinion"]
    fn = math.sqrt(coef[0] / mass) / (2 * math.pi)
    fm = 0.98 * fn
    load = torque / rbp
    static = load / coef[0]
    p = kernel.new_params()
    p[:8] = [mass, 2 * zeta * math.sqrt(mass * coef[0]), load, 2 * math.pi * fm, b, 1.0, 1.0 / (64 * fm), 0.0]
    state = kernel.new_state()
    e0, de0 = kernel.unloaded_error(coef, n, 0.0)
    q0 = b + e0 + load / kernel.stiffness(coef, n, 0.0)
    v0 = p[3] * de0
    state[:5] = [0.0, q0, v0, 0.0, 1.0]
    step = 1e-4
    times = np.arange(0.0, 200 / fm, step)
    q = [q0]
    modes = [1]
    for _ in times[1:]:
        assert kernel.advance(state, coef, n, p, kernel.NO_KNOTS, step) >= 0
        q.append(state[1])
        modes.append(state[4])
    if relief:
        x = p[3] * times
        assert np.ptp([reference_epsilon(coef, n, xi) for xi in x[:100]]) > 0.5e-6  # epsilon drives it
    ref_q, _ = reference_dte(coef, n, mass, p[1], load, p[3], b, q0, v0, 0.0, times)
    assert 0 in modes, "the case must separate the teeth"
    error = np.max(np.abs(np.array(q) - ref_q)) / static
    print(f"DTE error vs DOP853: {100 * error:.4f} % of the static deflection, {modes.count(0)} samples apart")
    assert error < 0.005, error


@pytest.mark.skipif(not kernel.COMPILED, reason="numba is not installed: the 'compiled' kernel is the interpreted one")
def test_compiled_and_python_kernels_agree(tables_b137):
    """numba and the interpreter follow the same IEEE operations: the same bits after 300 steps."""
    coef = coefficients(tables_b137, 120.0, 4)
    p = kernel.new_params()
    mass = tables_b137["equivalent_mass"]
    p[:8] = [mass, 2 * 0.04 * math.sqrt(mass * coef[0]), 1700.0, 2 * math.pi * 2500.0, 1e-5, 1.0, 1 / (64 * 2500.0), 0.0]
    twin = kernel.interpreted()
    assert not twin.COMPILED
    a, b = kernel.new_state(), kernel.new_state()
    a[:5] = b[:5] = [0.0, 1.5e-5, 0.0, 0.3, 1.0]
    for _ in range(300):
        kernel.advance(a, coef, 4, p, kernel.NO_KNOTS, 1e-4)
        twin.advance(b, coef, 4, p, twin.NO_KNOTS, 1e-4)
    assert np.array_equal(a, b)
    assert kernel.stiffness(coef, 4, 1.234) == twin.stiffness(coef, 4, 1.234)


def test_static_limit_follows_stiffness(tmp_path, tables_b137):
    """At low speed the DTE is b + epsilon(x) + T / (R_bp K_m(x)) at every instant (Eq. 3.6 with the
    unloaded transmission error; epsilon and K_m from the table's Fourier series, evaluated here)."""
    speed = 2 * math.pi * 20.0 / 50
    slave = make_slave(tmp_path, tables_b137, gear_speed=speed, pinion_torque=150.0)
    rows = run(slave, 0.1, 1e-3, ["dte", "mesh_stiffness", "static_transmission_error"])[20:]
    coef = coefficients(tables_b137, 150.0, 4, ute=True)
    x = 50 * speed * rows[:, 0]
    n = np.arange(1, 5)
    epsilon = coef[9] + np.cos(np.outer(x, n)) @ coef[10:14] + np.sin(np.outer(x, n)) @ coef[14:18]
    stiffness = coef[0] + np.cos(np.outer(x, n)) @ coef[1:5] + np.sin(np.outer(x, n)) @ coef[5:9]
    expected = slave.half_backlash + epsilon + 150.0 / (tables_b137["base_radius_pinion"] * stiffness)
    assert np.max(np.abs(epsilon)) > 0.03 * np.max(expected - slave.half_backlash)  # epsilon matters here
    assert np.max(np.abs(rows[:, 2] / stiffness - 1)) < 1e-12
    assert np.max(np.abs(rows[:, 1] / expected - 1)) < 2e-3
    assert np.max(np.abs(rows[:, 3] / expected - 1)) < 1e-12  # the static_transmission_error output


def test_linear_limit_matches_closed_form(tmp_path, tables_b137):
    """Constant stiffness, no separation, harmonic load: steady amplitude and phase of the closed form."""
    tables = json.loads(json.dumps(tables_b137))
    for key in ("etc", "no_etc"):
        for name in ("cos", "sin", "ute_cos", "ute_sin"):
            tables[key][name] = np.zeros_like(tables[key][name]).tolist()
        tables[key]["ute_mean"] = [0.0] * len(tables["torque"])
        tables[key]["mean"] = [3.0e8] * len(tables["torque"])
    slave = make_slave(tmp_path, tables, half_backlash=0.0, pinion_torque=150.0, damping_ratio=0.05)
    rbp, mass, k = tables["base_radius_pinion"], tables["equivalent_mass"], 3.0e8
    wn = math.sqrt(k / mass)
    omega = 0.8 * wn
    w0 = 150.0
    step = 2e-6
    times, q = [], []
    for i in range(int(0.03 / step)):
        t0 = i * step
        slave.pinion_torque = w0 + 20.0 * math.sin(omega * (t0 + step / 2))  # midpoint hold: O(h^2)
        assert slave.do_step(t0, step)
        times.append(t0 + step)
        q.append(get(slave, "dte"))
    times, q = np.array(times), np.array(q)
    zeta = 0.05
    amp = (20.0 / rbp) / (mass * math.hypot(wn**2 - omega**2, 2 * zeta * wn * omega))
    lag = math.atan2(2 * zeta * wn * omega, wn**2 - omega**2)
    late = times > 0.02
    fit = np.column_stack([np.sin(omega * times[late]), np.cos(omega * times[late]), np.ones(late.sum())])
    (s, c, mean), *_ = np.linalg.lstsq(fit, q[late], rcond=None)
    assert math.hypot(s, c) == pytest.approx(amp, rel=5e-3)
    assert math.atan2(-c, s) == pytest.approx(lag, abs=5e-3)
    assert mean == pytest.approx(w0 / rbp / k, rel=1e-3)


@pytest.mark.parametrize("mesh_frequency, substeps", [(2000.0, 1000), (2000.0, 20000), (5.0, 1000), (5.0, 20000)])
def test_stiffness_recurrence_matches_the_fourier_sum(tables_b137, mesh_frequency, substeps):
    """K_m at the end of one long communication step, which the kernel carries through the
    sub-steps by each harmonic's three-term recurrence, equals the Fourier sum evaluated with
    numpy at the exact phase x0 + x' duration, to 1.5e-13 of K0 (8 harmonics, B-1.37). Without
    the re-anchoring every 64 sub-steps the error is 3e-13 to 2e-9 here; at 5 Hz the phase
    advance per half sub-step is 1e-4 rad, where the recurrence's round-off grows fastest."""
    coef = coefficients(tables_b137, 170.0, harmonics=8, ute=True)
    mass = tables_b137["equivalent_mass"]
    fn = math.sqrt(coef[0] / mass) / (2 * math.pi)
    rate = 2 * math.pi * mesh_frequency
    h = min(1 / (64 * mesh_frequency), 1 / (64 * fn))
    p = kernel.new_params()
    p[:8] = [mass, 2 * 0.05 * math.sqrt(mass * coef[0]), 170.0 / tables_b137["base_radius_pinion"], rate, 0.0, 1.0, h, 0.0]
    state = kernel.new_state()
    state[kernel.PHASE], state[kernel.CONTACT], state[kernel.DTE] = 0.3, 1.0, p[kernel.LOAD] / coef[0]
    assert kernel.advance(state, coef, 8, p, kernel.NO_KNOTS, substeps * h) >= 0
    x = 0.3 + rate * substeps * h
    n = np.arange(1, 9)
    exact = coef[0] + np.sum(coef[1:9] * np.cos(n * x) + coef[9:17] * np.sin(n * x))
    assert abs(state[kernel.STIFFNESS] - exact) < 1.5e-13 * coef[0]


def test_result_independent_of_communication_step(tmp_path, tables_b137):
    speed = 2 * math.pi * 2600.0 / 50
    results = {}
    for step in (1e-5, 1e-4, 1e-3):
        slave = make_slave(tmp_path, tables_b137, gear_speed=speed)
        rows = run(slave, 0.02, step, ["dte"])
        results[step] = rows[-1, 1]
    static = 170.0 / tables_b137["base_radius_pinion"] / tables_b137["etc"]["mean"][15]
    values = np.array(list(results.values()))
    assert np.ptp(values) / static < 1e-3, results


def test_state_round_trip_is_bit_exact(tmp_path, tables_b137):
    slave = make_slave(tmp_path, tables_b137, gear_speed=2 * math.pi * 2700.0 / 50)
    run(slave, 0.005, 1e-4)
    saved = slave._get_fmu_state()
    blob = slave._fmu_state_to_bytes(saved)
    first = run(slave, 0.003, 1e-4, ["dte", "dte_rate", "mesh_force", "contact_state"])
    slave.pinion_torque = 90.0  # disturb, then restore both ways
    run(slave, 0.001, 1e-4)
    slave._set_fmu_state(saved)
    again = run(slave, 0.003, 1e-4, ["dte", "dte_rate", "mesh_force", "contact_state"])
    slave._set_fmu_state(slave._fmu_state_from_bytes(blob))
    third = run(slave, 0.003, 1e-4, ["dte", "dte_rate", "mesh_force", "contact_state"])
    assert np.array_equal(first[:, 1:], again[:, 1:]) and np.array_equal(first[:, 1:], third[:, 1:])


def test_state_from_an_instance_with_other_harmonics_runs_with_them(tmp_path, tables_b137):
    """A state restored into another instance of the same FMU brings its harmonics N along: the
    step after it integrates with the restored N and coefficients, exactly as the saving instance."""
    speed = 2 * math.pi * 2700.0 / 50
    few = make_slave(tmp_path, tables_b137, gear_speed=speed, harmonics=2)
    many = make_slave(tmp_path, tables_b137, gear_speed=speed, harmonics=8)
    run(few, 0.002, 1e-4)
    run(many, 0.001, 1e-4)
    many._set_fmu_state(few._get_fmu_state())
    assert many._harmonics == 2
    expected = run(few, 0.002, 1e-4, ["dte", "dte_rate", "mesh_force"])
    restored = run(many, 0.002, 1e-4, ["dte", "dte_rate", "mesh_force"])
    assert np.array_equal(expected[:, 1:], restored[:, 1:])


def _logged(slave, status_name):
    return [m.msg for m in slave.log_queue if m.status.name == status_name]


@pytest.mark.parametrize("port, value", [("pinion_torque", float("nan")), ("gear_speed", float("inf")), ("pinion_torque", -float("inf"))])
def test_non_finite_input_refused_and_instance_usable(tmp_path, tables_b137, port, value):
    slave = make_slave(tmp_path, tables_b137)
    run(slave, 0.001, 1e-4)
    before = slave._state.copy()
    good = getattr(slave, port)
    setattr(slave, port, value)
    assert slave.do_step(0.001, 1e-4) is False
    assert any(port in m and "finite" in m for m in _logged(slave, "error"))
    assert np.array_equal(slave._state, before)
    setattr(slave, port, good)
    assert slave.do_step(0.001, 1e-4)


def test_torque_outside_table_is_clamped_with_a_notice(tmp_path, tables_b137):
    """Status OK (a strict master runs on) with one log line naming |T| and the table."""
    slave = make_slave(tmp_path, tables_b137)
    slave.pinion_torque = 500.0
    assert slave.do_step(0.0, 1e-4)
    assert [m for m in _logged(slave, "ok") if "above the stiffness table" in m] == [
        "pinion_torque |T| = 500 N.m is above the stiffness table [10, 200] N.m: the stiffness harmonics of "
        "200 N.m are held (the load itself is applied in full); rebuild with a wider --torque-range"]
    assert not _logged(slave, "warning")
    assert slave._params[kernel.LOAD] == pytest.approx(500.0 / tables_b137["base_radius_pinion"])
    assert slave._coef[0] == pytest.approx(tables_b137["etc"]["mean"][-1])


def test_negative_torque_loads_back_flank(tmp_path, tables_b137):
    slave = make_slave(tmp_path, tables_b137, pinion_torque=-100.0, gear_speed=5.0)
    assert get(slave, "contact_state") == -1  # contact_state at the start
    rows = run(slave, 0.01, 1e-4, ["dte", "contact_state", "gear_torque"])
    assert np.all(rows[:, 2] == -1) and np.all(rows[:, 1] < -slave.half_backlash)
    assert rows[-1, 3] == pytest.approx(-100.0 * tables_b137["base_radius_gear"] / tables_b137["base_radius_pinion"], rel=0.02)


def test_zero_and_negative_gear_speed_are_documented_behaviour(tmp_path, tables_b137):
    slave = make_slave(tmp_path, tables_b137, gear_speed=0.0)
    phase = slave._state[3]
    rows = run(slave, 0.005, 1e-4, ["mesh_frequency"])
    assert slave._state[3] == phase and np.all(rows[:, 1] == 0.0)  # static mesh: phase frozen
    slave.gear_speed = -50.0
    assert slave.do_step(0.005, 1e-4)
    # a reversal is normal operation: noted with status OK (a strict master stops on a warning)
    assert any("negative" in m for m in _logged(slave, "ok")) and not _logged(slave, "warning")


def test_below_the_table_holds_its_first_point_quietly_and_above_notes_once(tmp_path, tables_b137):
    slave = make_slave(tmp_path, tables_b137, pinion_torque=0.0, gear_speed=0.0)  # a start from rest
    assert not _logged(slave, "warning")
    for torque in (0.0, 3.0, -5.0, 0.0):
        slave.pinion_torque = torque
        assert slave.do_step(0.0, 1e-4)
        assert slave._coef[0] == tables_b137["etc"]["mean"][0]  # the lowest point's K0, bit for bit
    assert not _logged(slave, "warning")
    for torque in (500.0, 600.0, 100.0, 700.0, 150.0, math.nextafter(200.0, 300.0)):  # three excursions above
        slave.pinion_torque = torque
        assert slave.do_step(0.0, 1e-4)
    notes = [m for m in _logged(slave, "ok") if "above the stiffness table" in m]
    assert len(notes) == 3 and not _logged(slave, "warning")
    assert notes[-1].startswith("pinion_torque |T| = 200.00000000000003 N.m is above")  # not "200", as %g printed


def test_do_step_before_initialization(tmp_path, tables_b137):
    (tmp_path / "tables.json").write_text(json.dumps(tables_b137))
    slave = GearMeshSlave(instance_name="t", resources=str(tmp_path))
    assert slave.do_step(0.0, 1e-4) is False
    assert any("before the FMU was initialized" in m for m in _logged(slave, "error"))


@pytest.mark.parametrize("step", [0.0, -1e-4, float("nan"), 1e4])
def test_bad_communication_steps(tmp_path, tables_b137, step):
    slave = make_slave(tmp_path, tables_b137)
    assert slave.do_step(0.0, step) is False
    assert _logged(slave, "discard") and not _logged(slave, "error")  # a smaller step goes: Discard, as native
    assert slave.do_step(0.0, 1e-4)


def test_the_life_cycle_refuses_calls_in_the_wrong_state_and_changes_nothing(tmp_path, tables_b137):
    """Each call out of order is refused with an error log, as the native runtime's gm_state.c does,
    and the instance goes on where it was (PythonFMU itself let all of these through)."""
    (tmp_path / "tables.json").write_text(json.dumps(tables_b137))
    slave = GearMeshSlave(instance_name="t", resources=str(tmp_path))
    slave.exit_initialization_mode()  # before enterInitializationMode
    assert any("only allowed in initialization mode" in m for m in _logged(slave, "error"))
    assert not slave._initialized
    slave.setup_experiment(float("nan"))
    assert any("start time must be finite (got nan)" in m for m in _logged(slave, "error"))
    slave.setup_experiment(0.0)
    slave.enter_initialization_mode()
    slave.exit_initialization_mode()
    run(slave, 0.002, 1e-4)
    energy = get(slave, "mesh_potential_energy")
    slave.log_queue.clear()
    for call in (lambda: slave.setup_experiment(0.0), slave.enter_initialization_mode, slave.exit_initialization_mode):
        call()  # in the middle of a run: nothing is re-initialised
    assert len(_logged(slave, "error")) == 3
    assert get(slave, "mesh_potential_energy") == energy and slave._state[0] == pytest.approx(0.002)
    slave.terminate()
    slave.log_queue.clear()
    assert slave.do_step(0.002, 1e-4) is False
    slave.set_real([next(vr for vr, v in slave.vars.items() if v.name == "pinion_torque")], [50.0])
    assert [m for m in _logged(slave, "error") if "after terminate" in m] == [
        "doStep called after terminate", "pinion_torque cannot be set after terminate; the value is refused"]
    slave.terminate()
    assert any("terminate is only allowed after exitInitializationMode" in m for m in _logged(slave, "error"))


@pytest.mark.parametrize(
    "param, value, message",
    [
        ("damping_ratio", -0.1, "damping_ratio"),
        ("half_backlash", -1e-6, "half_backlash"),
        ("harmonics", 0, "harmonics"),
        ("harmonics", 99, "harmonics"),
        ("steps_per_cycle", 2, "steps_per_cycle"),
        ("initial_dte", float("nan"), "initial_dte"),
    ],
)
def test_invalid_parameters_are_refused_at_initialization(tmp_path, tables_b137, param, value, message):
    """No exception (PythonFMU would make it fmi2Fatal): an error log, then every step refused with it."""
    (tmp_path / "tables.json").write_text(json.dumps(tables_b137))
    slave = GearMeshSlave(instance_name="t", resources=str(tmp_path))
    slave.enter_initialization_mode()
    setattr(slave, param, value)
    slave.exit_initialization_mode()
    assert any(message in m and "invalid parameter" in m for m in _logged(slave, "error"))
    for _ in range(2):
        assert slave.do_step(0.0, 1e-4) is False  # refused, not crashed
    assert sum(message in m and "step refused" in m for m in _logged(slave, "error")) == 2


def test_fixed_parameters_cannot_change_after_initialization(tmp_path, tables_b137):
    slave = make_slave(tmp_path, tables_b137)
    refs = {v.name: vr for vr, v in slave.vars.items()}
    slave.set_real([refs["damping_ratio"], refs["pinion_torque"]], [0.5, 120.0])
    assert slave.damping_ratio == pytest.approx(tables_b137["damping_ratio"]) and slave.pinion_torque == 120.0
    assert any("damping_ratio is fixed after initialization" in m for m in _logged(slave, "error"))
    slave.set_boolean([refs["etc_enabled"]], [False])
    assert slave.etc_enabled is True
    assert slave.do_step(0.0, 1e-4)


# ------------------------------------------------------------------ closed forms, parameters, harmonics


def _constant_stiffness_run(q0, v0, load, b, k=2.5e8, m=0.75, periods=20, substeps=256, samples=64):
    """Kernel run with a constant stiffness (one zero harmonic), undamped: (t, q, modes, events)."""
    w = math.sqrt(k / m)
    period = 2 * math.pi / w
    coef = np.array([k, 0.0, 0.0, 0.0, 0.0, 0.0])  # one zero harmonic, no epsilon
    p = kernel.new_params()
    p[:8] = [m, 0.0, load, 0.0, b, 1.0, period / substeps, 0.0]
    s = kernel.new_state()
    s[:5] = [0.0, q0, v0, 0.0, float(kernel.contact_state(q0, b))]
    t, q, modes, events = [], [], [], 0
    for _ in range(periods * samples):
        e = kernel.advance(s, coef, 1, p, kernel.NO_KNOTS, period / samples)
        assert e >= 0
        events += e
        t.append(s[0])
        q.append(s[1])
        modes.append(int(s[4]))
    return np.array(t), np.array(q), np.array(modes), events, w


def test_zero_backlash_is_the_linear_oscillator():
    """b = 0: N(q) = q on both flanks, so q = A cos(w t) exactly, crossing the edge q = 0 twice a period."""
    amplitude = 2e-5
    t, q, modes, events, w = _constant_stiffness_run(amplitude, 0.0, 0.0, 0.0)
    assert np.max(np.abs(q - amplitude * np.cos(w * t))) < 2e-6 * amplitude
    assert set(modes) == {1, -1} and events == 40  # 20 periods, two flank changes each


def test_grazing_contact_follows_the_closed_form():
    """Undamped, constant load W from rest on the edge q = b: q = b + (W/k)(1 - cos w t) touches the
    edge with zero velocity once a period (grazing). The kernel follows it without chattering."""
    load, b, k = 1000.0, 1e-5, 2.5e8
    t, q, modes, events, w = _constant_stiffness_run(b, 0.0, load, b, k=k)
    assert np.max(np.abs(q - (b + load / k * (1 - np.cos(w * t))))) < 2e-6 * load / k
    assert events <= 2 and np.all(modes == 1)


def test_kernel_matches_dop853_reference_without_damping_when_apart(tables_b137):
    """damping_when_apart = false: no force at all while the teeth are apart (independent DOP853 run)."""
    torque, b, zeta, n = 170.0, 1e-5, 0.04, 4
    coef = coefficients(tables_b137, torque, n, ute=True)
    mass, rbp = tables_b137["equivalent_mass"], tables_b137["base_radius_pinion"]
    fm = 0.9 * math.sqrt(coef[0] / mass) / (2 * math.pi)
    load = torque / rbp
    p = kernel.new_params()
    p[:8] = [mass, 2 * zeta * math.sqrt(mass * coef[0]), load, 2 * math.pi * fm, b, 0.0, 1.0 / (64 * fm), 0.0]
    q0 = b + load / kernel.stiffness(coef, n, 0.0)
    state = kernel.new_state()
    state[:5] = [0.0, 1.6 * q0, 0.0, 0.0, 1.0]  # kicked: it separates in the first cycles
    step = 1e-4
    times = np.arange(0.0, 100 / fm, step)
    q, modes = [state[1]], [1]
    for _ in times[1:]:
        assert kernel.advance(state, coef, n, p, kernel.NO_KNOTS, step) >= 0
        q.append(state[1])
        modes.append(state[4])
    ref_q, _ = reference_dte(coef, n, mass, p[1], load, p[3], b, 1.6 * q0, 0.0, 0.0, times, damp_apart=False)
    assert 0 in modes
    assert np.max(np.abs(np.array(q) - ref_q)) / (load / coef[0]) < 0.005


def test_damping_when_apart_decides_the_force_of_separated_teeth(tmp_path, tables_b137):
    common = dict(gear_speed=2 * math.pi * 2650 / 50, damping_ratio=0.02)
    forces = {}
    for flag in (True, False):
        folder = tmp_path / str(flag)
        folder.mkdir()
        slave = make_slave(folder, tables_b137, damping_when_apart=flag, **common)
        rows = run(slave, 0.05, 1e-5, ["mesh_force", "contact_state"])
        apart = rows[:, 2] == 0
        assert apart.sum() > 500
        forces[flag] = rows[apart, 1]
    assert np.all(forces[False] == 0.0)  # the paper's alternative: nothing acts across the gap
    assert np.all(forces[True] != 0.0)  # c q' keeps acting


def test_initial_values_and_phase_without_static_start(tmp_path, tables_b137):
    """static_start = false: the state starts at initial_dte, initial_dte_rate, initial_mesh_phase
    and the free transient follows an independent DOP853 run from there."""
    q0, v0, x0, torque, fm = 3e-5, 0.02, 1.0, 120.0, 1500.0
    slave = make_slave(tmp_path, tables_b137, static_start=False, initial_dte=q0, initial_dte_rate=v0,
                       initial_mesh_phase=x0, pinion_torque=torque, gear_speed=2 * math.pi * fm / 50)
    coef = coefficients(tables_b137, torque, 4, ute=True)
    assert get(slave, "dte") == q0 and get(slave, "dte_rate") == v0
    assert get(slave, "mesh_stiffness") == pytest.approx(float(reference_stiffness(coef, 4, x0)), rel=1e-12)
    rows = run(slave, 20 / fm, 1e-5, ["dte"])
    mass, rbp = tables_b137["equivalent_mass"], tables_b137["base_radius_pinion"]
    damping = 2 * tables_b137["damping_ratio"] * math.sqrt(mass * coef[0])
    times = np.concatenate([[0.0], rows[:, 0]])
    ref_q, _ = reference_dte(coef, 4, mass, damping, torque / rbp, 2 * math.pi * fm, tables_b137["half_backlash"],
                             q0, v0, x0, times)
    assert np.max(np.abs(rows[:, 1] - ref_q[1:])) < 1e-4 * (torque / rbp / coef[0])


@pytest.fixture(scope="module")
def unequal_tables():
    """The 2:1 reducer (z 25/50) with a torque grid that holds 100 N.m exactly."""

    pair = load_pair("reducer-25-50")
    tables = fmu_tables(pair, (20.0, 180.0), 9)
    tables["model_name"] = "GearMeshSlave"
    tables["guid"] = str(uuid.uuid4())
    return pair, tables


@pytest.mark.parametrize("harmonics", [1, 2, 8])
def test_fmu_stiffness_is_the_models_fourier_series_on_an_unequal_pair(tmp_path, unequal_tables, harmonics):
    """K_m(t) of the FMU over one mesh cycle of the 25/50 pair at 100 N.m equals the model's
    K0 + sum_{n <= N} K_n cos(n x - psi_n) (x the phase, 2 pi per mesh cycle: z_g teeth per gear turn),
    and with 8 harmonics it follows the model's waveform itself."""
    from model import mesh_stiffness

    pair, tables = unequal_tables
    fm, samples = 100.0, 100
    slave = make_slave(tmp_path, tables, pinion_torque=100.0, gear_speed=2 * math.pi * fm / pair.gear.teeth,
                       harmonics=harmonics)
    fmu_k = run(slave, 1 / fm, 1 / (fm * samples), ["mesh_stiffness"])[:, 1]
    res = mesh_stiffness(pair, 100.0, points=samples, harmonics=harmonics)
    x = 2 * math.pi * np.arange(1, samples + 1) / samples
    n = np.arange(1, harmonics + 1)[:, None]
    series = res.mean_stiffness + np.sum(res.harmonic_amplitude[:, None] * np.cos(n * x - res.harmonic_phase[:, None]), axis=0)
    assert np.max(np.abs(fmu_k - series)) < 1e-9 * res.mean_stiffness
    if harmonics == 8:
        rms = math.sqrt(np.mean((fmu_k - res.mesh_stiffness) ** 2))
        assert rms < 0.02 * res.mean_stiffness  # the truncation of the waveform's steps at 8 harmonics
