"""The gear mesh as a compliant coupling between two shaft models, against the one-ODE reference.

    python examples/coupling_drivetrain.py [--master fmpy-iterate|fmpy-ramp|fmpy|libcosim|me] [--runtime native|python]
                                           [--pair PAIR] [--step 1e-5] [--stop-time 0.05] [--json] [--plot FILE.png]

The mesh FMU in the coupling layout (``gear-fmu build PAIR --ports coupling``) takes both shaft
speeds and returns both mesh torques; the inertias belong to the shaft models, as in Modelica,
Simulink or a co-simulation of shafts. Here both shafts are the load companion,
J w' = T - c w - T_c (``gear_fmu.systems.library.coupled_drivetrain``):

* pinion shaft: J_p = pinion body + motor rotor, c = 0, T_c = -100 N.m (a constant drive);
* gear shaft: J = 0.05 kg.m2 (gear body and machine), c = 0.5 N.m.s, T_c = 150 N.m;
* mesh: built-in pair reducer-25-50 (2:1), its table read at the drive torque.

Connections: pinion.speed -> mesh.pinion_speed, load.speed -> mesh.gear_speed,
mesh.pinion_torque -> pinion.torque, mesh.gear_torque -> load.torque. From rest, with the teeth
deflected under the drive torque, the machine runs up toward w_g = (r T_drive - T_c) / c = 100 rad/s.

The reference is the same machine as one ODE in (q, theta_g, w_p, w_g),

    q' = R_bp w_p - R_bg w_g,  theta_g' = w_g,  J_p w_p' = T_drive - R_bp F,  J_g w_g' = R_bg F - c w_g - T_c,

with F = K_m(x) N(q - epsilon(x)) + c_m (q' - epsilon'(x) z_g w_g) from the mesh FMU's own tables,
written here again in numpy and integrated by DOP853 (:func:`reference`): what the co-simulation
must converge to. The mesh mode (a few kHz) runs across the FMUs, so the coupling matters:

* ``fmpy-iterate`` (default): each step repeated from the saved FMU states until the speeds the
  mesh ran with are the ones the shafts return (native FMUs): on the reference at 1e-5 s;
* ``fmpy-ramp``: the speeds ramp over a step, extrapolated (native FMUs take input derivatives);
* ``fmpy`` and ``libcosim``: the speeds held over a step, first order in the step (1e-6 s or less);
* ``me``: every FMU in Model Exchange (native), the whole machine integrated as one ODE.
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

from gear_fmu.systems.library import COUPLED, LOAD, coupled_drivetrain  # noqa: E402
from gear_fmu.systems.system import run_master  # noqa: E402

RECORD = {
    "pinion": ["speed"],
    "load": ["speed"],
    "mesh": ["dte", "gear_torque", "pinion_torque", "mesh_force", "mesh_phase", "gear_angle"],
}


def _blend(tables: dict, torque: float) -> np.ndarray:
    """K0, K_n cos, K_n sin, e_0, e_n cos, e_n sin of the ETC table at |T| (linear in the grid)."""
    etc = tables["etc"]
    rows = np.column_stack(
        [etc["mean"], etc["cos"], etc["sin"], etc["ute_mean"], etc["ute_cos"], etc["ute_sin"]]
    ).astype(float)
    grid = np.asarray(tables["torque"], dtype=float)
    return np.array([np.interp(abs(torque), grid, rows[:, j]) for j in range(rows.shape[1])])


def reference(system, tables: dict, stop_time: float, times: np.ndarray, harmonics: int = 4) -> dict[str, np.ndarray]:
    """The coupled drivetrain as one ODE (see the module docstring), integrated by DOP853 to
    rtol 1e-10; the speeds, the DTE and the gear torque at ``times`` [s]."""
    from scipy.integrate import solve_ivp

    pinion, load, mesh = (system.component(n).parameters for n in ("pinion", "load", "mesh"))
    hmax = int(tables["harmonics"])
    coef = _blend(tables, mesh["load_torque"])
    n = np.arange(1, harmonics + 1)
    k0, ka, kb = coef[0], coef[1 : harmonics + 1], coef[hmax + 1 : hmax + 1 + harmonics]
    e0, ea, eb = coef[2 * hmax + 1], coef[2 * hmax + 2 : 2 * hmax + 2 + harmonics], coef[3 * hmax + 2 :][:harmonics]
    rp, rg, zg = tables["base_radius_pinion"], tables["base_radius_gear"], tables["teeth_gear"]
    b = tables["half_backlash"]
    c_mesh = 2.0 * tables["damping_ratio"] * math.sqrt(tables["equivalent_mass"] * k0)
    drive = -pinion["load_torque"]

    def series(x):
        c, s = np.cos(n * x), np.sin(n * x)
        return k0 + ka @ c + kb @ s, e0 + ea @ c + eb @ s, n @ (eb * c - ea * s)

    def force(q, theta, wp, wg):
        k, e, de = series(zg * theta)
        u = q - e
        elastic = u - b if u > b else (u + b if u < -b else 0.0)
        return k * elastic + c_mesh * ((rp * wp - rg * wg) - de * zg * wg)

    def rhs(t, y):
        q, theta, wp, wg = y
        f = force(q, theta, wp, wg)
        return [
            rp * wp - rg * wg,
            wg,
            (drive - rp * f) / pinion["inertia"],
            (rg * f - load["viscous"] * wg - load["load_torque"]) / load["inertia"],
        ]

    k, e, _ = series(0.0)
    w = drive / rp
    y0 = [e + math.copysign(b, w) + w / k, 0.0, 0.0, 0.0]
    sol = solve_ivp(rhs, (0.0, stop_time), y0, method="DOP853", rtol=1e-10, atol=1e-13, t_eval=times, max_step=2e-5)
    if not sol.success:
        raise RuntimeError(f"the reference integration failed: {sol.message}")
    q, theta, wp, wg = sol.y
    return {
        "pinion.speed": wp,
        "load.speed": wg,
        "mesh.dte": q,
        "mesh.gear_torque": rg * np.array([force(*row) for row in sol.y.T]),
    }


def compare(series: dict, ref: dict) -> dict[str, float]:
    """The largest difference of each compared series, over the reference's range of it."""
    out = {}
    for key, expected in ref.items():
        span = float(np.ptp(expected)) or 1.0
        out[key] = float(np.max(np.abs(series[key] - expected)) / span)
    return out


