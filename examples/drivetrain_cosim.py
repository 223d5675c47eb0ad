"""A motor - gear mesh - load drivetrain co-simulated from FMUs, under libcosimpy or fmpy.

    python examples/drivetrain_cosim.py [--master libcosim|fmpy] [--runtime python|native] [--json] [--plot FILE.png]

Three FMUs make up the machine:

* ``Motor`` (examples/companions/motor.py, PythonFMU): T_m = T_stall (1 - w_p / w_0), T_stall = 200 N.m,
  w_0 = 400 rad/s;
* the gear mesh of the 2:1 reducer ``examples/pairs/reducer-25-50.toml`` (our FMU, with either
  runtime: the PythonFMU slave or the native C one, which give the same trajectory);
* ``Load`` (examples/companions/load.py, PythonFMU): J w_g' = T_g - c w_g - T_c, J = 0.05 kg.m2, c = 0.5 N.m.s, T_c = 100 N.m.

Connections: motor.torque -> mesh.pinion_torque, mesh.pinion_speed -> motor.speed,
mesh.gear_torque -> load.torque, load.speed -> mesh.gear_speed. Both masters use the same fixed-step
Jacobi scheme (every FMU steps with the inputs of the previous communication point).

At steady state the speed ratio is z_g / z_p = 2, and the closed form of the coupled steady state,
2 T_stall (1 - 2 w_g / w_0) = c w_g + T_c, gives w_g = 120 rad/s, w_p = 240 rad/s and T_m = 80 N.m
(19.2 kW). (A power balance of these ports is no test: the mesh's mean power loss is zero in any
periodic steady state whatever its damping, and the load's balance is an identity of the load FMU.)
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
COMPANIONS = HERE / "companions"
PAIR_FILE = HERE / "pairs" / "reducer-25-50.toml"

MOTOR = {"stall_torque": 200.0, "no_load_speed": 400.0}
LOAD = {"inertia": 0.05, "viscous": 0.5, "load_torque": 100.0, "initial_speed": 0.0}
STOP_TIME = 0.2
STEP = 5e-5
STEADY_FROM = 0.15
# The closed-form steady state: 2 T_stall (1 - 2 w_g / w_0) = c w_g + T_c.
CLOSED_FORM_GEAR_SPEED = (2 * MOTOR["stall_torque"] - LOAD["load_torque"]) / (
    LOAD["viscous"] + 4 * MOTOR["stall_torque"] / MOTOR["no_load_speed"])  # 120 rad/s
CLOSED_FORM_MOTOR_POWER = MOTOR["stall_torque"] * (1 - 2 * CLOSED_FORM_GEAR_SPEED / MOTOR["no_load_speed"]) * \
    2 * CLOSED_FORM_GEAR_SPEED  # 80 N.m x 240 rad/s = 19.2 kW


def build_fmus(folder: Path, runtime: str = "python") -> dict[str, Path]:
    """Build (or reuse) the three FMUs in ``folder``; ``runtime`` is the mesh FMU's."""
    import hashlib

    from pythonfmu.builder import FmuBuilder

    from gear_fmu.cache import cached_fmu
    from model import load_pair

    folder.mkdir(parents=True, exist_ok=True)
    paths = {"mesh": cached_fmu(load_pair(PAIR_FILE), runtime=runtime)}
    for name in ("motor", "load"):
        source = COMPANIONS / f"{name}.py"
        digest = hashlib.sha256(source.read_bytes()).hexdigest()[:12]
        target = folder / f"{name}-{digest}.fmu"
        if not target.is_file():
            built = FmuBuilder.build_FMU(source, dest=folder)
            built.replace(target)
        paths[name] = target
    return paths


SIGNALS = ("time", "motor_torque", "pinion_speed", "gear_torque", "gear_speed", "dte", "dte_rate", "mesh_force")


