"""The continuation of periodic orbits against the stepped sweep it replaces, in the same run.

    python benchmarks/bench_response.py [--rounds 3]

Pair B-1.37 at 170 N.m, 500-3500 Hz. Timed side by side, best of ``--rounds`` interleaved rounds
after one warm-up of each (numba's kernel, the tables' first read):

1. the default stepped sweep (600 steps up and down, 40 transient and 10 recorded cycles each:
   60 000 mesh cycles) against ``frequency_response`` (every branch, stable and unstable, with the
   folds located), both in this process (``via="direct"``): the limit is the kernel's own work per
   integrated mesh cycle, so the cycles each integrates are printed too;
2. the same two through the FMU under fmpy (``via="fmu"``): the sweep's doSteps against the
   continuation's reset, initialisation and doStep per period.
"""

from __future__ import annotations

import argparse
import time

from gear_fmu.export.cache import cached_fmu
from gear_fmu.analysis.response import frequency_response
from gear_fmu.analysis.sweep import SweepSettings, run_sweep
from model import load_pair

TORQUE = 170.0


def _timed(function) -> tuple[float, object]:
    started = time.perf_counter()
    result = function()
    return time.perf_counter() - started, result


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3, help="interleaved rounds (best of)")
    args = ap.parse_args(argv)
    path = cached_fmu(load_pair("B-1.37"))
    settings = SweepSettings()
    sweep_cycles = settings.steps * 2 * (settings.transient_cycles + settings.recorded_cycles)
    print(f"B-1.37 at {TORQUE:g} N.m, {settings.fmin:g}-{settings.fmax:g} Hz; best of {args.rounds} rounds [s]")
    for via in ("direct", "fmu"):
        jobs = {
            "stepped sweep": lambda via=via: run_sweep(path, TORQUE, settings, via=via),
            "continuation": lambda via=via: frequency_response(path, TORQUE, via=via),
        }
        for job in jobs.values():  # warm-up
            job()
        best = {name: float("inf") for name in jobs}
        results = {}
        for _ in range(args.rounds):
            for name, job in jobs.items():
                seconds, results[name] = _timed(job)
                best[name] = min(best[name], seconds)
        response = results["continuation"]
        print(
            f"  via {via:6s}: stepped sweep {best['stepped sweep']:6.3f} s ({sweep_cycles} cycles), continuation "
            f"{best['continuation']:6.3f} s ({response.integrated_cycles} cycles, {len(response.orbits)} orbits, "
            f"folds at {', '.join(f'{f:.1f}' for f in response.folds())} Hz) -> continuation / sweep = "
            f"{best['continuation'] / best['stepped sweep']:.2f}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