def run(master: str, runtime: str, pair: str, step: float, stop_time: float) -> dict:
    system, tables = coupled_drivetrain(runtime, pair)
    series = run_master(master, system, stop_time, step, RECORD)
    ref = reference(system, tables, stop_time, series["time"])
    ratio = tables["teeth_gear"] / tables["teeth_pinion"]
    steady = (ratio * COUPLED["drive_torque"] - COUPLED["load_torque"]) / LOAD["viscous"]
    angle = series["mesh.gear_angle"]
    phase = np.mod(tables["teeth_gear"] * angle, 2 * math.pi)
    return {
        "series": series,
        "reference": ref,
        "errors": compare(series, ref),
        "steady_gear_speed": steady,
        "mesh_cycles": float(tables["teeth_gear"] * angle[-1] / (2 * math.pi)),
        "phase_error": float(np.max(np.abs(np.angle(np.exp(1j * (phase - series["mesh.mesh_phase"])))))),
    }


def plot(result: dict, path: Path) -> None:
    import matplotlib.pyplot as plt

    series, ref = result["series"], result["reference"]
    t = series["time"] * 1e3
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    ax1.plot(t, series["load.speed"], label="gear shaft, co-simulation")
    ax1.plot(t, ref["load.speed"], "--", label="gear shaft, one-ODE reference")
    ax1.plot(t, series["pinion.speed"] / 2, label="pinion shaft / 2, co-simulation")
    ax1.set_ylabel("speed [rad/s]")
    ax1.legend(loc="lower right")
    ax2.plot(t, series["mesh.dte"] * 1e6, label="co-simulation")
    ax2.plot(t, ref["mesh.dte"] * 1e6, "--", label="one-ODE reference")
    ax2.set_ylabel("DTE [µm]")
    ax2.set_xlabel("time [ms]")
    ax2.legend(loc="center left", bbox_to_anchor=(0.12, 0.6))  # between the start and the first peak
    fig.suptitle("Mesh FMU as a coupling between two shaft models")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--master", choices=["fmpy-iterate", "fmpy-ramp", "fmpy", "libcosim", "me"], default="fmpy-iterate"
    )
    parser.add_argument("--runtime", choices=["python", "native"], default="native")
    parser.add_argument(
        "--pair", default="reducer-25-50", help="a built-in pair or a TOML file (default reducer-25-50)"
    )
    parser.add_argument("--step", type=float, default=COUPLED["step"], help="communication step [s] (default 1e-5)")
    parser.add_argument("--stop-time", type=float, default=COUPLED["stop_time"], help="[s] (default 0.05)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--plot", metavar="FILE.png", help="speeds and DTE against the reference")
    args = parser.parse_args(argv)
    if args.master in ("me", "fmpy-iterate", "fmpy-ramp") and args.runtime != "native":
        parser.error(
            f"--master {args.master} needs --runtime native (the PythonFMU runtime has no Model Exchange, "
            "FMU states or input derivatives in this layout)"
        )
    result = run(args.master, args.runtime, args.pair, args.step, args.stop_time)
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        plot(result, Path(args.plot))
    summary = {
        "master": args.master,
        "runtime": args.runtime,
        "pair": args.pair,
        "step": args.step,
        "errors_over_range": result["errors"],
        "gear_speed_end": float(result["series"]["load.speed"][-1]),
        "steady_gear_speed": result["steady_gear_speed"],
        "mesh_cycles": result["mesh_cycles"],
        "mesh_phase_error": result["phase_error"],
    }
    if args.json:
        print(json.dumps(summary))
        return 0
    print(f"coupled drivetrain, pair {args.pair}, {args.runtime} FMUs under {args.master}, step {args.step:g} s")
    for key, err in result["errors"].items():
        print(f"  {key:20s} largest difference from the one-ODE reference: {err * 100:.3f} % of its range")
    print(
        f"  gear speed at {args.stop_time:g} s: {summary['gear_speed_end']:.3f} rad/s "
        f"(running up toward {result['steady_gear_speed']:.0f} rad/s)"
    )
    print(
        f"  mesh cycles: {result['mesh_cycles']:.1f}; mesh_phase = z_g gear_angle mod 2 pi to {result['phase_error']:.1e} rad"
    )
    if args.plot:
        print(f"  plot: {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