def run_fmpy(paths: dict[str, Path], stop_time: float = STOP_TIME, step: float = STEP) -> dict[str, np.ndarray]:
    """Fixed-step Jacobi co-simulation with fmpy as the master."""
    from gear_fmu.host import MeshFMU

    motor = MeshFMU(paths["motor"], "motor", parameters=MOTOR)
    load = MeshFMU(paths["load"], "load", parameters=LOAD)
    mesh = MeshFMU(paths["mesh"], "mesh", parameters={"pinion_torque": motor.get("torque"), "gear_speed": load.get("speed")})
    rows = []
    try:
        for i in range(int(round(stop_time / step)) + 1):
            out_m = motor.get("torque")
            out_l = load.get("speed")
            ws, tg, q, v, f = mesh.get_reals(["pinion_speed", "gear_torque", "dte", "dte_rate", "mesh_force"])
            rows.append((i * step, out_m, ws, tg, out_l, q, v, f))
            if i * step >= stop_time - 1e-12:
                break
            motor.set("speed", ws)
            mesh.set("pinion_torque", out_m)
            mesh.set("gear_speed", out_l)
            load.set("torque", tg)
            for fmu in (motor, mesh, load):
                fmu.step(step)
    finally:
        for fmu in (motor, mesh, load):
            fmu.close()
    data = np.array(rows)
    return {name: data[:, k] for k, name in enumerate(SIGNALS)}


def libcosim_available() -> bool:
    """True when libcosimpy imports (it is the optional 'cosim' extra: pip install '.[cosim]')."""
    try:
        import libcosimpy.CosimExecution  # noqa: F401
    except (ImportError, OSError):
        return False
    return True


@contextlib.contextmanager
def _c_stdout_to_stderr():
    """Send what C libraries write to file descriptor 1 to stderr, so stdout keeps only our output."""
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)
    try:
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def run_libcosim(paths: dict[str, Path], stop_time: float = STOP_TIME, step: float = STEP) -> dict[str, np.ndarray]:
    """The same system under libcosimpy (the Open Simulation Platform's libcosim); its log goes to
    stderr at warning level."""
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.WARNING)
    with _c_stdout_to_stderr():
        return _run_libcosim(paths, stop_time, step)


def _run_libcosim(paths: dict[str, Path], stop_time: float, step: float) -> dict[str, np.ndarray]:
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    step_ns = int(round(step * 1e9))
    ex = CosimExecution.from_step_size(step_ns)
    idx = {name: ex.add_local_slave(CosimLocalSlave(fmu_path=str(path), instance_name=name)) for name, path in paths.items()}
    refs = {name: {v.name.decode(): v.reference for v in ex.slave_variables(i)} for name, i in idx.items()}
    for key, value in MOTOR.items():
        ex.real_initial_value(idx["motor"], refs["motor"][key], value)
    for key, value in LOAD.items():
        ex.real_initial_value(idx["load"], refs["load"][key], value)
    connect = [("motor", "torque", "mesh", "pinion_torque"), ("mesh", "pinion_speed", "motor", "speed"),
               ("mesh", "gear_torque", "load", "torque"), ("load", "speed", "mesh", "gear_speed")]
    for src, out, dst, inp in connect:
        ex.connect_real_variables(idx[src], refs[src][out], idx[dst], refs[dst][inp])
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer)
    mesh_refs = [refs["mesh"][n] for n in ("pinion_speed", "gear_torque", "dte", "dte_rate", "mesh_force")]
    rows = []
    steps = int(round(stop_time / step))
    for i in range(steps + 1):
        if i:
            ex.step(1)
        (tm,) = observer.last_real_values(idx["motor"], [refs["motor"]["torque"]])
        (wl,) = observer.last_real_values(idx["load"], [refs["load"]["speed"]])
        ws, tg, q, v, f = observer.last_real_values(idx["mesh"], mesh_refs)
        rows.append((i * step, tm, ws, tg, wl, q, v, f))
    data = np.array(rows)
    return {name: data[:, k] for k, name in enumerate(SIGNALS)}


