"""Benchmark of the stepped sweep: our direct and fmpy paths against a plain solve_ivp(RK45) sweep.

    python benchmarks/bench_sweep.py [--baseline-steps 60] [--full-baseline]

The paper's figure: 600 frequency steps from 500 to 3500 Hz in one direction took 4.48 s in Matlab
(Section 4.2). All of them run exactly that work on B-1.37 at 170 N.m with our documented cycles
(SweepSettings defaults: 40 transient + 10 recorded cycles, 16 samples per cycle), carrying the
state from one frequency to the next. The baseline integrates each frequency's cycles in one
solve_ivp(RK45, rtol 1e-6) call with the dead zone inside the right-hand side. By default it runs
every 10th of the 600 frequencies (``--stride``), the same work per frequency spread over the whole
range, and its time is scaled by the stride; ``--stride 1`` runs all 600 (about 4 minutes here).
The limit is a bare compiled RK4 loop written here (``_bare_sweep``): the kernel's sub-steps for
the whole sweep in one numba call, without edge events, energies or checks. The direct path
(best of 3) runs one kernel call per frequency point.
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from pathlib import Path

import numpy as np
from numba import njit
from scipy.integrate import solve_ivp

from gear_fmu.export.build import build_fmu
from gear_fmu.fmu_info import tables_from_fmu
from gear_fmu.analysis.harmonics import harmonic_amplitudes
from gear_fmu.runtime import kernel
from gear_fmu.analysis.sweep import SweepSettings, run_sweep
from model import load_pair


def baseline_sweep(tables: dict, torque: float, settings: SweepSettings, stride: int) -> tuple[np.ndarray, np.ndarray]:
    """A straightforward sweep: scipy RK45 over each frequency, coefficients from the same table."""
    grid = np.array(tables["torque"])

    def column(key, n=None):
        values = tables["etc"][key] if n is None else np.array(tables["etc"][key])[:, n]
        return float(np.interp(torque, grid, values))

    k0 = column("mean")
    a = [column("cos", n) for n in range(4)]
    s = [column("sin", n) for n in range(4)]
    e0, ea, es = column("ute_mean"), [column("ute_cos", n) for n in range(4)], [column("ute_sin", n) for n in range(4)]
    me, rbp, b = tables["equivalent_mass"], tables["base_radius_pinion"], tables["half_backlash"]
    c = 2 * tables["damping_ratio"] * math.sqrt(me * k0)
    load = torque / rbp
    y = np.array([b + e0 + sum(ea) + load / (k0 + sum(a)), 0.0])
    x0, t0 = 0.0, 0.0
    freqs = settings.frequencies("up")[::stride]
    arms = np.empty(len(freqs))
    spc, rec, tr = settings.samples_per_cycle, settings.recorded_cycles, settings.transient_cycles
    for i, f in enumerate(freqs):
        rate = 2 * math.pi * f

        def rhs(t, yy, x0=x0, t0=t0, rate=rate):
            q, v = yy
            x = x0 + rate * (t - t0)
            cs = [math.cos((n + 1) * x) for n in range(4)]
            sn = [math.sin((n + 1) * x) for n in range(4)]
            k = k0 + sum(a[n] * cs[n] + s[n] * sn[n] for n in range(4))
            u = q - (e0 + sum(ea[n] * cs[n] + es[n] * sn[n] for n in range(4)))  # q - epsilon
            w = v - rate * sum((n + 1) * (es[n] * cs[n] - ea[n] * sn[n]) for n in range(4))  # q' - epsilon'
            nq = u - b if u > b else (u + b if u < -b else 0.0)
            return [v, (load - c * w - k * nq) / me]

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


@njit(cache=False)
def _bare_sweep(freqs, coef, harmonics, mass, damping, load, b, teeth_gear, steps_per_cycle, fn, transient, spc, n, q, out):
    """The limit: the same RK4 sub-steps as the FMU's kernel for a whole sweep in one compiled loop.

    The kernel's own sub-step pieces (``kernel._rk4`` per unit mass in the contact state of each
    sub-step's start, K_m and the excitation epsilon'' at the sub-step ends and midpoints by
    ``kernel._substep_terms``), nothing else: no edge events,
    no re-anchoring, no energy bookkeeping, no state checks, no conversion between q and u. The
    sub-step rule is the kernel's (``steps_per_cycle`` per mesh cycle and per natural period).
    Returns the number of sub-steps taken.
    """
    v = 0.0
    x = 0.0
    total = 0
    inv_mass = 1.0 / mass
    gamma = damping * inv_mass
    load_accel = load * inv_mass
    twice_cos = np.empty(harmonics)
    start = np.empty(harmonics)
    mid = np.empty(harmonics)
    e_start = np.empty(harmonics)
    e_mid = np.empty(harmonics)
    for i in range(freqs.shape[0]):
        rate = 2.0 * math.pi * freqs[i]
        period = 1.0 / freqs[i]
        h_max = min(2.0 * math.pi / (steps_per_cycle * rate), 1.0 / (steps_per_cycle * fn))
        for step in range(transient + n):
            duration = period if step < transient else period / spc
            steps = int(math.ceil(duration / h_max - 1e-9))
            h = duration / steps
            ch, sh = math.cos(0.5 * rate * h), math.sin(0.5 * rate * h)
            kernel._twice_cosines(ch, sh, harmonics, twice_cos)
            ks = kernel._anchor(coef, harmonics, math.cos(x), math.sin(x), ch, sh, start, mid)
            scale = rate * rate
            es = kernel._anchor_curvature(coef, harmonics, math.cos(x), math.sin(x), ch, sh, e_start, e_mid) * scale
            for _ in range(steps):
                km, ke = kernel._substep_terms(coef[0], harmonics, twice_cos, start, mid)
                dm, de = kernel._substep_terms(0.0, harmonics, twice_cos, e_start, e_mid)
                q, v, _square = kernel._rk4(q, v, h, ks, km, ke, es, dm * scale, de * scale, kernel._contact(q, b), b,
                                            inv_mass, load_accel, gamma)
                ks = ke
                es = de * scale
            x = x + rate * duration
            total += steps
            if step >= transient:
                out[i, step - transient] = q
    return total


def bare_sweep(tables: dict, torque: float, settings: SweepSettings) -> tuple[float, int]:
    """Seconds (best of 3) and sub-steps of :func:`_bare_sweep` over the sweep's 600 frequencies."""
    grid = np.array(tables["torque"])
    h = int(tables["harmonics"])
    t = tables["etc"]
    coef = np.concatenate([[np.interp(torque, grid, t[mean])] + [np.interp(torque, grid, np.array(t[cos])[:, n]) for n in range(h)]
                           + [np.interp(torque, grid, np.array(t[sin])[:, n]) for n in range(h)]
                           for mean, cos, sin in (("mean", "cos", "sin"), ("ute_mean", "ute_cos", "ute_sin"))])
    me, b = tables["equivalent_mass"], tables["half_backlash"]
    c = 2 * tables["damping_ratio"] * math.sqrt(me * coef[0])
    load = torque / tables["base_radius_pinion"]
    fn = math.sqrt(coef[0] / me) / (2 * math.pi)
    freqs = settings.frequencies("up")
    n = settings.samples_per_cycle * settings.recorded_cycles
    out = np.empty((len(freqs), n))
    args = (coef, h, me, c, load, b, int(tables["teeth_gear"]), 64, fn, settings.transient_cycles,
            settings.samples_per_cycle, n, b + load / coef[0], out)
    _bare_sweep(freqs[:2], *args)  # compile
    best, substeps = math.inf, 0
    for _ in range(3):
        started = time.perf_counter()
        substeps = _bare_sweep(freqs, *args)
        best = min(best, time.perf_counter() - started)
    return best, substeps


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
        direct = min((run_sweep(tables, torque, settings, via="direct") for _ in range(3)), key=lambda r: r.elapsed_seconds)
        via_fmu = run_sweep(fmu, torque, settings, via="fmu")
    t_bare, substeps = bare_sweep(tables, torque, settings)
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
    print(f"  bare compiled RK4    {t_bare:8.3f} s   (the limit: the same {substeps} sub-steps in one compiled loop, nothing else)")
    print(f"ratio baseline / direct: {t_base / direct.elapsed_seconds:6.1f}x   (target >= 300x)")
    print(f"ratio direct / bare RK4: {direct.elapsed_seconds / t_bare:6.2f}x   (target <= 3x)")
    print(f"ratio baseline / fmpy:   {t_base / via_fmu.elapsed_seconds:6.1f}x   (target >= 10x)")
    print(f"A_rms baseline vs ours at those frequencies: median {100 * np.median(diff):.3f} %, max {100 * diff.max():.1f} % "
          f"(the coarser stepping of a strided baseline moves the jump); fmpy vs direct: "
          f"max {100 * np.max(np.abs(via_fmu.up.arms / direct.up.arms - 1)):.2e} %")
    study_speedup()


