"""The unloaded transmission error epsilon in the dynamics (Zheng et al. 2022, Eqs. 3.4 and 3.6).

* The model: epsilon = Delta - W / K_m reconstructs the loaded STE exactly, is sum k_j g_j / sum k_j
  (checked from the load shares and the pairs' gaps), and is zero without gaps.
* The FMU: at a quasi-static mesh frequency its DTE reproduces the loaded STE within the Fourier
  truncation, with and without tip relief (the relief used to raise the FMU's excitation by 444 %).
* A linear mesh (no backlash, constant K) driven by a harmonic epsilon matches the transfer function
  of m q'' + c (q' - epsilon') + K (q - epsilon) = W.
"""

from __future__ import annotations

import json
import math
import uuid

import numpy as np
import pytest

from gear_fmu.export.build import build_fmu, fmu_tables
from gear_fmu.systems.host import MeshFMU
from gear_fmu.export.native_export import find_compiler
from gear_fmu.runtime.slave import GearMeshSlave
from model import build_model, load_pair, mesh_stiffness

RELIEF = {"tip_relief": 12e-6, "tip_relief_start_diameter": 0.1525}  # both bodies, from d = 152.5 mm
STEEP = {"tip_relief": 20e-6, "tip_relief_start_diameter": 0.1530}  # the case, from d = 153.0 mm
HARMONICS = 8