def summarize(series: dict[str, np.ndarray], master: str, teeth=(25, 50), steady_from: float = STEADY_FROM) -> dict:
    """Means over the steady state and the power balance."""
    s = series["time"] >= steady_from
    wp, wg = series["pinion_speed"][s], series["gear_speed"][s]
    tm, tg = series["motor_torque"][s], series["gear_torque"][s]
    motor_power = float(np.mean(tm * wp))
    load_power = float(np.mean(LOAD["viscous"] * wg**2 + LOAD["load_torque"] * wg))
    return {
        "master": master,
        "speed_ratio": float(np.mean(wp) / np.mean(wg)),
        "expected_speed_ratio": teeth[1] / teeth[0],
        "motor_power": motor_power,
        "load_power": load_power,
        "closed_form_gear_speed": CLOSED_FORM_GEAR_SPEED,
        "closed_form_motor_power": CLOSED_FORM_MOTOR_POWER,
        "pinion_speed": float(np.mean(wp)),
        "gear_speed": float(np.mean(wg)),
        "motor_torque": float(np.mean(tm)),
        "gear_torque": float(np.mean(tg)),
        "dte_mean": float(np.mean(series["dte"][s])),
        "dte_peak_to_peak": float(np.ptp(series["dte"][s])),
        "steady_state_from": steady_from,
        "stop_time": float(series["time"][-1]),
    }


def plot(series_by_master: dict[str, dict], path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from model.plots import save

    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for k, (master, s) in enumerate(series_by_master.items()):
        style = "-" if k == 0 else "--"
        t = s["time"] * 1e3
        axes[0].plot(t, s["pinion_speed"], style, label=f"pinion speed ({master})")
        axes[0].plot(t, s["gear_speed"], style, label=f"gear speed ({master})")
        axes[1].plot(t, s["motor_torque"], style, label=f"motor torque ({master})")
        axes[1].plot(t, s["gear_torque"], style, lw=0.6, label=f"gear torque ({master})")
        axes[2].plot(t, s["dte"] * 1e6, style, lw=0.6, label=f"DTE ({master})")
    axes[0].set_ylabel("speed [rad/s]")
    axes[1].set_ylabel("torque [N.m]")
    axes[2].set_ylabel("DTE q [um]")
    axes[2].set_xlabel("time [ms]")
    for ax in axes:
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    axes[0].set_title("Motor - 2:1 gear mesh (z 25/50) - load, co-simulated from three FMUs")
    return save(fig, path)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--master", choices=["libcosim", "fmpy", "both"], default="libcosim")
    ap.add_argument("--json", action="store_true", help="print the steady-state summary as JSON")
    ap.add_argument("--plot", metavar="FILE.png", help="plot speeds, torques and DTE")
    ap.add_argument("--runtime", choices=["python", "native"], default="python", help="runtime of the mesh FMU")
    ap.add_argument("--out", default="out/drivetrain", help="folder for the companion FMUs")
    args = ap.parse_args(argv)
    paths = build_fmus(Path(args.out), args.runtime)
    masters = ["libcosim", "fmpy"] if args.master == "both" else [args.master]
    if "libcosim" in masters and not libcosim_available():
        print("drivetrain: libcosimpy is not installed (pip install '.[cosim]'); running the fmpy master instead",
              file=sys.stderr)
        masters = ["fmpy"]
    series = {m: (run_libcosim if m == "libcosim" else run_fmpy)(paths) for m in masters}
    summaries = [summarize(series[m], m) for m in masters]
    if args.plot:
        plot(series, Path(args.plot))
    if args.json:
        print(json.dumps(summaries[0] if len(summaries) == 1 else summaries))
    else:
        for s in summaries:
            print(f"{s['master']:9s} speed ratio {s['speed_ratio']:.5f} (z_g/z_p = {s['expected_speed_ratio']:g}); "
                  f"gear speed {s['gear_speed']:.2f} rad/s (closed form {s['closed_form_gear_speed']:g}); "
                  f"motor power {s['motor_power']:.1f} W (closed form {s['closed_form_motor_power']:.0f} W)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
