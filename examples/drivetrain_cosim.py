"""A motor - gear mesh - load drivetrain co-simulated from FMUs, under libcosimpy or fmpy, with an
energy audit over a transient and the system's mesh mode.

    python examples/drivetrain_cosim.py [--master libcosim|fmpy|fmpy-ramp|fmpy-iterate|me|both] [--mass-model paper|pinion] [--pair PAIR]
                                        [--runtime python|native] [--step 1e-5] [--json] [--plot FILE.png]

Three FMUs make up the machine:

* ``motor`` (gear_fmu/companions/motor.py, PythonFMU): T_m = T_stall (1 - w_p / w_0), T_stall = 200 N.m,
  w_0 = 400 rad/s, a torque-only model whose rotor inertia (0.001 kg.m2) the mesh FMU adds to the
  pinion (``extra_pinion_inertia``);
* ``mesh``, the 2:1 reducer, built-in pair ``reducer-25-50`` (our FMU, either runtime);
* ``load`` (gear_fmu/companions/load.py, PythonFMU): J w_g' = T_g - c w_g - T_c with J = 0.05 kg.m2
  (gear body and driven machine), c = 0.5 N.m.s, T_c = 100 N.m stepping to 150 N.m at 0.15 s.

Connections: motor.torque -> mesh.pinion_torque, mesh.pinion_speed -> motor.speed,
mesh.gear_torque -> load.torque, load.speed -> mesh.gear_speed, fixed-step Jacobi under both masters.

The run is a transient: a start-up from rest and the load step. Steady states (closed form of
2 T_stall (1 - 2 w_g / w_0) = c w_g + T_c): w_g = 120 rad/s before the step, 100 rad/s after it
(T_m w_p = 100 N.m x 200 rad/s = 20 kW).

Energy audit over the whole run, each term from the FMU that owns it:
motor work (the mesh's ``input_work``, int T_m w_p dt) = load work (the load's int (c w^2 + T_c w) dt)
+ mesh dissipation (``mesh_dissipated_energy``) + kinetic change (pinion with rotor, and load)
+ potential change (``mesh_potential_energy``); ``balance_error`` is the remainder over the motor
work. It closes with ``--mass-model pinion`` (the FMU holds the pinion, the load the gear); with
``paper`` the gear inertia sits in m_e and in the load, the pinion's in neither rigid motion, and
it does not.

The system itself is ``gear_fmu.systems.library.drivetrain_system`` (``gear-fmu ssp drivetrain`` writes it
as an SSP archive).

Mesh mode: a ring-down at standstill (balanced torques, the DTE released from half its static
deflection, the mesh phase where K_m = K0) gives the simulated frequency; the two-inertia lumped
model with K0, f = sqrt(K0 (R_bp^2 / J_p + R_bg^2 / J_L)) / 2 pi, the predicted one.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))  # run from a checkout without installing

from gear_fmu.systems.system import System, libcosim_available, run_master  # noqa: E402
from gear_fmu.systems.library import LOAD, MASS_MODELS, MOTOR, ROTOR_INERTIA, drivetrain_fmus  # noqa: E402
from gear_fmu.systems.library import drivetrain_system as drivetrain  # noqa: E402

STOP_TIME = 0.35
STEP = 1e-5
STEADY = {"before": (0.13, 0.15), "after": (0.32, 0.35)}


def closed_form_gear_speed(load_torque: float, ratio: float = 2.0) -> float:
    """The steady gear speed w_g [rad/s] through a mesh of ratio r = z_g / z_p = R_bg / R_bp.

    At steady speed the pinion turns at w_p = r w_g, the motor gives T_m = T_stall (1 - w_p / w_0)
    and the gear passes r T_m to the load, which takes c w_g + T_c:
    r T_stall (1 - r w_g / w_0) = c w_g + T_c, so w_g = (r T_stall - T_c) / (c + r^2 T_stall / w_0).
    """
    stall, no_load = MOTOR["stall_torque"], MOTOR["no_load_speed"]
    return (ratio * stall - load_torque) / (LOAD["viscous"] + ratio**2 * stall / no_load)


def mesh_ratio(paths: dict[str, Path]) -> float:
    """r = z_g / z_p of the mesh FMU (its tables)."""
    from gear_fmu.fmu_info import tables_from_fmu

    tables = tables_from_fmu(paths["mesh"])
    return tables["teeth_gear"] / tables["teeth_pinion"]


def build_fmus(folder: Path | None = None, runtime: str = "python", pair=None) -> dict[str, Path]:
    """The three FMUs (companions built into ``folder``, by default the cache); ``pair`` (a built-in
    name or a pair file) is the mesh, reducer-25-50 by default."""
    return drivetrain_fmus(runtime, folder, pair=pair)


RECORD = {
    "motor": ["torque"],
    "mesh": ["pinion_speed", "gear_torque", "dte", "dte_rate", "mesh_force", "input_work", "output_work",
             "mesh_dissipated_energy", "mesh_potential_energy", "pinion_kinetic_energy", "mesh_damping"],
    "load": ["speed", "work", "input_work", "kinetic_energy"],
}


def simulate(system: System, master: str, stop_time: float = STOP_TIME, step: float = STEP, record=RECORD):
    """The series of one master (``gear_fmu.systems.system.run_master``)."""
    return run_master(master, system, stop_time, step, record)


def energy_audit(s: dict[str, np.ndarray], start: int = 1) -> dict:
    """The energy terms [J] from the communication point ``start`` to the end, and the balance error
    (the remainder over the motor work). ``start`` = 1 (t = one step) because libcosim observes
    nothing at t = 0."""
    d = {k: float(v[-1] - v[start]) for k, v in s.items() if k != "time"}
    motor, load, dissipation = d["mesh.input_work"], d["load.work"], d["mesh.mesh_dissipated_energy"]
    kinetic = d["mesh.pinion_kinetic_energy"] + d["load.kinetic_energy"]
    potential = d["mesh.mesh_potential_energy"]
    remainder = motor - load - dissipation - kinetic - potential
    # c <q'^2> from the recorded DTE rate (trapezoid over the communication points)
    rate, c, t = s["mesh.dte_rate"][start:], s["mesh.mesh_damping"][start:], s["time"][start:]
    sampled = float(np.trapezoid(c * rate**2, t))
    return {
        "motor_work": motor,
        "load_work": load,
        "mesh_dissipation": dissipation,
        "kinetic_change": kinetic,
        "potential_change": potential,
        "balance_error": remainder / motor,
        "interface_work": d["mesh.output_work"] - d["load.input_work"],
        "sampled_dissipation": sampled,
    }


def steady(s: dict[str, np.ndarray], window: tuple[float, float]) -> dict:
    m = (s["time"] >= window[0]) & (s["time"] <= window[1])
    wp, wg = s["mesh.pinion_speed"][m], s["load.speed"][m]
    return {"pinion_speed": float(np.mean(wp)), "gear_speed": float(np.mean(wg)),
            "speed_ratio": float(np.mean(wp) / np.mean(wg)),
            "motor_power": float(np.mean(s["motor.torque"][m] * wp)),
            "gear_torque": float(np.mean(s["mesh.gear_torque"][m])),
            "dte_mean": float(np.mean(s["mesh.dte"][m]))}


def ring_frequency(time: np.ndarray, q: np.ndarray) -> float:
    """Mean frequency [Hz] of a decaying oscillation from its upward crossings of the final mean."""
    level = np.mean(q[len(q) // 2:])
    d = q - level
    up = np.nonzero((d[:-1] < 0) & (d[1:] >= 0))[0]
    times = time[up] - d[up] * (time[up + 1] - time[up]) / (d[up + 1] - d[up])
    return float((len(times) - 1) / (times[-1] - times[0]))


def mesh_mode(paths: dict[str, Path], master: str, mass_model: str, step: float = STEP,
              load_inertia: float = LOAD["inertia"], duration: float = 0.006) -> dict:
    """Ring-down at standstill: simulated mesh-mode frequency and the two-inertia prediction [Hz]."""
    from gear_fmu.fmu_info import mean_stiffness_phase, tables_from_fmu

    tables = tables_from_fmu(paths["mesh"])
    torque = MOTOR["stall_torque"]  # the motor at rest
    rbp, rbg = tables["base_radius_pinion"], tables["base_radius_gear"]
    k0, x0 = mean_stiffness_phase(paths["mesh"], torque)
    static = tables["half_backlash"] + torque / rbp / k0
    system = drivetrain(paths, mass_model,
                        mesh={"static_start": False, "initial_dte": tables["half_backlash"] + 0.5 * (static - tables["half_backlash"]),
                              "initial_mesh_phase": x0},
                        load={"inertia": load_inertia, "viscous": 0.0, "load_torque": torque * rbg / rbp,
                              "load_step_torque": torque * rbg / rbp})
    s = simulate(system, master, duration, step, {"mesh": ["dte"]})
    jp = tables["pinion_inertia"] + ROTOR_INERTIA
    lumped = math.sqrt(k0 * (rbp**2 / jp + rbg**2 / load_inertia)) / (2 * math.pi)
    return {"simulated": ring_frequency(s["time"], s["mesh.dte"]), "lumped": lumped}


def run(paths: dict[str, Path], master: str, mass_model: str, step: float = STEP, stop_time: float = STOP_TIME,
        mesh=None) -> tuple[dict, dict]:
    """The transient (series) and its summary: steady states, energy audit, mesh mode."""
    series = simulate(drivetrain(paths, mass_model, mesh=mesh), master, stop_time, step)
    mode = mesh_mode(paths, master, mass_model, step)
    ratio = mesh_ratio(paths)
    summary = {
        "master": master,
        "mass_model": mass_model,
        "step": step,
        "expected_speed_ratio": ratio,
        **{f"{phase}_step": steady(series, window) for phase, window in STEADY.items() if stop_time >= window[1]},
        "closed_form_gear_speed": {"before": closed_form_gear_speed(LOAD["load_torque"], ratio),
                                   "after": closed_form_gear_speed(LOAD["load_step_torque"], ratio)},
        "energy": energy_audit(series),
        "mesh_mode_frequency": mode["simulated"],
        "lumped_mode_frequency": mode["lumped"],
        "stop_time": float(series["time"][-1]),
    }
    return series, summary


def plot(series_by_master: dict[str, dict], path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from model.plots import save

    fig, axes = plt.subplots(4, 1, figsize=(8, 10), sharex=True)
    for k, (label, s) in enumerate(series_by_master.items()):
        style = "-" if k == 0 else "--"
        t = s["time"] * 1e3
        axes[0].plot(t, s["mesh.pinion_speed"], style, label=f"pinion speed ({label})")
        axes[0].plot(t, s["load.speed"], style, label=f"gear speed ({label})")
        axes[1].plot(t, s["motor.torque"], style, label=f"motor torque ({label})")
        axes[1].plot(t, s["mesh.gear_torque"], style, lw=0.6, label=f"gear torque ({label})")
        axes[2].plot(t, s["mesh.dte"] * 1e6, style, lw=0.6, label=f"DTE ({label})")
        axes[3].plot(t, s["mesh.input_work"] / 1e3, style, label=f"motor work ({label})")
        axes[3].plot(t, (s["load.work"] + s["load.kinetic_energy"] + s["mesh.pinion_kinetic_energy"]) / 1e3, style,
                     lw=0.8, label=f"load work + kinetic energy ({label})")
    axes[0].set_ylabel("speed [rad/s]")
    axes[1].set_ylabel("torque [N.m]")
    axes[2].set_ylabel("DTE q [µm]")
    axes[3].set_ylabel("energy [kJ]")
    axes[3].set_xlabel("time [ms]")
    for ax in axes:
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    axes[0].set_title("Motor - gear mesh - load: start-up and a load step at 150 ms")
    return save(fig, path)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--master", choices=["libcosim", "fmpy", "fmpy-ramp", "fmpy-iterate", "me", "both"],
                    default="libcosim",
                    help="libcosim or fmpy (inputs held over each step), fmpy-ramp (fmpy with input derivatives), "
                         "fmpy-iterate (each step repeated until its input parabolas are consistent), "
                         "me (Model Exchange: one ODE, no step), both (libcosim and fmpy); "
                         "fmpy-ramp, fmpy-iterate and me need --runtime native")
    ap.add_argument("--mass-model", choices=list(MASS_MODELS), default="pinion",
                    help="the mesh FMU's mass model (default pinion: the FMU holds the pinion, the load the gear)")
    ap.add_argument("--runtime", choices=["python", "native"], default="python", help="runtime of the mesh FMU")
    ap.add_argument("--pair", default=None,
                    help="the mesh: a built-in pair or a TOML file (default reducer-25-50); its table covers 1.25 "
                         "times the motor's stall torque")
    ap.add_argument("--step", type=float, default=STEP, help=f"communication step [s] (default {STEP:g})")
    ap.add_argument("--stop-time", type=float, default=STOP_TIME,
                    help=f"end of the transient [s] (default {STOP_TIME:g}; the steady states need all of it)")
    ap.add_argument("--json", action="store_true", help="print the summary as JSON")
    ap.add_argument("--plot", metavar="FILE.png", help="plot speeds, torques, DTE and energies")
    ap.add_argument("--out", default=None, help="folder for the companion FMUs (default: the gear-fmu cache)")
    args = ap.parse_args(argv)
    if not (math.isfinite(args.step) and 0 < args.step <= 1e-3):
        ap.error(f"--step must be in (0, 1e-3] s (got {args.step:g})")
    if not (math.isfinite(args.stop_time) and 10 * args.step <= args.stop_time <= 10.0):
        ap.error(f"--stop-time must be in [10 steps, 10 s] (got {args.stop_time:g})")
    if args.master in ("me", "fmpy-ramp", "fmpy-iterate") and args.runtime != "native":
        ap.error(f"--master {args.master} needs --runtime native (the PythonFMU runtime offers co-simulation only, "
                 "without input derivatives)")
    paths = build_fmus(Path(args.out) if args.out else None, args.runtime, args.pair)
    masters = ["libcosim", "fmpy"] if args.master == "both" else [args.master]
    if "libcosim" in masters and not libcosim_available():
        print("drivetrain: libcosimpy is not installed (pip install '.[cosim]'); running the fmpy master instead",
              file=sys.stderr)
        masters = ["fmpy"]
    try:
        results = {m: run(paths, m, args.mass_model, args.step, args.stop_time) for m in masters}
    except Exception as exc:  # a diverged or unconverged coupling: one line, no traceback
        print(f"drivetrain: the run failed: {exc}", file=sys.stderr)
        return 1
    summaries = [results[m][1] for m in masters]
    if args.plot:
        plot({m: results[m][0] for m in masters}, Path(args.plot))
    if args.json:
        print(json.dumps(summaries[0] if len(summaries) == 1 else summaries))
    else:
        for s in summaries:
            e = s["energy"]
            speeds = ""
            if "after_step" in s:
                speeds = (f"gear speed {s['before_step']['gear_speed']:.2f} / {s['after_step']['gear_speed']:.2f} rad/s "
                          "before / after the load step (closed form 120 / 100); ")
            print(f"{s['master']:9s} ({s['mass_model']} mass model): {speeds}motor work {e['motor_work']:.1f} J = load {e['load_work']:.1f} + mesh loss {e['mesh_dissipation']:.3f} "
                  f"+ kinetic {e['kinetic_change']:.2f} + potential {e['potential_change']:.4f} J, "
                  f"balance error {e['balance_error']:.2e}; mesh mode {s['mesh_mode_frequency']:.0f} Hz "
                  f"(two-inertia model {s['lumped_mode_frequency']:.0f} Hz)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