def truncated(values: np.ndarray, harmonics: int, points: int = 4000) -> np.ndarray:
    """The Fourier series of one cycle's samples cut after ``harmonics``, evaluated on ``points``
    phases (numpy's FFT, independent of the model's and the FMU's own Fourier code)."""
    spectrum = np.fft.rfft(values) / len(values)
    spectrum[harmonics + 1:] = 0.0
    return np.fft.irfft(spectrum[: points // 2 + 1] * points if len(spectrum) > points // 2 else
                        np.pad(spectrum, (0, points // 2 + 1 - len(spectrum))) * points, points)


@pytest.mark.parametrize("overrides", [{}, RELIEF], ids=["unmodified", "relief"])
def test_epsilon_is_the_stiffness_weighted_mean_gap(overrides):
    pair = load_pair("B-1.37", overrides)
    model = build_model(pair)
    res = mesh_stiffness(model, 170.0, points=200)
    w = 170.0 / model.mesh.pinion.base_radius
    epsilon = res.unloaded_transmission_error
    assert np.allclose(w / res.mesh_stiffness + epsilon, res.approach, rtol=0, atol=1e-18)
    # sum k_j g_j / sum k_j from the solution's own pieces: k_j = F_j / (Delta - g_j)
    gaps = np.stack([model.tooth_gap(res.mesh_position - j * model.pitch) for j in res.tooth_offset], axis=-1)
    forces = np.stack(res.load_share, axis=-1) * w
    loaded = forces > 0
    k = np.where(loaded, forces / np.where(loaded, res.approach[:, None] - gaps, 1.0), 0.0)
    weighted = np.sum(k * np.where(loaded, gaps, 0.0), axis=-1) / np.sum(k, axis=-1)
    assert np.allclose(weighted, epsilon, rtol=1e-9, atol=1e-15)
    assert np.ptp(epsilon) > 0.5e-6  # the ETC gaps and the relief give a real excitation
    assert json.loads(json.dumps(res.to_dict()))["unloaded_transmission_error"] == epsilon.tolist()


def test_epsilon_vanishes_without_gaps():
    model = build_model(load_pair("B-1.37"), __import__("model").ModelOptions(etc=False))
    res = mesh_stiffness(model, 170.0)
    # no gap on the theoretical path: epsilon = Delta - W / K_m is rounding alone
    assert np.max(np.abs(res.unloaded_transmission_error)) < 1e-12 * np.max(res.approach)


def _quasi_static(path, harmonics=HARMONICS, steps=4000):
    """DTE over two mesh cycles at f_m = 20 Hz (a quasi-static mesh), 170 N.m."""
    rows = []
    with MeshFMU(path, parameters={"gear_speed": 2 * math.pi * 20.0 / 50, "pinion_torque": 170.0,
                                   "harmonics": harmonics}) as fmu:
        for _ in range(steps):
            fmu.step(2.5e-5)
            rows.append(fmu.get_reals(["dte", "static_transmission_error", "unloaded_transmission_error"]))
    return np.array(rows)


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    folder = tmp_path_factory.mktemp("ute")
    out = {}
    for name, overrides in (("unmodified", {}), ("relief", RELIEF), ("steep relief", STEEP)):
        pair = load_pair("B-1.37", overrides)
        tables = fmu_tables(pair)
        out[name] = {"python": build_fmu(pair, folder / f"{name}.fmu", tables=tables).path, "pair": pair}
        if find_compiler() is not None:
            out[name]["native"] = build_fmu(pair, folder / f"{name}-native.fmu", runtime="native", tables=tables).path
    return out


@pytest.mark.parametrize("name", ["unmodified", "relief", "steep relief"])
def test_quasi_static_dte_reproduces_the_loaded_ste_within_the_fourier_truncation(fmus, name):
    pair = fmus[name]["pair"]
    model = build_model(pair)
    res = mesh_stiffness(model, 170.0, points=400)  # the loaded STE, finely sampled
    tabled = mesh_stiffness(model, 170.0, points=100)  # the FMU's table samples its cycles at P = 100
    w = 170.0 / model.mesh.pinion.base_radius
    # the same quantity cut after the FMU's 8 harmonics: W / K_8 + epsilon_8
    reference = w / truncated(tabled.mesh_stiffness, HARMONICS) + truncated(tabled.unloaded_transmission_error, HARMONICS)
    rows = _quasi_static(fmus[name]["python"])
    dte_pp = np.ptp(rows[:, 0])
    truncation = abs(np.ptp(reference) - res.ste_peak_to_peak)
    assert dte_pp == pytest.approx(np.ptp(reference), rel=0.005)  # measured: 0.07 % and 0.3 %
    assert abs(dte_pp - res.ste_peak_to_peak) <= truncation + 0.01 * res.ste_peak_to_peak
    # the output static_transmission_error is that truncated STE plus the backlash offset
    assert np.ptp(rows[:, 1]) == pytest.approx(np.ptp(reference), rel=1e-3)
    if "native" in fmus[name]:
        assert np.array_equal(_quasi_static(fmus[name]["native"]), rows)


def test_relief_calms_the_fmu_as_it_calms_the_static_transmission_error(fmus):
    """The relief (12 um on both tips from d = 152.5 mm, near its optimum at 170 N.m with the exact
    flank contact) cuts the STE p-p by 5x; the FMU's quasi-static DTE follows (without epsilon a
    relief raised it)."""
    plain, relieved = (np.ptp(_quasi_static(fmus[n]["python"])[:, 0]) for n in ("unmodified", "relief"))
    ste = {n: mesh_stiffness(fmus[n]["pair"], 170.0).ste_peak_to_peak for n in ("unmodified", "relief")}
    assert ste["relief"] < 0.25 * ste["unmodified"]
    assert relieved < 0.3 * plain


def test_linear_mesh_driven_by_a_harmonic_epsilon_matches_its_transfer_function(tmp_path):
    """b = 0, K constant, epsilon = E cos x with x = Omega t: the steady DTE is
    W/K + E |K + i c Omega| / |K - m Omega^2 + i c Omega| cos(Omega t - phi), the phase that of
    (K + i c Omega) / (K - m Omega^2 + i c Omega)."""
    tables = fmu_tables(load_pair("B-1.37"))
    k, amplitude = 3.0e8, 2.0e-6
    for key in ("etc", "no_etc"):
        zeros = np.zeros_like(tables[key]["cos"]).tolist()
        tables[key].update(mean=[k] * len(tables["torque"]), cos=zeros, sin=zeros, ute_mean=[0.0] * len(tables["torque"]),
                           ute_sin=zeros, ute_cos=[[amplitude] + [0.0] * (len(row) - 1) for row in zeros])
    tables.update(model_name="GearMeshSlave", guid=str(uuid.uuid4()))
    (tmp_path / "tables.json").write_text(json.dumps(tables))
    mass, rbp, zeta = tables["equivalent_mass"], tables["base_radius_pinion"], 0.05
    wn = math.sqrt(k / mass)
    for ratio in (0.5, 0.9, 1.3):
        omega = ratio * wn
        slave = GearMeshSlave(instance_name="t", resources=str(tmp_path))
        slave.setup_experiment(0.0)
        slave.enter_initialization_mode()
        slave.half_backlash, slave.damping_ratio, slave.pinion_torque = 0.0, zeta, 150.0
        slave.gear_speed = omega / tables["teeth_gear"]
        slave.exit_initialization_mode()
        c = 2 * zeta * math.sqrt(mass * k)
        step, t, times, q = 2e-6, 0.0, [], []
        for i in range(int(40 / zeta / wn / step)):
            assert slave.do_step(t, step)
            t = (i + 1) * step
            times.append(t)
            q.append(slave._state[1])
        times, q = np.array(times), np.array(q)
        tail = times > times[-1] - 10 * 2 * math.pi / omega
        design = np.column_stack([np.ones(tail.sum()), np.cos(omega * times[tail]), np.sin(omega * times[tail])])
        mean, a, b = np.linalg.lstsq(design, q[tail], rcond=None)[0]
        transfer = (k + 1j * c * omega) / (k - mass * omega ** 2 + 1j * c * omega)
        assert mean == pytest.approx(150.0 / rbp / k, rel=1e-6)
        assert math.hypot(a, b) == pytest.approx(amplitude * abs(transfer), rel=2e-4)
        assert math.atan2(-b, a) == pytest.approx(np.angle(transfer), abs=2e-4)  # q = |Q| cos(Omega t + arg)


def test_the_fmus_quasi_static_ste_has_the_peak_to_peak_of_the_truncated_series(tmp_path):
    """What `gear-fmu stiffness` now prints beside the STE's peak-to-peak: the FMU at its default 4
    harmonics, its mesh phase turned slowly through one cycle, gives the truncated series'
    peak-to-peak (model.mesh.truncated_transmission_error), not the full waveform's. Checked on a
    relieved pair, where the two differ by several per cent, through the FMU's own tables and kernel."""
    import math

    from gear_fmu.export.build import build_fmu
    from gear_fmu.systems.host import MeshFMU
    from model import build_model, load_pair, mesh_stiffness

    overrides = {"tip_relief": 20e-6, "tip_relief_start_diameter": 0.153}
    pair = load_pair("B-1.75", overrides)
    result = mesh_stiffness(build_model(pair), torque=170.0, points=100, harmonics=4)
    full, truncated = result.ste_peak_to_peak, result.ste_peak_to_peak_truncated
    assert abs(truncated - full) > 0.05 * full  # the two differ: the check can tell them apart
    fmu = build_fmu(pair, tmp_path / "relieved.fmu", torque_range=(150.0, 190.0), torques=3).path
    teeth = pair.gear.teeth
    speed = 2 * math.pi / 0.04 / teeth  # one mesh cycle in 0.04 s: quasi-static
    with MeshFMU(fmu, parameters={"pinion_torque": 170.0, "gear_speed": speed, "half_backlash": 0.0}) as mesh:
        ste = []
        for _ in range(400):
            mesh.step(1e-4)
            ste.append(mesh.get("static_transmission_error"))
    assert max(ste) - min(ste) == pytest.approx(truncated, rel=0.01)
    # and the truncation's limit is the waveform: at N = 49 of P = 100 positions within 2 %
    dense = mesh_stiffness(build_model(pair), torque=170.0, points=100, harmonics=49)
    assert dense.ste_peak_to_peak_truncated == pytest.approx(full, rel=0.02)