def _one_sweep(tables, settings, queue):
    started = time.perf_counter()
    run_sweep(tables, 120.0, settings, via="direct")
    queue.put(time.perf_counter() - started)


def _parallel_ceiling(tables, settings) -> float:
    """(2 x the time of one sweep alone) / (wall time of two at once in two forked processes)."""
    import multiprocessing as mp

    ctx = mp.get_context("fork")
    queue = ctx.Queue()
    alone = ctx.Process(target=_one_sweep, args=(tables, settings, queue))
    alone.start()
    alone.join()
    single = queue.get()
    pair = [ctx.Process(target=_one_sweep, args=(tables, settings, queue)) for _ in range(2)]
    started = time.perf_counter()
    for p in pair:
        p.start()
    for p in pair:
        p.join()
    wall = time.perf_counter() - started
    return 2 * single / wall


def study_speedup(torques=(60.0, 90.0, 120.0, 150.0, 180.0, 200.0)) -> None:
    """run_study on a 2-worker process pool against the same sweeps run one after another here (best of 3 each)."""
    import os

    from gear_fmu.export.cache import cached_fmu
    from gear_fmu.analysis.study import StudyCase, run_study, warm_kernel

    settings = SweepSettings()  # both directions, 600 steps each
    cases = [StudyCase("B-1.37", t) for t in torques]
    tables = tables_from_fmu(cached_fmu(load_pair("B-1.37"), (10.0, 200.0)))
    warm_kernel()  # both sides start with the kernel loaded
    t_serial, results = math.inf, None
    for _ in range(3):  # best of 3 for each side, interleaved: one run takes about a second here
        started = time.perf_counter()
        serial = [run_sweep(tables, c.torque, settings, via="direct") for c in cases]
        t_serial = min(t_serial, time.perf_counter() - started)
        study = run_study(cases, settings, torque_range=(10.0, 200.0))
        if results is None or study.wall_seconds < results.wall_seconds:
            results = study
    same = all(np.array_equal(a.up.arms, b.up.arms) and np.array_equal(a.down.arms, b.down.arms)
               for a, b in zip(results, serial))
    ceiling = _parallel_ceiling(tables, settings)
    print(f"\nrun_study, {len(cases)} sweeps of B-1.37 (600 steps up and down each), {results.workers} workers "
          f"on {os.cpu_count()} cores:")
    print(f"  this machine's ceiling: two copies of one sweep in two processes at once finish {ceiling:4.2f}x "
          f"faster than one after the other (2.00x on two independent cores)")
    print(f"  one after another here {t_serial:6.2f} s; run_study {results.wall_seconds:6.2f} s "
          f"-> {t_serial / results.wall_seconds:4.2f}x faster (target >= 1.7x on 2 workers); "
          f"its own report: serial sum {results.serial_seconds:.2f} s / wall = {results.speedup:.2f}x; "
          f"the same numbers: {same}")


if __name__ == "__main__":
    main()
