"""A two-stage reducer co-simulated from five FMUs under libcosim (or fmpy): both mesh frequencies
and their sidebands in the DTE and shaft-torque spectra, and the system's modes against the
eigenvalues of the linearised lumped model.

    python examples/two_stage_gearbox.py [--master libcosim|fmpy|fmpy-ramp|fmpy-iterate|me] [--runtime python|native]
                                         [--pair PAIR] [--pair2 PAIR]
                                         [--step H] [--json] [--plot FILE.png]

motor -> stage 1 (built-in pair reducer-25-50, 2:1) -> intermediate shaft (gear 1 body and a
torsional spring, gear_fmu/companions/shaft.py) -> stage 2 (built-in pair hcr-40-60, 1.5:1) -> load:
``gear_fmu.systems.library.two_stage_system`` (``gear-fmu ssp two-stage`` writes it as an SSP archive). Both meshes run the pinion mass model: each mesh FMU holds its pinion (stage 1 with the
motor rotor), the shaft FMU holds gear 1, the load FMU gear 2 and the machine.

Operating point: 3 T_stall (1 - 3 w_L / w_0) = c w_L + T_c gives w_L = 100 rad/s, so
f_m1 = z_p1 w_p1 / 2 pi = 1194 Hz and f_m2 = z_p2 w_p2 / 2 pi = 955 Hz. Each DTE carries its own mesh
frequency and, through the shaft, the other stage's, and the time-varying stiffness mixes them into
sidebands f_m1 +- f_m2.

Modes: the DOFs theta_p1, theta_g1, theta_p2, theta_L with inertias J_p1 + J_rotor, J_g1, J_p2, J_L
and springs K0_1 (R_bp1 theta_p1 - R_bg1 theta_g1), k_s (theta_g1 - theta_p2), K0_2 (R_bp2
theta_p2 - R_bg2 theta_L); the eigenvalues of K x = w^2 M x give a rigid mode and three others. The
simulated ones are the spectral peaks of a ring-down at standstill (balanced torques, both meshes
released from half their static deflection at a mesh phase where K_m = K0, the shaft at its
static twist: a mesh FMU follows its input torque, so a swinging shaft torque would move K0).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from gear_fmu.systems.system import libcosim_available, run_master  # noqa: E402
from gear_fmu.systems.library import LOAD, MOTOR, ROTOR_INERTIA, SHAFT, two_stage_fmus  # noqa: E402
from gear_fmu.systems.library import two_stage_system as gearbox  # noqa: E402

OPERATING = {"stop_time": 0.15, "step": 5e-6, "window": 0.05}  # 1e-5 s: the stage-2 coupling diverges
RING = {"stop_time": 0.04, "step": 2e-6}


def build_fmus(folder: Path | None = None, runtime: str = "python", pair=None, pair2=None) -> dict[str, Path]:
    """The five FMUs; ``pair`` and ``pair2`` (a built-in name or a pair file) replace stage 1 and 2."""
    return two_stage_fmus(runtime, folder, pair, pair2)


def tables(paths):
    from gear_fmu.fmu_info import tables_from_fmu

    return {k: tables_from_fmu(paths[k]) for k in ("mesh1", "mesh2")}


RECORD = {"mesh1": ["dte", "pinion_speed"], "mesh2": ["dte", "pinion_speed"], "shaft": ["shaft_torque", "speed"],
          "load": ["speed"]}


def simulate(system, master, stop_time, step, record=RECORD):
    """The series of one master (``gear_fmu.systems.system.run_master``)."""
    return run_master(master, system, stop_time, step, record)


def lumped_modes(paths, torque1: float, torque2: float) -> tuple[list[float], dict]:
    """Non-rigid natural frequencies [Hz] of the linearised system (K0 of each stage at its torque)."""
    from scipy.linalg import eigh

    from gear_fmu.fmu_info import mean_stiffness_phase as k0_phase

    t = tables(paths)
    k1, x1 = k0_phase(paths["mesh1"], torque1)
    k2, x2 = k0_phase(paths["mesh2"], torque2)
    a1, b1 = t["mesh1"]["base_radius_pinion"], t["mesh1"]["base_radius_gear"]
    a2, b2 = t["mesh2"]["base_radius_pinion"], t["mesh2"]["base_radius_gear"]
    m = np.diag([t["mesh1"]["pinion_inertia"] + ROTOR_INERTIA, t["mesh1"]["gear_inertia"], t["mesh2"]["pinion_inertia"],
                 LOAD["inertia"]])
    k = np.zeros((4, 4))
    for stiffness, v in ((k1, [a1, -b1, 0, 0]), (SHAFT["stiffness"], [0, 1, -1, 0]), (k2, [0, 0, a2, -b2])):
        v = np.array(v, dtype=float)
        k += stiffness * np.outer(v, v)
    w2 = eigh(k, m, eigvals_only=True)
    return sorted(float(math.sqrt(w)) / (2 * math.pi) for w in w2 if w > 1e-6 * w2.max()), {"k0": (k1, k2), "phase": (x1, x2)}


def spectrum(signal: np.ndarray, step: float, pad: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """One-sided amplitude spectrum (Hann window, zero-padded) of a signal sampled every ``step``."""
    x = signal - np.mean(signal)
    n = len(x)
    window = np.hanning(n)
    amp = 2.0 * np.abs(np.fft.rfft(x * window, pad * n)) / window.sum()
    return np.fft.rfftfreq(pad * n, step), amp


def peak_near(freq, amp, f0: float, width: float = 0.1) -> float:
    """The largest spectral peak within f0 (1 +- width) [Hz], refined by a parabola through its bins."""
    band = np.nonzero((freq > f0 * (1 - width)) & (freq < f0 * (1 + width)))[0]
    i = band[np.argmax(amp[band])]
    if i in (band[0], band[-1]):
        return float(freq[i])
    a, b, c = np.log(amp[i - 1:i + 2])
    return float(freq[i] + 0.5 * (a - c) / (a - 2 * b + c) * (freq[1] - freq[0]))


def modes(paths, master: str, step: float = RING["step"]) -> dict:
    """Simulated (ring-down peaks) and lumped natural frequencies [Hz]."""
    t = tables(paths)
    torque1 = MOTOR["stall_torque"]
    ratio1 = t["mesh1"]["base_radius_gear"] / t["mesh1"]["base_radius_pinion"]
    torque2 = torque1 * ratio1
    ratio2 = t["mesh2"]["base_radius_gear"] / t["mesh2"]["base_radius_pinion"]
    lumped, k = lumped_modes(paths, torque1, torque2)

    def half_static(key, torque, k0):
        b = t[key]["half_backlash"]
        return b + 0.5 * torque / t[key]["base_radius_pinion"] / k0

    system = gearbox(paths,
                     mesh1={"static_start": False, "initial_dte": half_static("mesh1", torque1, k["k0"][0]),
                            "initial_mesh_phase": k["phase"][0]},
                     mesh2={"static_start": False, "initial_dte": half_static("mesh2", torque2, k["k0"][1]),
                            "initial_mesh_phase": k["phase"][1]},
                     shaft={"initial_twist": torque2 / SHAFT["stiffness"]},
                     load={"viscous": 0.0, "load_torque": torque2 * ratio2, "load_step_torque": torque2 * ratio2})
    s = simulate(system, master, RING["stop_time"], step, {"mesh1": ["dte"], "mesh2": ["dte"], "shaft": ["shaft_torque"]})
    simulated = []
    spectra = {}
    for name in ("mesh1.dte", "mesh2.dte", "shaft.shaft_torque"):
        f, a = spectrum(s[name][1:], step)
        spectra[name] = (f, a / a.max())
    total = sum(a for _, a in spectra.values())
    freq = spectra["mesh1.dte"][0]
    for f0 in lumped:
        simulated.append(peak_near(freq, total, f0))
    return {"simulated": simulated, "lumped": lumped}


def operating(paths, master: str, step: float = OPERATING["step"]) -> dict:
    """The running gearbox: mesh frequencies and the spectra of the DTEs and the shaft torque."""
    t = tables(paths)
    s = simulate(gearbox(paths), master, OPERATING["stop_time"], step)
    window = s["time"] >= OPERATING["stop_time"] - OPERATING["window"]
    wp1, wp2 = float(np.mean(s["mesh1.pinion_speed"][window])), float(np.mean(s["mesh2.pinion_speed"][window]))
    fm1 = t["mesh1"]["teeth_pinion"] * wp1 / (2 * math.pi)
    fm2 = t["mesh2"]["teeth_pinion"] * wp2 / (2 * math.pi)
    spectra = {name: spectrum(s[name][window], step, pad=4)
               for name in ("mesh1.dte", "mesh2.dte", "shaft.shaft_torque")}
    return {"series": s, "spectra": spectra, "mesh_frequencies": [fm1, fm2],
            "load_speed": float(np.mean(s["load.speed"][window]))}


def plot(run: dict, mode: dict, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from model.plots import save

    fm1, fm2 = run["mesh_frequencies"]
    fig, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
    labels = {"mesh1.dte": "stage-1 DTE [µm]", "mesh2.dte": "stage-2 DTE [µm]", "shaft.shaft_torque": "shaft torque [N.m]"}
    for ax, (name, (f, a)) in zip(axes, run["spectra"].items()):
        scale = 1e6 if "dte" in name else 1.0
        ax.semilogy(f, a * scale, lw=0.7, color="k")
        marks = [(fm1, "f_m1", "C0"), (2 * fm1, "2 f_m1", "C0"), (fm2, "f_m2", "C3"), (2 * fm2, "2 f_m2", "C3"),
                 (fm1 + fm2, "f_m1 + f_m2", "C2"), (fm1 - fm2, "f_m1 - f_m2", "C2")]
        for f0, label, colour in marks:
            ax.axvline(f0, color=colour, lw=0.8, ls="--")
            ax.text(f0, 0.98, label, rotation=90, va="top", ha="right", fontsize=7, color=colour,
                    transform=ax.get_xaxis_transform())
        for f0 in mode["lumped"]:
            ax.axvline(f0, color="0.5", lw=0.8, ls=":")
        ax.set_ylabel(labels[name])
        ax.set_xlim(0, max(6000.0, 1.2 * max(mode["lumped"]), 2.2 * max(fm1, fm2)))
        ax.set_ylim(a.max() * scale * 1e-6, a.max() * scale * 3)
        ax.grid(alpha=0.3)
    axes[0].set_title(f"Two-stage reducer at w_L = {run['load_speed']:.1f} rad/s: f_m1 = {fm1:.0f} Hz, f_m2 = {fm2:.0f} Hz "
                      f"(dotted: lumped modes {', '.join(f'{f:.0f}' for f in mode['lumped'])} Hz)", fontsize=9)
    axes[-1].set_xlabel("frequency [Hz]")
    return save(fig, path)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--master", choices=["libcosim", "fmpy", "fmpy-ramp", "fmpy-iterate", "me"], default="libcosim",
                    help="fmpy-ramp: input derivatives; fmpy-iterate: each step repeated until its input parabolas "
                         "are consistent; me: Model Exchange, one ODE (these three need --runtime native)")
    ap.add_argument("--step", type=float, default=None,
                    help=f"communication step of the ring-down and the run [s] (default {RING['step']:g} and "
                         f"{OPERATING['step']:g}; with me the output interval)")
    ap.add_argument("--runtime", choices=["python", "native"], default="python", help="runtime of both mesh FMUs")
    ap.add_argument("--json", action="store_true", help="print modes and mesh frequencies as JSON")
    ap.add_argument("--plot", metavar="FILE.png", help="plot the spectra")
    ap.add_argument("--out", default=None, help="folder for the companion FMUs (default: the gear-fmu cache)")
    ap.add_argument("--pair", default=None, help="stage 1's pair: a built-in name or a pair file (default reducer-25-50)")
    ap.add_argument("--pair2", default=None, help="stage 2's pair (default hcr-40-60)")
    args = ap.parse_args(argv)
    master = args.master
    if master == "libcosim" and not libcosim_available():
        print("two_stage_gearbox: libcosimpy is not installed (pip install '.[cosim]'); running the fmpy master instead",
              file=sys.stderr)
        master = "fmpy"
    if args.step is not None and not (math.isfinite(args.step) and 0 < args.step <= 5e-5):
        ap.error(f"--step must be in (0, 5e-5] s: the spectra need 4 samples per period of the 5.2 kHz mode "
                 f"(got {args.step:g})")
    if master in ("me", "fmpy-ramp", "fmpy-iterate") and args.runtime != "native":
        ap.error(f"--master {master} needs --runtime native (the PythonFMU runtime offers co-simulation only, "
                 "without input derivatives)")
    try:
        paths = build_fmus(Path(args.out) if args.out else None, args.runtime, args.pair, args.pair2)
    except (OSError, ValueError) as exc:  # a pair file that does not load, a table the pair cannot carry
        ap.error(str(exc))
    try:
        mode = modes(paths, master, args.step or RING["step"])
        run = operating(paths, master, args.step or OPERATING["step"])
    except Exception as exc:  # a diverged or unconverged coupling: one line, no traceback
        print(f"two_stage_gearbox: the {master} run failed: {exc}", file=sys.stderr)
        return 1
    if args.plot:
        plot(run, mode, Path(args.plot))
    summary = {"master": master, "modes": mode, "mesh_frequencies": run["mesh_frequencies"], "load_speed": run["load_speed"]}
    if args.json:
        print(json.dumps(summary))
    else:
        print(f"{master}: mesh frequencies {run['mesh_frequencies'][0]:.1f} / {run['mesh_frequencies'][1]:.1f} Hz at "
              f"w_L = {run['load_speed']:.2f} rad/s; modes simulated "
              f"{', '.join(f'{f:.0f}' for f in mode['simulated'])} Hz, lumped {', '.join(f'{f:.0f}' for f in mode['lumped'])} Hz")
    return 0


if __name__ == "__main__":
    sys.exit(main())
