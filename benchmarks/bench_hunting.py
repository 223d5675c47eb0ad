"""Cost of a step of a hunting-period FMU (per-tooth deviations) against today's one-cycle FMU.

    python benchmarks/bench_hunting.py [--duration 1.0]

Pair B-1.37 at 170 N.m with f_m = f_n, communication step 1e-4 s. The hunting FMU carries a root
crack on pinion tooth 25 and a 5 um pitch error on tooth 10, so its K_m and epsilon repeat over 50
mesh cycles and come from the knot tables (kernel.py's ``_knot_interval``); the baseline is the
same pair without deviations, whose excitation is the Fourier series (its default 4 harmonics, and
8, the hunting tables' band limit). Both are built and timed in this run, side by side:

1. per step under fmpy (set both inputs, doStep, get the outputs), best of 5 interleaved rounds,
   each runtime against its one-cycle FMU (issue 18's target: at most 2x);
2. doStep alone in the C host (``tests/c_host/fmi2_host.c``), the native runtime, where the
   kernel's own work is the whole step: the limit of the ratio.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from bench_fmu import c_host, host_bench, interleaved, operating_point

from gear_fmu.export.build import build_fmu
from model import load_pair

DEVIATIONS = {"pinion.crack_tooth": 25, "pinion.crack_depth": 2e-3, "pinion.flank_deviations": [0.0] * 10 + [5e-6] + [0.0] * 39}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=1.0, help="simulated time per timed loop [s]")
    args = ap.parse_args(argv)
    compiler, nominal, torque, step, fn, speed, params, steps = operating_point("bench_hunting", args.duration)
    faulty = load_pair("B-1.37", DEVIATIONS)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        fmus = {}
        for runtime in ("python", "native"):
            fmus[f"{runtime}_cycle"] = build_fmu(nominal, tmp / f"{runtime}_cycle.fmu", runtime=runtime).path
            fmus[f"{runtime}_hunting"] = build_fmu(faulty, tmp / f"{runtime}_hunting.fmu", runtime=runtime).path
        t = interleaved(fmus, params, steps, step, torque, speed)
        t8 = interleaved({k: v for k, v in fmus.items() if k.endswith("cycle")}, dict(params, harmonics=8), steps, step,
                         torque, speed)
        exe = c_host(tmp, compiler)
        host = {key: host_bench(exe, fmus[key], tmp, 100_000, False, step)[0] for key in ("native_cycle", "native_hunting")}
    print(f"B-1.37 at {torque:g} N.m, f_m = f_n = {fn:.0f} Hz, communication step {step:g} s; hunting FMU: crack on pinion "
          f"tooth 25, 5 um pitch error on tooth 10 (50 mesh cycles)")
    print(f"\n1. per step under fmpy (set + doStep + get), {steps} steps, best of 5 interleaved rounds [us/step]")
    for runtime in ("python", "native"):
        cycle, hunting, cycle8 = (x / steps * 1e6 for x in (t[f"{runtime}_cycle"], t[f"{runtime}_hunting"], t8[f"{runtime}_cycle"]))
        print(f"   {runtime:6s}: one-cycle FMU {cycle:7.2f} (harmonics 4), {cycle8:7.2f} (harmonics 8); hunting FMU {hunting:7.2f}"
              f" -> {hunting / cycle:4.2f}x the default one-cycle step (target <= 2x)")
    print("\n2. C host, doStep alone (the kernel's work: the limit of the ratio), best of 3")
    print(f"   native: one-cycle {host['native_cycle'] * 1e6:6.2f} us, hunting {host['native_hunting'] * 1e6:6.2f} us"
          f" -> {host['native_hunting'] / host['native_cycle']:4.2f}x")


if __name__ == "__main__":
    main()
