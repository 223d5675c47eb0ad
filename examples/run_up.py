"""Run-up of B-1.37 at 170 N.m through the FMU: a slow ramp of the gear speed through the resonances,
as an NVH engineer would measure it.

    python examples/run_up.py [--pair PAIR] [--rate 1000] [--fmin 500] [--fmax 3500] [--json] [-o FILE.png]

The gear speed rises linearly so that the mesh frequency f_m = z_g w_g / 2 pi ramps from ``--fmin``
to ``--fmax`` at ``--rate`` Hz/s; the mesh phase follows the speed (x' = z_g w_g), so nothing
jumps. Two views of the DTE:

* a waterfall (Campbell diagram): the short-time spectrum against the mesh frequency, with the mesh
  orders f = k f_m and the natural frequency f_n marked; resonances show where an order line
  crosses f_n (k = 1 at f_m = f_n, k = 2 at f_n / 2, ...);
* the order-tracked amplitude of mesh orders 1-3: q(t) demodulated by exp(-i k x(t)) and averaged
  over a sliding window of whole mesh cycles, against the stepped sweep (``run_sweep`` up branch)
  at the same torque. Away from the resonances the ramp is quasi-static and the two agree. Where
  the stepped sweep jumps (B-1.37 jumps up at about 2.6 kHz as the teeth start to separate), the
  ramp jumps later, the more so the faster the ramp: the response needs a few 1 / (zeta w_n) to
  settle on the new branch while the ramp moves on.

``--pair`` ramps another pair (a built-in name or a pair file) at its nominal torque, over the same
fractions of its natural frequency unless ``--fmin`` and ``--fmax`` are given.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))

from _common import pair_and_output  # noqa: E402

TORQUE = 170.0
STEP = 1e-5
ORDERS = (1, 2, 3)


def run_up(fmu: Path, fmin: float, fmax: float, rate: float, step: float = STEP, torque: float = TORQUE) -> dict:
    """Ramp the gear speed [rad/s] at ``torque`` [N m]; returns time, mesh frequency, mesh phase and DTE samples."""
    from gear_fmu.fmu_info import tables_from_fmu
    from gear_fmu.systems.host import MeshFMU

    teeth = tables_from_fmu(fmu)["teeth_gear"]
    duration = (fmax - fmin) / rate
    n = int(round(duration / step))
    t = np.arange(n + 1) * step
    fm = fmin + rate * t
    speed = 2 * math.pi * fm / teeth
    # the FMU holds each speed over its step: the phase is the sum of the held rates
    phase = np.concatenate([[0.0], np.cumsum(teeth * speed[:-1] * step)])
    q = np.empty(n + 1)
    with MeshFMU(fmu, parameters={"pinion_torque": torque, "gear_speed": float(speed[0])}) as mesh:
        vr_speed, vr_dte = mesh.vr("gear_speed"), mesh.vr("dte")
        q[0] = mesh.get_reals_vr([vr_dte])[0]
        for i in range(n):
            mesh.set_reals([vr_speed], [float(speed[i])])
            mesh.step(step)
            q[i + 1] = mesh.get_reals_vr([vr_dte])[0]
    return {"time": t, "mesh_frequency": fm, "phase": phase, "dte": q}


def order_amplitudes(run: dict, cycles: int = 20) -> tuple[np.ndarray, np.ndarray]:
    """(mesh frequency at each window centre [Hz], amplitudes (windows, orders) [m]) by demodulation."""
    x, q, fm = run["phase"], run["dte"], run["mesh_frequency"]
    cycle_of = np.floor(x / (2 * math.pi)).astype(int)
    edges = np.searchsorted(cycle_of, np.arange(0, cycle_of[-1] - cycles, cycles // 2))
    centres, amps = [], []
    for a, b in zip(edges[:-2], edges[2:]):
        seg = slice(a, b)
        centres.append(float(np.mean(fm[seg])))
        amps.append([2 * abs(np.mean(q[seg] * np.exp(-1j * k * x[seg]))) for k in ORDERS])
    return np.array(centres), np.array(amps)


def waterfall(run: dict, window: int = 2048, hop: int = 1024):
    """Short-time amplitude spectra of the DTE: (mesh frequency per window, frequency axis, amplitudes)."""
    q, fm = run["dte"], run["mesh_frequency"]
    step = run["time"][1] - run["time"][0]
    w = np.hanning(window)
    starts = range(0, len(q) - window, hop)
    spectra = np.array([2 * np.abs(np.fft.rfft((q[s:s + window] - q[s:s + window].mean()) * w)) / w.sum() for s in starts])
    return np.array([fm[s + window // 2] for s in starts]), np.fft.rfftfreq(window, step), spectra


def stepped(fmu: Path, fmin: float, fmax: float, torque: float = TORQUE):
    from gear_fmu.analysis.sweep import SweepSettings, run_sweep

    return run_sweep(fmu, torque, SweepSettings(fmin=fmin, fmax=fmax, steps=121, direction="up"), via="fmu")


def jump(freq, amp) -> float:
    """The first mesh frequency [Hz] where the order-1 amplitude jumps (harmonics.jump_frequencies), or nan."""
    from gear_fmu.analysis.harmonics import jump_frequencies

    found = jump_frequencies(np.asarray(freq), np.asarray(amp))
    return float(found[0]) if found else float("nan")


def main(argv=None) -> int:
    def options(ap):
        ap.add_argument("--rate", type=float, default=1000.0, help="mesh-frequency ramp rate [Hz/s] (default 1000)")
        ap.add_argument("--fmin", type=float, default=None, help="start [Hz] (default 500 for B-1.37, scaled by f_n)")
        ap.add_argument("--fmax", type=float, default=None, help="end [Hz] (default 3500 for B-1.37, scaled by f_n)")
        ap.add_argument("--runtime", choices=["python", "native"], default="native",
                        help="mesh FMU runtime (default native: the ramp takes 300 000 steps)")
        ap.add_argument("--json", action="store_true")

    pair, output, args = pair_and_output(__doc__.splitlines()[0], "run_up.png", argv, options)
    fmin = pair.frequency(500.0) if args.fmin is None else args.fmin
    fmax = pair.frequency(3500.0) if args.fmax is None else args.fmax
    if not (0 < fmin < fmax and args.rate > 0):
        sys.exit(f"run_up.py: error: need 0 < --fmin < --fmax and --rate > 0 (got {fmin:g}, {fmax:g} Hz, {args.rate:g} Hz/s)")
    from gear_fmu.export.cache import cached_fmu
    from model import load_pair

    torque = pair.torque(TORQUE)
    fmu = cached_fmu(load_pair(pair.name), runtime=args.runtime)
    run = run_up(fmu, fmin, fmax, args.rate, torque=torque)
    centres, amps = order_amplitudes(run)
    sweep = stepped(fmu, fmin, fmax, torque)
    fn = sweep.natural_frequency
    summary = {
        "rate": args.rate, "natural_frequency": fn,
        "order_frequency": centres.tolist(), "order_amplitudes": amps.tolist(),
        "sweep_frequency": sweep.up.mesh_frequency.tolist(), "sweep_amplitudes": sweep.up.amplitudes.tolist(),
        "ramp_jump_frequency": jump(centres, amps[:, 0]),
        "sweep_jump_frequency": jump(sweep.up.mesh_frequency, sweep.up.amplitudes[:, 0]),
    }
    _plot(run, centres, amps, sweep, fn, output, f"{pair.label} at {torque:g} N.m", pair.frequency(8000.0))
    if args.json:
        print(json.dumps(summary))
    else:
        print(f"run-up at {args.rate:g} Hz/s: order 1 jumps at {summary['ramp_jump_frequency']:.0f} Hz "
              f"(stepped sweep {summary['sweep_jump_frequency']:.0f} Hz; f_n = {fn:.0f} Hz); {output}")
    return 0


def _plot(run, centres, amps, sweep, fn, path: Path, label: str, top: float):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from model.plots import save

    fig, (ax_w, ax_o) = plt.subplots(1, 2, figsize=(13, 5))
    fm_w, freq, spectra = waterfall(run)
    image = ax_w.pcolormesh(fm_w, freq, 20 * np.log10(spectra.T * 1e6 + 1e-9), shading="auto", cmap="viridis",
                            vmin=-60, vmax=20)
    fig.colorbar(image, ax=ax_w, label="DTE amplitude [dB re 1 µm]")
    label_box = dict(boxstyle="round,pad=0.2", ec="none", alpha=0.85)
    for k in ORDERS:
        ax_w.plot(fm_w, k * fm_w, "w--", lw=0.8)
        x = min(fm_w[-1], 0.92 * top / k)  # inside the axes: where the line leaves the top, or at its end
        ax_w.text(x, k * x, f"{k} f_m", color="k", fontsize=8, va="center", ha="right", bbox={**label_box, "fc": "w"})
    ax_w.axhline(fn, color="tab:red", lw=1.2)
    ax_w.text(fm_w[0], fn, f" f_n = {fn:.0f} Hz", color="w", va="bottom", fontsize=8, bbox={**label_box, "fc": "tab:red"})
    ax_w.set_ylim(0, top)
    ax_w.set_xlabel("mesh frequency f_m [Hz]")
    ax_w.set_ylabel("frequency [Hz]")
    ax_w.set_title("Run-up waterfall of the DTE (Campbell diagram)")
    for j, k in enumerate(ORDERS):
        ax_o.plot(centres, amps[:, j] * 1e6, color=f"C{j}", label=f"order {k}, run-up")
        ax_o.plot(sweep.up.mesh_frequency, sweep.up.amplitudes[:, j] * 1e6, "o", ms=2.5, mfc="none", color=f"C{j}",
                  label=f"order {k}, stepped sweep")
    for k in ORDERS:
        ax_o.axvline(fn / k, color="0.6", lw=0.8, ls=":")
    ax_o.set_xlabel("mesh frequency f_m [Hz]")
    ax_o.set_ylabel("order amplitude [µm]")
    ax_o.set_title(f"Order tracking, {label} (f_n = {fn:.0f} Hz)")
    ax_o.legend(fontsize=7)
    ax_o.grid(alpha=0.3)
    save(fig, path)


if __name__ == "__main__":
    sys.exit(main())
