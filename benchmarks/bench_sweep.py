"""Benchmark of the stepped sweep: our direct and fmpy paths against a plain solve_ivp(RK45) sweep.

    python benchmarks/bench_sweep.py [--baseline-steps 60] [--full-baseline]

The paper's figure: 600 frequency steps from 500 to 3500 Hz in one direction took 4.48 s in Matlab
(Section 4.2). All three run exactly that work on B-1.37 at 170 N.m with our documented cycles
(SweepSettings defaults: 40 transient + 10 recorded cycles, 16 samples per cycle), carrying the
state from one frequency to the next. The baseline integrates each frequency's cycles in one
solve_ivp(RK45, rtol 1e-6) call with the dead zone inside the right-hand side. By default it runs
every 10th of the 600 frequencies (``--stride``), the same work per frequency spread over the whole
range, and its time is scaled by the stride; ``--stride 1`` runs all 600 (about 4 minutes here).
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from gear_fmu.build import build_fmu
from gear_fmu.fmu_info import tables_from_fmu
from gear_fmu.harmonics import harmonic_amplitudes
from gear_fmu.sweep import SweepSettings, run_sweep
from model import load_pair


def baseline_sweep(tables: dict, torque: float, settings: SweepSettings, stride: int) -> tuple[np.ndarray, np.ndarray]:
    """A straightforward sweep: scipy RK45 over each frequency, coefficients from the same table."""
    grid = np.array(tables["torque"])
    k0 = float(np.interp(torque, grid, tables["etc"]["mean"]))
    a = [float(np.interp(torque, grid, np.array(tables["etc"]["cos"])[:, n])) for n in range(4)]
    s = [float(np.interp(torque, grid, np.array(tables["etc"]["sin"])[:, n])) for n in range(4)]
    me, rbp, b = tables["equivalent_mass"], tables["base_radius_pinion"], tables["half_backlash"]
    c = 2 * tables["damping_ratio"] * math.sqrt(me * k0)
    load = torque / rbp
    y = np.array([b + load / (k0 + sum(a)), 0.0])
    x0, t0 = 0.0, 0.0
    freqs = settings.frequencies("up")[::stride]
    arms = np.empty(len(freqs))
    spc, rec, tr = settings.samples_per_cycle, settings.recorded_cycles, settings.transient_cycles
    for i, f in enumerate(freqs):
        rate = 2 * math.pi * f

        def rhs(t, yy, x0=x0, t0=t0, rate=rate):
            q, v = yy
            x = x0 + rate * (t - t0)
            k = k0 + a[0] * math.cos(x) + a[1] * math.cos(2 * x) + a[2] * math.cos(3 * x) + a[3] * math.cos(4 * x) \
                + s[0] * math.sin(x) + s[1] * math.sin(2 * x) + s[2] * math.sin(3 * x) + s[3] * math.sin(4 * x)
            nq = q - b if q > b else (q + b if q < -b else 0.0)
            return [v, (load - c * v - k * nq) / me]

        period = 1.0 / f
        t_end = t0 + (tr + rec) * period
        t_eval = t0 + tr * period + period / spc * np.arange(1, rec * spc + 1)
        t_eval[-1] = t_end
        sol = solve_ivp(rhs, (t0, t_end), y, method="RK45", rtol=1e-6, atol=[1e-14, 1e-10], t_eval=t_eval)
        arms[i] = math.sqrt(np.sum(harmonic_amplitudes(sol.y[0], spc) ** 2))
        y = sol.y[:, -1]
        x0 += rate * (t_end - t0)
        t0 = t_end
    return freqs, arms


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stride", type=int, default=10, help="run the baseline at every STRIDE-th frequency (default 10)")
    args = ap.parse_args(argv)
    pair, torque = load_pair("B-1.37"), 170.0
    settings = SweepSettings(fmin=500.0, fmax=3500.0, steps=600, direction="up")
    with tempfile.TemporaryDirectory() as tmp:
        fmu = build_fmu(pair, Path(tmp) / "b137.fmu").path
        tables = tables_from_fmu(fmu)
        run_sweep(tables, torque, SweepSettings(steps=2, direction="up", transient_cycles=1, recorded_cycles=1), via="direct")  # compile
        direct = run_sweep(tables, torque, settings, via="direct")
        via_fmu = run_sweep(fmu, torque, settings, via="fmu")
    stride = max(1, args.stride)
    started = time.perf_counter()
    freqs, base_arms = baseline_sweep(tables, torque, settings, stride)
    t_base = (time.perf_counter() - started) * settings.steps / len(freqs)
    diff = np.abs(base_arms / direct.up.arms[::stride] - 1)
    print(f"B-1.37, {torque} N.m, 600 steps 500 -> 3500 Hz (one direction), {settings.transient_cycles} transient + "
          f"{settings.recorded_cycles} recorded cycles x {settings.samples_per_cycle} samples")
    print(f"  direct path          {direct.elapsed_seconds:8.2f} s")
    print(f"  fmpy path            {via_fmu.elapsed_seconds:8.2f} s")
    print(f"  solve_ivp(RK45)      {t_base:8.2f} s" + ("" if stride == 1 else f"   ({len(freqs)} of the 600 frequencies, scaled by {settings.steps / len(freqs):g})"))
    print(f"  paper (Matlab RK45)  {4.48:8.2f} s   (4 GHz quad core; other machine, other cycles)")
    print(f"ratio baseline / direct: {t_base / direct.elapsed_seconds:6.1f}x   (target >= 50x)")
    print(f"ratio baseline / fmpy:   {t_base / via_fmu.elapsed_seconds:6.1f}x   (target >= 10x)")
    print(f"A_rms baseline vs ours at those frequencies: median {100 * np.median(diff):.3f} %, max {100 * diff.max():.1f} % "
          f"(the coarser stepping of a strided baseline moves the jump); fmpy vs direct: "
          f"max {100 * np.max(np.abs(via_fmu.up.arms / direct.up.arms - 1)):.2e} %")


if __name__ == "__main__":
    main()
